//! Scene statistics: triangle counts, leaf area and LAI per material.

use crate::Scene;

/// Leaf area and LAI of one material.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MaterialStats {
    /// The material's name.
    pub material: String,
    /// One-sided area of all its triangles in the world, instances counted (m²).
    pub area_m2: f64,
    /// That area divided by the tile's area.
    pub area_index: f64,
}

/// Counts and areas of a scene.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SceneStats {
    /// Unique meshes.
    pub meshes: usize,
    /// Instances (ghost copies not counted).
    pub instances: usize,
    /// Triangles stored once per unique mesh.
    pub unique_triangles: u64,
    /// Triangles in the world (each instance counted).
    pub instanced_triangles: u64,
    /// Area per material, in material order.
    pub materials: Vec<MaterialStats>,
}

impl Scene {
    /// Computes the statistics (areas account for each instance's scale).
    pub fn stats(&self) -> SceneStats {
        let nm = self.materials.len();
        let mut uses = vec![0u64; self.meshes.len()];
        // Area per (mesh, material) in the mesh frame, computed once per unique mesh.
        let mesh_area: Vec<Vec<f64>> = self
            .meshes
            .iter()
            .map(|mesh| {
                let mut a = vec![0.0f64; nm];
                for (i, &mat) in mesh.materials.iter().enumerate() {
                    let [p, q, r] = mesh.triangle(i);
                    a[mat as usize] += (q - p).cross(r - p).length() as f64 * 0.5;
                }
                a
            })
            .collect();
        let mut area = vec![0.0f64; nm];
        for inst in &self.instances {
            uses[inst.mesh as usize] += 1;
            let mesh = &self.meshes[inst.mesh as usize];
            match uniform_scale(&inst.transform.matrix3) {
                Some(s) => {
                    for (acc, a) in area.iter_mut().zip(&mesh_area[inst.mesh as usize]) {
                        *acc += a * s * s;
                    }
                }
                None => {
                    let m = inst.transform.matrix3;
                    for (i, &mat) in mesh.materials.iter().enumerate() {
                        let [p, q, r] = mesh.triangle(i);
                        let (p, q, r) = (m * p, m * q, m * r);
                        area[mat as usize] += (q - p).cross(r - p).length() as f64 * 0.5;
                    }
                }
            }
        }
        let tile_area = self.tile.area();
        SceneStats {
            meshes: self.meshes.len(),
            instances: self.instances.len(),
            unique_triangles: self.meshes.iter().map(|m| m.triangles.len() as u64).sum(),
            instanced_triangles: self
                .meshes
                .iter()
                .zip(&uses)
                .map(|(m, &u)| m.triangles.len() as u64 * u)
                .sum(),
            materials: self
                .materials
                .iter()
                .zip(area)
                .map(|(m, a)| MaterialStats {
                    material: m.name.clone(),
                    area_m2: a,
                    area_index: a / tile_area,
                })
                .collect(),
        }
    }
}

/// The scale factor of a similarity transform (rotation times uniform scale), else `None`.
fn uniform_scale(m: &glam::Mat3A) -> Option<f64> {
    let (sx, sy, sz) = (m.x_axis.length(), m.y_axis.length(), m.z_axis.length());
    let tol = 1e-5 * sx * sx;
    let orthogonal = m.x_axis.dot(m.y_axis).abs() < tol
        && m.y_axis.dot(m.z_axis).abs() < tol
        && m.x_axis.dot(m.z_axis).abs() < tol;
    let equal = (sx - sy).abs() <= 1e-5 * sx && (sx - sz).abs() <= 1e-5 * sx;
    (orthogonal && equal).then_some(sx as f64)
}

#[cfg(test)]
mod tests {
    use crate::{Boundary, Instance, Material, Mesh, Scene, Tile};
    use glam::{Affine3A, Mat3, Quat, Vec3};

    /// A unit square in the mesh's xy plane (material 0) and, 2 m above it, a 1 × 2 rectangle in
    /// the xz plane (material 1): areas 1 and 2.
    fn two_panels() -> Mesh {
        Mesh {
            name: "panels".into(),
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 2.0),
                Vec3::new(1.0, 0.0, 2.0),
                Vec3::new(1.0, 0.0, 4.0),
                Vec3::new(0.0, 0.0, 4.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
            materials: vec![0, 0, 1, 1],
        }
    }

    /// Areas per material of one instance of the panels under `t`, in a 10 m × 20 m tile.
    fn areas(t: Affine3A) -> (f64, f64, crate::SceneStats) {
        let mut s = Scene::new(Tile {
            x: [0.0, 10.0],
            y: [0.0, 20.0],
            boundary: Boundary::Periodic,
        });
        for name in ["a", "b", "unused"] {
            s.add_material(Material {
                name: name.into(),
                ..Material::default()
            });
        }
        let m = s.add_mesh(two_panels());
        s.instances.push(Instance {
            mesh: m,
            transform: t,
        });
        let st = s.stats();
        (st.materials[0].area_m2, st.materials[1].area_m2, st)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-5 * b.abs().max(1.0)
    }

    #[test]
    fn identity_and_uniform_scale() {
        let (a, b, st) = areas(Affine3A::IDENTITY);
        assert!(close(a, 1.0) && close(b, 2.0), "{a} {b}");
        assert!(close(st.materials[0].area_index, 1.0 / 200.0));
        assert_eq!(st.materials[2].area_m2, 0.0);
        let rot = Quat::from_euler(glam::EulerRot::ZXY, 0.7, 0.3, -1.1);
        let (a, b, _) = areas(Affine3A::from_scale_rotation_translation(
            Vec3::splat(3.0),
            rot,
            Vec3::new(4.0, 5.0, 6.0),
        ));
        assert!(close(a, 9.0) && close(b, 18.0), "{a} {b}");
        // A mirror with uniform scale keeps areas.
        let (a, b, _) = areas(Affine3A::from_scale(Vec3::new(-2.0, 2.0, 2.0)));
        assert!(close(a, 4.0) && close(b, 8.0), "{a} {b}");
    }

    #[test]
    fn non_uniform_scale_and_shear() {
        // Scale (2, 3, 5) then a turn about z: the xy square scales by 2 · 3, the xz rectangle by
        // 2 · 5.
        let t = Affine3A::from_scale_rotation_translation(
            Vec3::new(2.0, 3.0, 5.0),
            Quat::from_rotation_z(0.4),
            Vec3::ZERO,
        );
        let (a, b, _) = areas(t);
        assert!(close(a, 6.0) && close(b, 20.0), "{a} {b}");
        // A shear x += 0.5 y keeps the xy square's area and the xz rectangle's.
        let shear = Affine3A::from_mat3(Mat3::from_cols_array(&[
            1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0,
        ]));
        let (a, b, _) = areas(shear);
        assert!(close(a, 1.0) && close(b, 2.0), "{a} {b}");
        // A shear z += y tilts the square: area √2.
        let tilt = Affine3A::from_mat3(Mat3::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0,
        ]));
        let (a, _, _) = areas(tilt);
        assert!(close(a, 2f64.sqrt()), "{a}");
    }

    #[test]
    fn counts_and_lai_over_many_instances() {
        let mut s = Scene::new(Tile {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            boundary: Boundary::Open,
        });
        for name in ["leaf", "stem"] {
            s.add_material(Material {
                name: name.into(),
                ..Material::default()
            });
        }
        let m = s.add_mesh(two_panels());
        s.add_mesh(two_panels()); // never instanced
        for i in 0..50 {
            s.instances.push(Instance {
                mesh: m,
                transform: Affine3A::from_scale_rotation_translation(
                    Vec3::new(1.0, 2.0, 1.0),
                    Quat::from_rotation_z(i as f32),
                    Vec3::new(i as f32 * 0.2, 1.0, 0.0),
                ),
            });
        }
        let st = s.stats();
        assert_eq!((st.meshes, st.instances), (2, 50));
        assert_eq!((st.unique_triangles, st.instanced_triangles), (8, 200));
        // 50 squares of area 2 on 100 m²: LAI 1; rectangles keep area 2 under a y scale.
        assert!(close(st.materials[0].area_index, 1.0), "{:?}", st.materials);
        assert!(close(st.materials[1].area_m2, 100.0), "{:?}", st.materials);
        assert_eq!(st.materials[1].material, "stem");
    }
}
