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
    /// The tile and its boundary, in local coordinates like all the geometry.
    pub tile: Tile,
    /// The mesh that is the ground (flat plane or terrain), if any; it sets the default
    /// reference plane of orthographic sensors.
    pub ground_mesh: Option<u32>,
    /// World coordinates (m, f64) of the local origin: world = local + origin. Meshes,
    /// instances and the tile are local, so that f32 geometry stays exact for projected
    /// coordinates ([`crate::local`]); sensors are given in world coordinates and made local by
    /// the render pass.
    pub origin: [f64; 3],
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
            origin: [0.0; 3],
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

    /// The local coordinates of the world point `p`: `p − origin`, in f64.
    pub fn to_local(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| p[i] - self.origin[i])
    }

    /// The world coordinates of the local point `p`: `p + origin`, in f64.
    pub fn to_world(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| p[i] + self.origin[i])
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

    /// Mean (local) height of the ground mesh's instances, weighted by horizontal triangle area;
    /// `None` without ground.
    pub fn ground_mean_height(&self) -> Option<f64> {
        self.ground_mesh?;
        let mut sum = 0.0f64;
        let mut area = 0.0f64;
        for [a, b, c] in self.ground_triangles() {
            let w = ((b - a).cross(c - a).z.abs() * 0.5) as f64;
            sum += w * (a.z + b.z + c.z) as f64 / 3.0;
            area += w;
        }
        (area > 0.0).then(|| sum / area)
    }

    /// The ground's triangles in world coordinates, over every instance of the ground mesh
    /// (empty without ground).
    fn ground_triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        let g = self.ground_mesh;
        self.instances
            .iter()
            .filter(move |i| Some(i.mesh) == g)
            .flat_map(move |inst| {
                let mesh = &self.meshes[inst.mesh as usize];
                (0..mesh.triangles.len())
                    .map(move |t| mesh.triangle(t).map(|p| inst.transform.transform_point3(p)))
            })
    }

    /// Height of the ground at the local (`x`, `y`), local too: the highest ground triangle over
    /// that point (wrapped into the tile), or `None` without ground or where no ground triangle
    /// covers it.
    pub fn ground_height_at(&self, x: f64, y: f64) -> Option<f64> {
        self.ground_mesh?;
        let wrap = |v: f64, lo: f64, hi: f64| lo + (v - lo).rem_euclid(hi - lo);
        let (px, py) = (
            wrap(x, self.tile.x[0], self.tile.x[1]),
            wrap(y, self.tile.y[0], self.tile.y[1]),
        );
        let mut best: Option<f64> = None;
        for tri in self.ground_triangles() {
            let [a, b, c] = tri.map(|p| p.as_dvec3());
            let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
            if det == 0.0 {
                continue;
            }
            let l1 = ((px - a.x) * (c.y - a.y) - (c.x - a.x) * (py - a.y)) / det;
            let l2 = ((b.x - a.x) * (py - a.y) - (px - a.x) * (b.y - a.y)) / det;
            let eps = 1e-9;
            if l1 < -eps || l2 < -eps || l1 + l2 > 1.0 + eps {
                continue;
            }
            let z = a.z + l1 * (b.z - a.z) + l2 * (c.z - a.z);
            best = Some(best.map_or(z, |h: f64| h.max(z)));
        }
        best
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
        self.validated_bounds().map(|_| ())
    }

    /// [`Scene::validate`], returning the world bounds ([`Scene::bounds`]) it computed to check
    /// them, so that a caller that needs both walks the instances once.
    ///
    /// # Errors
    /// As [`Scene::validate`].
    pub fn validated_bounds(&self) -> Result<Aabb> {
        let t = &self.tile;
        if !(t.x[0] < t.x[1] && t.y[0] < t.y[1] && t.x.iter().chain(&t.y).all(|v| v.is_finite())) {
            return Err(Error::Invalid(format!(
                "tile extent {:?} × {:?} is empty or not finite",
                t.x, t.y
            )));
        }
        if !self.origin.iter().all(|v| v.is_finite()) {
            return Err(Error::Invalid(format!(
                "origin {:?} is not finite",
                self.origin
            )));
        }
        crate::local::check_local("the tile", [t.x[0], t.y[0], 0.0])
            .and_then(|_| crate::local::check_local("the tile", [t.x[1], t.y[1], 0.0]))
            .map_err(Error::Invalid)?;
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
        if let Some(g) = self
            .ground_mesh
            .filter(|&g| g as usize >= self.meshes.len())
        {
            return Err(Error::Invalid(format!(
                "ground mesh index {g} out of range ({} meshes)",
                self.meshes.len()
            )));
        }
        let b = self.bounds();
        if !b.is_empty() {
            for p in [b.min, b.max] {
                crate::local::check_local("the scene's geometry", p.as_dvec3().to_array())
                    .map_err(Error::Invalid)?;
            }
        }
        Ok(b)
    }

    /// A content hash (BLAKE3, hex) of the geometry, materials, tile, origin and ground: two
    /// scenes with the same hash render identically. Every list and name is length-prefixed, so different
    /// scenes cannot hash alike by shifting bytes between neighbouring items; mesh names, which
    /// do not affect rendering, are left out.
    pub fn content_hash(&self) -> String {
        let mut h = blake3::Hasher::new();
        let len = |h: &mut blake3::Hasher, n: usize| {
            h.update(&(n as u64).to_le_bytes());
        };
        let text = |h: &mut blake3::Hasher, s: &str| {
            h.update(&(s.len() as u64).to_le_bytes());
            h.update(s.as_bytes());
        };
        for v in self.tile.x.iter().chain(&self.tile.y).chain(&self.origin) {
            h.update(&v.to_le_bytes());
        }
        h.update(&[self.tile.boundary as u8]);
        match self.ground_mesh {
            Some(g) => h.update(&[1]).update(&g.to_le_bytes()),
            None => h.update(&[0]),
        };
        len(&mut h, self.materials.len());
        for m in &self.materials {
            text(&mut h, &m.name);
            len(&mut h, m.optics.len());
            for (band, o) in &m.optics {
                text(&mut h, band);
                h.update(&o.reflectance.to_le_bytes());
                h.update(&o.transmittance.to_le_bytes());
            }
            match m.temperature {
                Some(t) => h
                    .update(&[1])
                    .update(&t.sunlit_k.to_le_bytes())
                    .update(&t.shaded_k.to_le_bytes()),
                None => h.update(&[0]),
            };
        }
        self.hash_meshes_and_instances(&mut h);
        h.finalize().to_hex().to_string()
    }

    /// A hash (BLAKE3, hex) of the geometry alone: the tile and boundary, the meshes (positions,
    /// triangles and per-triangle material indices), the instances and the ground mesh, but not
    /// the materials' optics or temperatures. Two scenes with the same geometry hash have the
    /// same traced instances, so a renderer may reuse its acceleration structures between them
    /// (a parameter sweep over optics, temperatures, sun or views). Lists are length-prefixed
    /// as in [`Scene::content_hash`]; mesh names are left out.
    pub fn geometry_hash(&self) -> String {
        let mut h = blake3::Hasher::new();
        h.update(b"sylva-geometry-v1");
        for v in self.tile.x.iter().chain(&self.tile.y) {
            h.update(&v.to_le_bytes());
        }
        h.update(&[self.tile.boundary as u8]);
        match self.ground_mesh {
            Some(g) => h.update(&[1]).update(&g.to_le_bytes()),
            None => h.update(&[0]),
        };
        self.hash_meshes_and_instances(&mut h);
        h.finalize().to_hex().to_string()
    }

    /// Feeds the meshes (positions, triangles, per-triangle materials) and the instances (mesh
    /// index, transform) to `h`, each list length-prefixed: the part that both
    /// [`Scene::content_hash`] and [`Scene::geometry_hash`] hash alike.
    fn hash_meshes_and_instances(&self, h: &mut blake3::Hasher) {
        let len = |h: &mut blake3::Hasher, n: usize| {
            h.update(&(n as u64).to_le_bytes());
        };
        len(h, self.meshes.len());
        for mesh in &self.meshes {
            len(h, mesh.positions.len());
            h.update(bytemuck::cast_slice(&mesh.positions));
            len(h, mesh.triangles.len());
            h.update(bytemuck::cast_slice(&mesh.triangles));
            len(h, mesh.materials.len());
            h.update(bytemuck::cast_slice(&mesh.materials));
        }
        len(h, self.instances.len());
        for inst in &self.instances {
            h.update(&inst.mesh.to_le_bytes());
            h.update(bytemuck::cast_slice(&inst.transform.to_cols_array()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use std::collections::BTreeMap;
    use sylva_optics::surface::Optics;

    fn tile(boundary: Boundary) -> Tile {
        Tile {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            boundary,
        }
    }

    fn material(name: &str, r: f32, t: f32) -> Material {
        Material {
            name: name.into(),
            optics: BTreeMap::from([(
                "nir".to_string(),
                Optics {
                    reflectance: r,
                    transmittance: t,
                },
            )]),
            temperature: None,
        }
    }

    /// A cube of side 1 centred on the origin (12 triangles).
    fn cube() -> Mesh {
        let positions = (0..8)
            .map(|i| {
                Vec3::new(
                    (i & 1) as f32 - 0.5,
                    ((i >> 1) & 1) as f32 - 0.5,
                    ((i >> 2) & 1) as f32 - 0.5,
                )
            })
            .collect();
        let quads = [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh {
            name: "cube".into(),
            positions,
            triangles,
            materials: vec![0; 12],
        }
    }

    /// A scene of cubes at the given centres (z = 1), over a flat ground.
    fn cubes(boundary: Boundary, centres: &[(f32, f32)]) -> Scene {
        let mut s = Scene::new(tile(boundary));
        let m = s.add_material(material("m", 0.5, 0.0));
        let c = s.add_mesh(cube());
        s.add_flat_ground(0.0, m);
        for &(x, y) in centres {
            s.instances.push(Instance {
                mesh: c,
                transform: Affine3A::from_translation(Vec3::new(x, y, 1.0)),
            });
        }
        s
    }

    /// The translations of the ghost copies, sorted, after checking that the scene's own
    /// instances come first and that ghosts keep the linear part of their original.
    fn ghost_translations(s: &Scene) -> Vec<Vec3> {
        let t = s.traced_instances();
        assert_eq!(
            &t[..s.instances.len()],
            &s.instances[..],
            "own instances first"
        );
        let mut g: Vec<Vec3> = t[s.instances.len()..]
            .iter()
            .map(|i| {
                assert!(s
                    .instances
                    .iter()
                    .any(|o| o.mesh == i.mesh && o.transform.matrix3 == i.transform.matrix3));
                Vec3::from(i.transform.translation)
            })
            .collect();
        g.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
        g
    }

    fn assert_close(got: &[Vec3], expect: &[Vec3]) {
        assert_eq!(got.len(), expect.len(), "{got:?} vs {expect:?}");
        for (a, b) in got.iter().zip(expect) {
            assert!(
                (*a - *b).abs().max_element() < 1e-5,
                "{got:?} vs {expect:?}"
            );
        }
    }

    #[test]
    fn interior_instances_and_the_ground_have_no_ghosts() {
        // The ground covers the tile exactly and a cube touching the edge does not cross it.
        let s = cubes(Boundary::Periodic, &[(5.0, 5.0), (9.5, 0.5), (0.5, 3.0)]);
        assert!(ghost_translations(&s).is_empty());
    }

    #[test]
    fn an_edge_crossing_instance_has_one_ghost() {
        let s = cubes(Boundary::Periodic, &[(9.8, 5.0)]);
        assert_close(&ghost_translations(&s), &[Vec3::new(-0.2, 5.0, 1.0)]);
        let s = cubes(Boundary::Periodic, &[(4.0, 0.25)]);
        assert_close(&ghost_translations(&s), &[Vec3::new(4.0, 10.25, 1.0)]);
    }

    #[test]
    fn a_corner_crossing_instance_has_three_ghosts() {
        let s = cubes(Boundary::Periodic, &[(0.2, 9.9)]);
        let expect = [
            Vec3::new(0.2, -0.1, 1.0),
            Vec3::new(10.2, -0.1, 1.0),
            Vec3::new(10.2, 9.9, 1.0),
        ];
        assert_close(&ghost_translations(&s), &expect);
    }

    #[test]
    fn ghosts_follow_rotated_bounds_and_open_tiles_have_none() {
        // A 1 × 1 cube at x = 9.35 stays inside the tile, but turned by 45° its half-diagonal
        // (0.707) reaches past x = 10.
        let mut s = cubes(Boundary::Periodic, &[(9.35, 5.0)]);
        assert!(ghost_translations(&s).is_empty());
        s.instances[1].transform = Affine3A::from_rotation_translation(
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_4),
            Vec3::new(9.35, 5.0, 1.0),
        );
        assert_eq!(ghost_translations(&s).len(), 1);
        let s = cubes(Boundary::Open, &[(0.2, 9.9), (9.8, 5.0)]);
        assert!(ghost_translations(&s).is_empty());
    }

    #[test]
    fn bounds_cover_every_instance() {
        let s = cubes(Boundary::Periodic, &[(2.0, 3.0), (9.8, 5.0)]);
        let b = s.bounds();
        assert_eq!(b.min, Vec3::new(0.0, 0.0, 0.0));
        assert_eq!(b.max, Vec3::new(10.3, 10.0, 1.5));
        assert_eq!(s.instance_bounds(1).min, Vec3::new(1.5, 2.5, 0.5));
        assert!(Scene::new(tile(Boundary::Open)).bounds().is_empty());
    }

    #[test]
    fn ground_mean_height_weights_by_horizontal_area() {
        let mut s = cubes(Boundary::Periodic, &[(5.0, 5.0)]);
        assert_eq!(s.ground_mean_height(), Some(0.0));
        // A sloped ground z = 0.1 x + 2 over the tile: mean 2.5.
        let g = s.ground_mesh.unwrap() as usize;
        for p in &mut s.meshes[g].positions {
            p.z = 0.1 * p.x + 2.0;
        }
        assert!((s.ground_mean_height().unwrap() - 2.5).abs() < 1e-6);
        // A second ground instance, a quarter of the area, 4 m higher: (100 · 2.5 + 25 · 6.5) / 125.
        s.instances.push(Instance {
            mesh: g as u32,
            transform: Affine3A::from_scale_rotation_translation(
                Vec3::new(0.5, 0.5, 1.0),
                Quat::IDENTITY,
                Vec3::new(0.0, 0.0, 4.0),
            ),
        });
        // (The copy's heights are those of the mesh, 4 m up: scaling x, y leaves z alone.)
        let expect = (100.0 * 2.5 + 25.0 * 6.5) / 125.0;
        assert!((s.ground_mean_height().unwrap() - expect).abs() < 1e-6);
        s.ground_mesh = None;
        assert_eq!(s.ground_mean_height(), None);
    }

    #[test]
    fn ground_height_at_interpolates_the_ground_and_wraps() {
        let mut s = cubes(Boundary::Periodic, &[(5.0, 5.0)]);
        let g = s.ground_mesh.unwrap() as usize;
        for p in &mut s.meshes[g].positions {
            p.z = 0.1 * p.x + 2.0;
        }
        let h = s.ground_height_at(3.0, 7.0).expect("covered");
        assert!((h - 2.3).abs() < 1e-6, "{h}");
        let w = s
            .ground_height_at(13.0, -3.0)
            .expect("wrapped into the tile");
        assert!((w - 2.3).abs() < 1e-6, "{w}");
        s.ground_mesh = None;
        assert_eq!(s.ground_height_at(3.0, 7.0), None);
    }

    #[test]
    fn validate_names_each_problem() {
        let good = cubes(Boundary::Periodic, &[(5.0, 5.0)]);
        good.validate().unwrap();
        let check = |f: &dyn Fn(&mut Scene), expect: &str| {
            let mut s = good.clone();
            f(&mut s);
            match s.validate() {
                Err(Error::Invalid(m)) => assert!(m.contains(expect), "{m:?} lacks {expect:?}"),
                other => panic!("expected Invalid({expect}), got {other:?}"),
            }
        };
        check(&|s| s.tile.x = [1.0, 1.0], "tile extent");
        check(&|s| s.tile.y[1] = f64::NAN, "tile extent");
        check(&|s| s.materials[0] = material("m", 0.7, 0.4), "exceeds 1");
        check(
            &|s| s.meshes[0].materials.pop().map(drop).unwrap(),
            "12 triangles but 11",
        );
        check(
            &|s| s.meshes[0].positions[3].y = f32::INFINITY,
            "mesh 0 `cube`: non-finite",
        );
        check(
            &|s| s.meshes[0].triangles[0][1] = 8,
            "indexes past its 8 vertices",
        );
        check(
            &|s| s.meshes[1].materials[0] = 1,
            "mesh 1 `ground`: material index 1",
        );
        check(&|s| s.instances[1].mesh = 2, "instance 1: mesh index 2");
        check(
            &|s| s.instances[0].transform.translation.x = f32::NAN,
            "instance 0: non-finite",
        );
        check(&|s| s.ground_mesh = Some(5), "ground mesh index 5");
    }

    #[test]
    fn content_hash_sees_every_rendered_difference() {
        let s = cubes(Boundary::Periodic, &[(5.0, 5.0)]);
        let h = s.content_hash();
        assert_eq!(h, s.clone().content_hash());
        let differs = |f: &dyn Fn(&mut Scene)| {
            let mut t = s.clone();
            f(&mut t);
            assert_ne!(t.content_hash(), h);
        };
        differs(&|t| t.meshes[0].positions[0].x = f32::from_bits(0.5f32.to_bits() + 1) - 1.0);
        differs(&|t| t.instances[1].transform.translation.z += 1e-3);
        differs(&|t| t.materials[0].optics.get_mut("nir").unwrap().reflectance = 0.51);
        differs(&|t| {
            t.materials[0].temperature = Some(crate::Temperature {
                sunlit_k: 300.0,
                shaded_k: 290.0,
            })
        });
        differs(&|t| t.tile.boundary = Boundary::Open);
        differs(&|t| t.ground_mesh = None);
        differs(&|t| t.instances.swap(0, 1));
        // Moving bytes between neighbouring names or meshes changes the hash too.
        let mut a = s.clone();
        a.materials[0].name = "ab".into();
        a.materials[0].optics = BTreeMap::from([("c".into(), Optics::default())]);
        let mut b = a.clone();
        b.materials[0].name = "a".into();
        b.materials[0].optics = BTreeMap::from([("bc".into(), Optics::default())]);
        assert_ne!(a.content_hash(), b.content_hash());
        let mut one = Scene::new(tile(Boundary::Open));
        one.add_material(material("m", 0.5, 0.0));
        let mut two = one.clone();
        let mut m = cube();
        one.add_mesh(m.clone());
        m.positions.truncate(4);
        m.triangles.truncate(0);
        m.materials.truncate(0);
        let mut rest = cube();
        rest.positions.drain(..4);
        two.add_mesh(m);
        two.add_mesh(rest);
        assert_ne!(one.content_hash(), two.content_hash());
        // Mesh names do not affect rendering and are not hashed.
        let mut named = s.clone();
        named.meshes[0].name = "other".into();
        assert_eq!(named.content_hash(), h);
    }

    #[test]
    fn geometry_hash_ignores_materials_and_sees_every_geometric_difference() {
        let s = cubes(Boundary::Periodic, &[(5.0, 5.0)]);
        let g = s.geometry_hash();
        assert_eq!(g, s.clone().geometry_hash());
        assert_ne!(g, s.content_hash());
        // Optics and temperatures change the content hash but not the geometry hash.
        let mut m = s.clone();
        m.materials[0].optics.get_mut("nir").unwrap().reflectance = 0.51;
        m.materials[0].temperature = Some(crate::Temperature {
            sunlit_k: 300.0,
            shaded_k: 290.0,
        });
        assert_ne!(m.content_hash(), s.content_hash());
        assert_eq!(m.geometry_hash(), g);
        let differs = |f: &dyn Fn(&mut Scene)| {
            let mut t = s.clone();
            f(&mut t);
            assert_ne!(t.geometry_hash(), g);
        };
        differs(&|t| t.meshes[0].positions[0].x = f32::from_bits(0.5f32.to_bits() + 1) - 1.0);
        differs(&|t| t.meshes[0].materials[0] ^= 1);
        differs(&|t| t.instances[1].transform.translation.z += 1e-3);
        differs(&|t| t.tile.boundary = Boundary::Open);
        differs(&|t| t.tile.x[1] += 1.0);
        differs(&|t| t.ground_mesh = None);
        differs(&|t| t.instances.swap(0, 1));
        differs(&|t| {
            t.instances.pop();
        });
        let mut named = s.clone();
        named.meshes[0].name = "other".into();
        assert_eq!(named.geometry_hash(), g);
    }
}
