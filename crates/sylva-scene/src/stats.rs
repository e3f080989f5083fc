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
