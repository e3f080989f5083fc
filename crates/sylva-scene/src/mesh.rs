//! Meshes, bounding boxes and instances.

use glam::{Affine3A, Vec3};

/// An axis-aligned bounding box; `Aabb::EMPTY` contains nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::union`]).
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// Grows the box to contain `p`.
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    /// The smallest box containing both.
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    /// Whether the box contains no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }
    /// The box of the eight corners of `self` under `t`.
    pub fn transformed(&self, t: &Affine3A) -> Aabb {
        let mut b = Aabb::EMPTY;
        if self.is_empty() {
            return b;
        }
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            b.grow(t.transform_point3(c));
        }
        b
    }
}

/// A triangle mesh in its own frame, with a material per triangle.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Mesh {
    /// A name for statistics and the scene file (e.g. `crowns`, `ground`).
    pub name: String,
    /// Vertex positions (m).
    pub positions: Vec<Vec3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Material of each triangle, an index into [`crate::Scene::materials`].
    pub materials: Vec<u32>,
}

impl Mesh {
    /// The mesh's bounding box in its own frame.
    pub fn bounds(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        for &p in &self.positions {
            b.grow(p);
        }
        b
    }

    /// The vertices of triangle `i`.
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Appends another mesh's triangles (with its materials) to this one.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        self.materials.extend_from_slice(&other.materials);
    }
}

/// One placement of a mesh: the mesh index and its affine transform (mesh frame → world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Index into [`crate::Scene::meshes`].
    pub mesh: u32,
    /// Mesh frame to world frame.
    pub transform: Affine3A,
}
