//! Procedural trees: a trunk (an opaque prism) under a crown filled with leaves, and OBJ output
//! for `sylva tree`.

use crate::leaf_cloud::{self, Amount, CrownShape, Lad, LeafCloud, LeafShape};
use crate::{Error, Result};
use glam::Vec3;
use std::io::Write;
use std::path::Path;
use sylva_scene::Mesh;

/// The crown's form; it spans `crown_base_m` to `height_m` and is `crown_diameter_m` wide.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrownForm {
    /// An ellipsoid of revolution.
    Ellipsoid,
    /// A cone, apex up.
    Cone,
    /// A vertical cylinder.
    Cylinder,
}

/// A procedural tree's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeParams {
    /// Tree top above the base (m).
    pub height_m: f64,
    /// Height of the crown's bottom (m); the trunk runs from 0 to here.
    pub crown_base_m: f64,
    /// Crown width (m).
    pub crown_diameter_m: f64,
    /// Crown form.
    pub crown: CrownForm,
    /// Leaf area over the crown's largest horizontal cross-section.
    pub crown_lai: f64,
    /// Leaf shape and size.
    pub leaf: LeafShape,
    /// Leaf angle distribution.
    pub lad: Lad,
    /// Trunk diameter (m); 0 for no trunk.
    pub trunk_diameter_m: f64,
    /// Sides of the trunk prism.
    pub trunk_sides: usize,
    /// Material of the trunk.
    pub trunk_material: u32,
    /// Material of the leaves.
    pub leaf_material: u32,
}

impl TreeParams {
    /// The oasis tree belts: 8.4 m tall, crown LAI 5.7, mean leaf inclination 26.76°.
    /// The crown base (3 m), crown width (4 m), ellipsoid form, 0.05 m disc leaves and 0.2 m
    /// trunk are this generator's assumptions, not the paper's.
    pub fn oasis_tree_belt() -> Self {
        TreeParams {
            height_m: 8.4,
            crown_base_m: 3.0,
            crown_diameter_m: 4.0,
            crown: CrownForm::Ellipsoid,
            crown_lai: 5.7,
            leaf: LeafShape::Disc { radius: 0.05 },
            lad: Lad::MeanInclination(26.76),
            trunk_diameter_m: 0.2,
            trunk_sides: 8,
            trunk_material: 0,
            leaf_material: 1,
        }
    }

    /// The crown as a leaf cloud (shape, offset, leaves).
    ///
    /// # Errors
    /// A crown base not below the height, or a non-positive crown diameter.
    pub fn leaf_cloud(&self) -> Result<LeafCloud> {
        let length = self.height_m - self.crown_base_m;
        if !(length > 0.0
            && self.crown_base_m >= 0.0
            && self.crown_diameter_m > 0.0
            && self.height_m.is_finite())
        {
            return Err(Error::Invalid(format!(
                "tree needs 0 <= crown_base ({}) < height ({}) and crown_diameter ({}) > 0",
                self.crown_base_m, self.height_m, self.crown_diameter_m
            )));
        }
        let r = self.crown_diameter_m / 2.0;
        let shape = match self.crown {
            CrownForm::Ellipsoid => CrownShape::Ellipsoid {
                radii: [r, r, length / 2.0],
            },
            CrownForm::Cone => CrownShape::Cone {
                radius: r,
                height: length,
            },
            CrownForm::Cylinder => CrownShape::Cylinder {
                radius: r,
                height: length,
            },
        };
        Ok(LeafCloud {
            shape,
            offset: [0.0, 0.0, self.crown_base_m + length / 2.0],
            leaf: self.leaf,
            lad: self.lad,
            amount: Amount::Lai(self.crown_lai),
            material: self.leaf_material,
        })
    }
}

/// Builds the tree mesh (base at the origin), seeded.
///
/// # Errors
/// Invalid sizes (see [`TreeParams::leaf_cloud`] and [`leaf_cloud::build`]) or a negative trunk.
pub fn build(p: &TreeParams, seed: u64) -> Result<Mesh> {
    let mut mesh = leaf_cloud::build(&p.leaf_cloud()?, seed)?;
    mesh.name = "tree".into();
    if !(p.trunk_diameter_m.is_finite() && p.trunk_diameter_m >= 0.0) {
        return Err(Error::Invalid(format!(
            "tree trunk diameter must be >= 0, got {}",
            p.trunk_diameter_m
        )));
    }
    if p.trunk_diameter_m > 0.0 && p.crown_base_m > 0.0 {
        let n = p.trunk_sides.max(3);
        let r = p.trunk_diameter_m / 2.0;
        let base = mesh.positions.len() as u32;
        for k in 0..n {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let (x, y) = ((r * a.cos()) as f32, (r * a.sin()) as f32);
            mesh.positions.push(Vec3::new(x, y, 0.0));
            mesh.positions.push(Vec3::new(x, y, p.crown_base_m as f32));
        }
        for k in 0..n as u32 {
            let k1 = (k + 1) % n as u32;
            let (a0, b0, a1, b1) = (
                base + 2 * k,
                base + 2 * k + 1,
                base + 2 * k1,
                base + 2 * k1 + 1,
            );
            mesh.triangles.push([a0, a1, b0]);
            mesh.triangles.push([b0, a1, b1]);
            mesh.materials.extend([p.trunk_material; 2]);
        }
    }
    Ok(mesh)
}

/// Writes `mesh` as a Wavefront OBJ: one `usemtl NAME` group per material (names from
/// `materials`, indexed by the mesh's material indices), and beside it a `.mtl` library with
/// those names (grey placeholders) so OBJ readers keep the names. Both files are written
/// atomically ([`sylva_atomic::write_atomic`]), so a failed write leaves no partial file.
///
/// # Errors
/// A material index without a name, or a write failure (names the file).
pub fn write_obj(mesh: &Mesh, materials: &[String], path: &Path) -> Result<()> {
    if let Some(&m) = mesh
        .materials
        .iter()
        .find(|&&m| m as usize >= materials.len())
    {
        return Err(Error::Invalid(format!(
            "write_obj: material index {m} has no name ({} given)",
            materials.len()
        )));
    }
    let mtl = path.with_extension("mtl");
    let mtl_text: String = materials
        .iter()
        .map(|m| format!("newmtl {m}\nKd 0.5 0.5 0.5\n"))
        .collect();
    let mio = |source| Error::Io {
        path: mtl.clone(),
        source,
    };
    sylva_atomic::write_atomic(&mtl, mtl_text.as_bytes()).map_err(mio)?;
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mtl_name = mtl
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let body = |w: &mut dyn Write| -> std::io::Result<()> {
        writeln!(
            w,
            "# Sylva {} ({} triangles)",
            mesh.name,
            mesh.triangles.len()
        )?;
        writeln!(w, "mtllib {mtl_name}")?;
        writeln!(
            w,
            "o {}",
            if mesh.name.is_empty() {
                "mesh"
            } else {
                &mesh.name
            }
        )?;
        for p in &mesh.positions {
            writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
        }
        for (m, name) in materials.iter().enumerate() {
            let mut first = true;
            for (t, &mt) in mesh.triangles.iter().zip(&mesh.materials) {
                if mt as usize == m {
                    if first {
                        writeln!(w, "usemtl {name}")?;
                        first = false;
                    }
                    writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
                }
            }
        }
        Ok(())
    };
    sylva_atomic::write_atomic_with(path, body).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corn::leaf_stats;

    #[test]
    fn oasis_tree_belt_has_its_lai_and_inclination() {
        let p = TreeParams::oasis_tree_belt();
        let mesh = build(&p, 3).unwrap();
        let (area, incl) = leaf_stats(&mesh, 1);
        let cross = std::f64::consts::PI * 4.0;
        assert!(
            (area / cross - 5.7).abs() < 0.01 * 5.7,
            "LAI {}",
            area / cross
        );
        // Mean inclination of ~9,000 leaves: standard error ≈ 0.2°.
        assert!((incl - 26.76).abs() < 1.0, "{incl}");
        let b = mesh.bounds();
        assert!(
            b.min.z > -1e-6 && b.max.z < 8.4 + 0.1 && b.max.z > 8.0,
            "{b:?}"
        );
        let trunk = mesh.materials.iter().filter(|&&m| m == 0).count();
        assert_eq!(trunk, 16);
        for form in [CrownForm::Cone, CrownForm::Cylinder] {
            let m = build(
                &TreeParams {
                    crown: form,
                    ..p.clone()
                },
                1,
            )
            .unwrap();
            assert!((leaf_stats(&m, 1).0 / cross - 5.7).abs() < 0.06);
        }
        assert!(build(
            &TreeParams {
                crown_base_m: 9.0,
                ..p
            },
            0
        )
        .is_err());
    }

    #[test]
    fn obj_round_trips_through_tobj() {
        let p = TreeParams {
            crown_lai: 0.2,
            ..TreeParams::oasis_tree_belt()
        };
        let mesh = build(&p, 1).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("tree.obj");
        write_obj(&mesh, &["bark".into(), "leaf".into()], &path).unwrap();
        let (models, _) = tobj::load_obj(
            &path,
            &tobj::LoadOptions {
                triangulate: true,
                ..Default::default()
            },
        )
        .unwrap();
        let tris: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
        assert_eq!(tris, mesh.triangles.len());
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("usemtl bark") && text.contains("usemtl leaf"));
        assert!(write_obj(&mesh, &["bark".into()], &path)
            .unwrap_err()
            .to_string()
            .contains("index 1"));
    }
}
