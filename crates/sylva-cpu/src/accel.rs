//! The two-level acceleration structure: one BLAS per unique mesh, one TLAS over instances.
//!
//! Memory grows with unique meshes plus instances: a BLAS stores its mesh's triangles once (as
//! three vertices each, in leaf order, beside a unit normal and a material), and an instance is a
//! world-to-mesh transform, a normal matrix and a BLAS index. Rays are taken into the mesh frame
//! without renormalising the direction, so the hit distance `t` is the same in both frames.
//!
//! Triangles are intersected with the watertight test of Woop, Benthin and Wald (JCGT 2013),
//! the one GPU ray-tracing hardware uses: a ray through a shared edge or vertex of a closed mesh
//! always hits one of its triangles, so no ray falls through the two triangles of a ground quad.

use crate::bvh::{BoxRay, Bvh4};
use crate::{Error, Result};
use glam::{Affine3A, Mat3A, Vec3};
use rayon::prelude::*;
use sylva_scene::{Aabb, Instance, Mesh};

/// Triangles per BLAS leaf at most.
const BLAS_LEAF: usize = 4;
/// Instances per TLAS leaf at most.
const TLAS_LEAF: usize = 1;
/// Primitive indices must fit 31 bits.
const MAX_PRIMS: usize = (1 << 31) - 1;

/// The closest intersection of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray direction as given (in units of its length), in (0, t_max].
    pub t: f32,
    /// Unit geometric normal in the world frame (the triangle's winding side; not yet flipped
    /// toward the ray).
    pub normal: Vec3,
    /// The triangle's material: an index into the scene's materials.
    pub material: u32,
}

/// One mesh's bottom-level structure.
#[derive(Clone, Debug, Default)]
struct Blas {
    bvh: Bvh4,
    /// Vertices of each triangle, in leaf order.
    verts: Vec<[Vec3; 3]>,
    /// Unit normal (v1 − v0) × (v2 − v0) in the mesh frame, in leaf order.
    normals: Vec<Vec3>,
    /// Material per triangle, in leaf order.
    materials: Vec<u32>,
}

/// One instance as the TLAS sees it.
#[derive(Clone, Copy, Debug)]
struct InstanceRec {
    world_to_mesh: Affine3A,
    /// Inverse transpose of the linear part of the mesh-to-world transform.
    normal_to_world: Mat3A,
    blas: u32,
}

/// An instanced scene ready for ray queries.
#[derive(Clone, Debug, Default)]
pub struct Accel {
    blas: Vec<Blas>,
    tlas: Bvh4,
    /// Instances in TLAS leaf order.
    instances: Vec<InstanceRec>,
}

/// Size figures of an [`Accel`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AccelStats {
    /// Bottom-level structures (unique meshes).
    pub blas: usize,
    /// Triangles stored over all BLAS (degenerate triangles dropped).
    pub triangles: usize,
    /// Instances in the TLAS.
    pub instances: usize,
    /// 4-wide nodes over all BLAS and the TLAS.
    pub nodes: usize,
    /// Bytes of nodes, triangles and instances.
    pub bytes: usize,
}

/// The watertight test's per-ray constants (Woop et al. 2013): the dominant axis `kz`, the two
/// others, and the shear that maps the ray onto +z.
#[derive(Clone, Copy, Debug)]
struct TriRay {
    o: Vec3,
    k: [usize; 3],
    s: [f32; 3],
}

impl TriRay {
    #[inline(always)]
    fn new(o: Vec3, d: Vec3) -> Self {
        let a = d.abs();
        let kz = if a.x > a.y {
            if a.x > a.z {
                0
            } else {
                2
            }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        TriRay {
            o,
            k: [kx, ky, kz],
            s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]],
        }
    }

    /// The hit distance with triangle `v` if it lies in (0, `t_max`].
    #[inline(always)]
    fn intersect(&self, v: &[Vec3; 3], t_max: f32) -> Option<f32> {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.s;
        let a = (v[0] - self.o).to_array();
        let b = (v[1] - self.o).to_array();
        let c = (v[2] - self.o).to_array();
        let ax = a[kx] - sx * a[kz];
        let ay = a[ky] - sy * a[kz];
        let bx = b[kx] - sx * b[kz];
        let by = b[ky] - sy * b[kz];
        let cx = c[kx] - sx * c[kz];
        let cy = c[ky] - sy * c[kz];
        let u = cx * by - cy * bx;
        let v_ = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v_ < 0.0 || w < 0.0) && (u > 0.0 || v_ > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v_ + w;
        if det == 0.0 {
            return None;
        }
        let t_scaled = (u * a[kz] + v_ * b[kz] + w * c[kz]) * sz;
        let ok = if det > 0.0 {
            t_scaled > 0.0 && t_scaled <= t_max * det
        } else {
            t_scaled < 0.0 && t_scaled >= t_max * det
        };
        ok.then(|| t_scaled / det)
    }
}

impl Blas {
    fn build(mesh: &Mesh, index: usize) -> Result<Blas> {
        if mesh.triangles.len() > MAX_PRIMS {
            return Err(Error::TooLarge {
                what: format!("mesh {index} `{}`", mesh.name),
                count: mesh.triangles.len(),
                max: MAX_PRIMS,
            });
        }
        // Degenerate triangles have no area, are never hit and are left out.
        let mut tris = Vec::with_capacity(mesh.triangles.len());
        let mut boxes = Vec::with_capacity(mesh.triangles.len());
        for (i, &mat) in mesh.materials.iter().enumerate() {
            let v = mesh.triangle(i);
            let n = (v[1] - v[0]).cross(v[2] - v[0]);
            let len = n.length();
            if len <= 0.0 || !len.is_finite() {
                continue;
            }
            let mut b = Aabb::EMPTY;
            for p in v {
                b.grow(p);
            }
            boxes.push(b);
            tris.push((v, n / len, mat));
        }
        let (bvh, order) = Bvh4::build(&boxes, BLAS_LEAF);
        let mut out = Blas {
            bvh,
            verts: Vec::with_capacity(order.len()),
            normals: Vec::with_capacity(order.len()),
            materials: Vec::with_capacity(order.len()),
        };
        for i in order {
            let (v, n, m) = tris[i as usize];
            out.verts.push(v);
            out.normals.push(n);
            out.materials.push(m);
        }
        Ok(out)
    }

    /// Closest triangle in (0, `t_max`] for the mesh-frame ray; lowers `t_max` to its distance.
    #[inline(always)]
    fn closest(&self, o: Vec3, d: Vec3, t_max: &mut f32) -> Option<u32> {
        let boxes = BoxRay::new(o, d);
        let tri = TriRay::new(o, d);
        let mut best = None;
        self.bvh.closest(&boxes, t_max, |first, count, t_max| {
            for p in first..first + count {
                if let Some(t) = tri.intersect(&self.verts[p as usize], *t_max) {
                    *t_max = t;
                    best = Some(p);
                }
            }
        });
        best
    }

    /// Whether any triangle lies in (0, `t_max`] along the mesh-frame ray.
    #[inline(always)]
    fn any(&self, o: Vec3, d: Vec3, t_max: f32) -> bool {
        let boxes = BoxRay::new(o, d);
        let tri = TriRay::new(o, d);
        self.bvh.any(&boxes, t_max, |first, count| {
            (first..first + count).any(|p| tri.intersect(&self.verts[p as usize], t_max).is_some())
        })
    }

    fn bytes(&self) -> usize {
        self.bvh.bytes()
            + self.verts.len() * std::mem::size_of::<[Vec3; 3]>()
            + self.normals.len() * std::mem::size_of::<Vec3>()
            + self.materials.len() * 4
    }
}

impl Accel {
    /// Builds one BLAS per mesh of `meshes` and a TLAS over `instances` (typically
    /// [`sylva_scene::Scene::traced_instances`], ghost copies included).
    ///
    /// # Errors
    /// An instance whose mesh index is out of range or whose transform cannot be inverted, or a
    /// mesh with more than 2³¹ − 1 triangles.
    pub fn build(meshes: &[Mesh], instances: &[Instance]) -> Result<Accel> {
        if instances.len() > MAX_PRIMS {
            return Err(Error::TooLarge {
                what: "the instance list".into(),
                count: instances.len(),
                max: MAX_PRIMS,
            });
        }
        // Only meshes that some instance uses get a BLAS.
        let mut used = vec![false; meshes.len()];
        for (i, inst) in instances.iter().enumerate() {
            let m = inst.mesh as usize;
            if m >= meshes.len() {
                return Err(Error::MeshIndex {
                    instance: i,
                    mesh: inst.mesh,
                    meshes: meshes.len(),
                });
            }
            used[m] = true;
        }
        let blas = meshes
            .par_iter()
            .enumerate()
            .map(|(i, m)| {
                if used[i] {
                    Blas::build(m, i)
                } else {
                    Ok(Blas::default())
                }
            })
            .collect::<Result<Vec<_>>>()?;
        let covers: Vec<Vec<Aabb>> = blas.iter().map(|b| b.bvh.cover()).collect();
        let mut recs = Vec::with_capacity(instances.len());
        let mut boxes = Vec::with_capacity(instances.len());
        for (i, inst) in instances.iter().enumerate() {
            let det = inst.transform.matrix3.determinant();
            let inv = inst.transform.inverse();
            if det == 0.0 || !det.is_finite() || !inv.is_finite() {
                return Err(Error::SingularTransform {
                    instance: i,
                    mesh: inst.mesh,
                    det,
                });
            }
            if blas[inst.mesh as usize].verts.is_empty() {
                continue;
            }
            recs.push(InstanceRec {
                world_to_mesh: inv,
                normal_to_world: inv.matrix3.transpose(),
                blas: inst.mesh,
            });
            // The union of the transformed boxes of the BLAS's second level: a rotated crown's
            // box stays close to the crown instead of growing to its rotated bounding box.
            boxes.push(
                covers[inst.mesh as usize]
                    .iter()
                    .map(|b| b.transformed(&inst.transform))
                    .fold(Aabb::EMPTY, Aabb::union),
            );
        }
        let (tlas, order) = Bvh4::build(&boxes, TLAS_LEAF);
        let instances = order.iter().map(|&i| recs[i as usize]).collect();
        Ok(Accel {
            blas,
            tlas,
            instances,
        })
    }

    /// The closest hit of the world ray from `o` along `d` (any non-zero length) with distance in
    /// (0, `t_max`], in units of |d|.
    pub fn closest_hit(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<Hit> {
        let mut t_best = t_max.min(f32::MAX);
        let ray = BoxRay::new(o, d);
        let mut best: Option<(u32, u32)> = None;
        self.tlas
            .closest(&ray, &mut t_best, |first, count, t_best| {
                for k in first..first + count {
                    let inst = &self.instances[k as usize];
                    let lo = inst.world_to_mesh.transform_point3(o);
                    let ld = inst.world_to_mesh.transform_vector3(d);
                    if let Some(tri) = self.blas[inst.blas as usize].closest(lo, ld, t_best) {
                        best = Some((k, tri));
                    }
                }
            });
        let (k, tri) = best?;
        let inst = &self.instances[k as usize];
        let blas = &self.blas[inst.blas as usize];
        let n = (inst.normal_to_world * blas.normals[tri as usize]).normalize();
        Some(Hit {
            t: t_best,
            normal: n,
            material: blas.materials[tri as usize],
        })
    }

    /// Whether anything lies along the world ray from `o` along `d` at distance in (0, `t_max`].
    pub fn any_hit(&self, o: Vec3, d: Vec3, t_max: f32) -> bool {
        let t_max = t_max.min(f32::MAX);
        let ray = BoxRay::new(o, d);
        self.tlas.any(&ray, t_max, |first, count| {
            (first..first + count).any(|k| {
                let inst = &self.instances[k as usize];
                let lo = inst.world_to_mesh.transform_point3(o);
                let ld = inst.world_to_mesh.transform_vector3(d);
                self.blas[inst.blas as usize].any(lo, ld, t_max)
            })
        })
    }

    /// Counts and memory.
    pub fn stats(&self) -> AccelStats {
        let nodes =
            self.tlas.node_count() + self.blas.iter().map(|b| b.bvh.node_count()).sum::<usize>();
        let bytes = self.tlas.bytes()
            + self.instances.len() * std::mem::size_of::<InstanceRec>()
            + self.blas.iter().map(Blas::bytes).sum::<usize>();
        AccelStats {
            blas: self.blas.iter().filter(|b| !b.verts.is_empty()).count(),
            triangles: self.blas.iter().map(|b| b.verts.len()).sum(),
            instances: self.instances.len(),
            nodes,
            bytes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use sylva_optics::rng::Rng;

    fn rv(r: &mut Rng) -> Vec3 {
        Vec3::new(r.next_f32(), r.next_f32(), r.next_f32())
    }

    fn random_mesh(n: usize, seed: u32) -> Mesh {
        let mut r = Rng::new(seed, 1, 2, 3);
        let mut m = Mesh {
            name: "soup".into(),
            ..Mesh::default()
        };
        for i in 0..n {
            let c = rv(&mut r) * 4.0 - 2.0;
            for _ in 0..3 {
                m.positions.push(c + (rv(&mut r) - 0.5) * 0.6);
            }
            let b = 3 * i as u32;
            m.triangles.push([b, b + 1, b + 2]);
            m.materials.push(i as u32 % 3);
        }
        m
    }

    /// Brute force over the flattened world triangles with the same watertight test.
    fn brute(
        meshes: &[Mesh],
        insts: &[Instance],
        o: Vec3,
        d: Vec3,
        t_max: f32,
    ) -> Option<(f32, Vec3, u32)> {
        let mut best: Option<(f32, Vec3, u32)> = None;
        for inst in insts {
            let mesh = &meshes[inst.mesh as usize];
            for i in 0..mesh.triangles.len() {
                let v = mesh.triangle(i).map(|p| inst.transform.transform_point3(p));
                let lim = best.map_or(t_max, |b| b.0);
                if let Some(t) = TriRay::new(o, d).intersect(&v, lim) {
                    let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
                    best = Some((t, n, mesh.materials[i]));
                }
            }
        }
        best
    }

    #[test]
    fn two_level_queries_match_brute_force() {
        let meshes = vec![random_mesh(300, 1), random_mesh(50, 2)];
        let mut r = Rng::new(5, 0, 0, 0);
        let mut insts = Vec::new();
        for i in 0..12u32 {
            let q = Quat::from_axis_angle((rv(&mut r) - 0.5).normalize(), 6.0 * r.next_f32());
            let s = Vec3::new(0.5 + r.next_f32(), 0.5 + r.next_f32(), 0.5 + r.next_f32());
            insts.push(Instance {
                mesh: i % 2,
                transform: Affine3A::from_scale_rotation_translation(s, q, rv(&mut r) * 10.0),
            });
        }
        let accel = Accel::build(&meshes, &insts).expect("valid");
        let mut hits = 0;
        for _ in 0..2000 {
            // Aimed near a random instance, so that most rays meet something.
            let o = rv(&mut r) * 14.0 - 2.0;
            let k = (r.next_u32() % insts.len() as u32) as usize;
            let target = Vec3::from(insts[k].transform.translation) + (rv(&mut r) - 0.5) * 3.0;
            let d = (target - o).normalize() * (0.5 + r.next_f32());
            let t_max = 20.0 * r.next_f32();
            let want = brute(&meshes, &insts, o, d, t_max);
            let got = accel.closest_hit(o, d, t_max);
            assert_eq!(accel.any_hit(o, d, t_max), want.is_some());
            match (want, got) {
                (None, None) => {}
                (Some((t, n, m)), Some(h)) => {
                    hits += 1;
                    assert!((h.t - t).abs() <= 1e-4 * (1.0 + t), "{} vs {t}", h.t);
                    assert_eq!(h.material, m);
                    assert!((h.normal - n).length() < 1e-3, "{} vs {n}", h.normal);
                    assert!(h.t > 0.0 && h.t <= t_max);
                }
                (w, g) => panic!("brute {w:?} vs accel {g:?}"),
            }
        }
        assert!(hits > 400, "only {hits} hits: the test would prove little");
    }

    #[test]
    fn rays_through_the_shared_diagonal_never_fall_through() {
        // A quad split along its diagonal; rays aimed exactly at diagonal points.
        let m = Mesh {
            name: "quad".into(),
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(100.0, 0.0, 0.0),
                Vec3::new(100.0, 100.0, 0.0),
                Vec3::new(0.0, 100.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            materials: vec![0, 0],
        };
        let insts = [Instance {
            mesh: 0,
            transform: Affine3A::IDENTITY,
        }];
        let accel = Accel::build(&[m], &insts).expect("valid");
        let mut r = Rng::new(8, 0, 0, 0);
        for _ in 0..20_000 {
            let s = r.next_f32() * 100.0;
            let d = Vec3::new(r.next_f32() - 0.5, r.next_f32() - 0.5, -1.0);
            let o = Vec3::new(s, s, 0.0) - d * 3.7;
            assert!(
                accel.closest_hit(o, d, 10.0).is_some(),
                "fell through at {s}"
            );
        }
    }

    #[test]
    fn t_max_is_inclusive_and_origin_exclusive() {
        let m = Mesh {
            name: "tri".into(),
            positions: vec![
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
            materials: vec![7],
        };
        let insts = [Instance {
            mesh: 0,
            transform: Affine3A::from_translation(Vec3::new(0.0, 0.0, 2.0)),
        }];
        let a = Accel::build(&[m], &insts).expect("valid");
        let h = a
            .closest_hit(Vec3::ZERO, Vec3::Z, 2.0)
            .expect("hit at t = 2");
        assert_eq!(h.t, 2.0);
        assert_eq!(h.material, 7);
        assert_eq!(h.normal, Vec3::Z);
        assert!(a.closest_hit(Vec3::ZERO, Vec3::Z, 1.999).is_none());
        assert!(!a.any_hit(Vec3::new(0.0, 0.0, 2.0), Vec3::Z, 5.0));
        assert!(a.any_hit(Vec3::ZERO, Vec3::Z * 0.5, 4.0));
        assert_eq!(a.stats().triangles, 1);
    }

    #[test]
    fn singular_transform_is_an_error() {
        let insts = [Instance {
            mesh: 0,
            transform: Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0)),
        }];
        let err = Accel::build(&[random_mesh(3, 1)], &insts).unwrap_err();
        assert!(err.to_string().contains("singular"), "{err}");
    }
}
