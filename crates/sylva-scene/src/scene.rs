//! The scene and its derived quantities: bounds, ghost instances, validation, content hash.

use crate::{Aabb, Boundary, Error, Instance, Material, Mesh, Result, Tile};
use glam::{Affine3A, Vec3};

/// An instanced scene: the only geometry input of both renderers.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Unique meshes (one BLAS each on Vulkan).
    pub meshes: Vec<Mesh>,
    /// Placements of meshes (the TLAS on Vulkan), ghost copies excluded.
    pub instances: Vec<Instance>,
    /// Materials referenced by the meshes' per-triangle indices.
    pub materials: Vec<Material>,
    /// The tile and its boundary.
    pub tile: Tile,
    /// The mesh that is the ground (flat plane or terrain), if any; it sets the default
    /// reference plane of orthographic sensors.
    pub ground_mesh: Option<u32>,
}

impl Scene {
    /// An empty scene over `tile`.
    pub fn new(tile: Tile) -> Self {
        Scene {
            meshes: Vec::new(),
            instances: Vec::new(),
            materials: Vec::new(),
            tile,
            ground_mesh: None,
        }
    }

    /// Adds a material, returning its index; an existing material of the same name is reused.
    pub fn add_material(&mut self, m: Material) -> u32 {
        if let Some(i) = self.materials.iter().position(|x| x.name == m.name) {
            return i as u32;
        }
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }

    /// Adds a mesh, returning its index.
    pub fn add_mesh(&mut self, m: Mesh) -> u32 {
        self.meshes.push(m);
        (self.meshes.len() - 1) as u32
    }

    /// Adds a flat ground quad at height `z` covering exactly the tile, with material `material`,
    /// and makes it the ground.
    pub fn add_flat_ground(&mut self, z: f32, material: u32) -> u32 {
        let (x0, x1) = (self.tile.x[0] as f32, self.tile.x[1] as f32);
        let (y0, y1) = (self.tile.y[0] as f32, self.tile.y[1] as f32);
        let mesh = Mesh {
            name: "ground".into(),
            positions: vec![
                Vec3::new(x0, y0, z),
                Vec3::new(x1, y0, z),
                Vec3::new(x1, y1, z),
                Vec3::new(x0, y1, z),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            materials: vec![material, material],
        };
        let id = self.add_mesh(mesh);
        self.instances.push(Instance {
            mesh: id,
            transform: Affine3A::IDENTITY,
        });
        self.ground_mesh = Some(id);
        id
    }

    /// World bounds of instance `i`.
    pub fn instance_bounds(&self, i: usize) -> Aabb {
        let inst = &self.instances[i];
        self.meshes[inst.mesh as usize]
            .bounds()
            .transformed(&inst.transform)
    }

    /// World bounds of all instances (mesh bounds computed once per unique mesh).
    pub fn bounds(&self) -> Aabb {
        let mesh_bounds: Vec<Aabb> = self.meshes.iter().map(Mesh::bounds).collect();
        self.instances
            .iter()
            .map(|i| mesh_bounds[i.mesh as usize].transformed(&i.transform))
            .fold(Aabb::EMPTY, Aabb::union)
    }

    /// Mean height of the ground mesh's instances, weighted by horizontal triangle area; `None`
    /// without ground.
    pub fn ground_mean_height(&self) -> Option<f64> {
        let g = self.ground_mesh?;
        let mut sum = 0.0f64;
        let mut area = 0.0f64;
        for inst in self.instances.iter().filter(|i| i.mesh == g) {
            let mesh = &self.meshes[g as usize];
            for t in 0..mesh.triangles.len() {
                let [a, b, c] = mesh.triangle(t).map(|p| inst.transform.transform_point3(p));
                let w = ((b - a).cross(c - a).z.abs() * 0.5) as f64;
                sum += w * (a.z + b.z + c.z) as f64 / 3.0;
                area += w;
            }
        }
        (area > 0.0).then(|| sum / area)
    }

    /// The instances the renderers trace: the scene's own, then, under `periodic`, copies
    /// shifted by whole tile periods of every instance whose bounds cross the tile's edge
    /// (PHYSICS.md, "Boundary condition"). Inside the tile's prism the geometry is then exactly
    /// the repeated scene, as long as no instance is wider than the tile.
    pub fn traced_instances(&self) -> Vec<Instance> {
        let mut out = self.instances.clone();
        if self.tile.boundary == Boundary::Open {
            return out;
        }
        let (w, d) = (self.tile.width() as f32, self.tile.depth() as f32);
        let (x0, x1) = (self.tile.x[0] as f32, self.tile.x[1] as f32);
        let (y0, y1) = (self.tile.y[0] as f32, self.tile.y[1] as f32);
        let mesh_bounds: Vec<Aabb> = self.meshes.iter().map(Mesh::bounds).collect();
        for inst in &self.instances {
            let b = mesh_bounds[inst.mesh as usize].transformed(&inst.transform);
            for sx in -1i32..=1 {
                for sy in -1i32..=1 {
                    if sx == 0 && sy == 0 {
                        continue;
                    }
                    let shift = Vec3::new(sx as f32 * w, sy as f32 * d, 0.0);
                    let (lo, hi) = (b.min + shift, b.max + shift);
                    if lo.x < x1 && hi.x > x0 && lo.y < y1 && hi.y > y0 {
                        let mut t = inst.transform;
                        t.translation += glam::Vec3A::from(shift);
                        out.push(Instance {
                            mesh: inst.mesh,
                            transform: t,
                        });
                    }
                }
            }
        }
        out
    }

    /// Checks indices, finiteness and materials; the message names the mesh or material.
    ///
    /// # Errors
    /// [`Error::Invalid`] describing the first problem found.
    pub fn validate(&self) -> Result<()> {
        let t = &self.tile;
        if !(t.x[0] < t.x[1] && t.y[0] < t.y[1]) || !t.x.iter().chain(&t.y).all(|v| v.is_finite()) {
            return Err(Error::Invalid(format!(
                "tile extent {:?} × {:?} is empty or not finite",
                t.x, t.y
            )));
        }
        for m in &self.materials {
            m.validate().map_err(Error::Invalid)?;
        }
        for (mi, mesh) in self.meshes.iter().enumerate() {
            let name = &mesh.name;
            if mesh.materials.len() != mesh.triangles.len() {
                return Err(Error::Invalid(format!(
                    "mesh {mi} `{name}`: {} triangles but {} material indices",
                    mesh.triangles.len(),
                    mesh.materials.len()
                )));
            }
            if let Some(p) = mesh.positions.iter().find(|p| !p.is_finite()) {
                return Err(Error::Invalid(format!(
                    "mesh {mi} `{name}`: non-finite vertex {p}"
                )));
            }
            let nv = mesh.positions.len() as u32;
            if let Some(tri) = mesh.triangles.iter().find(|t| t.iter().any(|&v| v >= nv)) {
                return Err(Error::Invalid(format!(
                    "mesh {mi} `{name}`: triangle {tri:?} indexes past its {nv} vertices"
                )));
            }
            if let Some(&m) = mesh
                .materials
                .iter()
                .find(|&&m| m as usize >= self.materials.len())
            {
                return Err(Error::Invalid(format!(
                    "mesh {mi} `{name}`: material index {m} out of range"
                )));
            }
        }
        for (ii, inst) in self.instances.iter().enumerate() {
            if inst.mesh as usize >= self.meshes.len() {
                return Err(Error::Invalid(format!(
                    "instance {ii}: mesh index {} out of range",
                    inst.mesh
                )));
            }
            if !inst.transform.is_finite() {
                return Err(Error::Invalid(format!(
                    "instance {ii}: non-finite transform"
                )));
            }
        }
        Ok(())
    }

    /// A content hash (BLAKE3, hex) of the geometry, materials and tile: two scenes with the same
    /// hash render identically.
    pub fn content_hash(&self) -> String {
        let mut h = blake3::Hasher::new();
        for v in self.tile.x.iter().chain(&self.tile.y) {
            h.update(&v.to_le_bytes());
        }
        h.update(&[self.tile.boundary as u8]);
        for m in &self.materials {
            h.update(m.name.as_bytes());
            for (band, o) in &m.optics {
                h.update(band.as_bytes());
                h.update(&o.reflectance.to_le_bytes());
                h.update(&o.transmittance.to_le_bytes());
            }
            if let Some(t) = m.temperature {
                h.update(&t.sunlit_k.to_le_bytes());
                h.update(&t.shaded_k.to_le_bytes());
            }
        }
        for mesh in &self.meshes {
            h.update(bytemuck::cast_slice(&mesh.positions));
            h.update(bytemuck::cast_slice(&mesh.triangles));
            h.update(bytemuck::cast_slice(&mesh.materials));
        }
        for inst in &self.instances {
            h.update(&inst.mesh.to_le_bytes());
            h.update(bytemuck::cast_slice(&inst.transform.to_cols_array()));
        }
        h.finalize().to_hex().to_string()
    }
}
