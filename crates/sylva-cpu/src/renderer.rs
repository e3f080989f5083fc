//! [`CpuRenderer`]: the `sylva_render::Renderer` of the CPU backend.

use crate::accel::Accel;
use crate::path::{render_pixel, PixelSums};
use crate::trace::World;
use crate::Error;
use rayon::prelude::*;
use std::time::Instant;
use sylva_render::{
    BandImage, Pass, PassView, Progress, Render, RenderSpec, Renderer, Timing, ViewImage,
};
use sylva_scene::Scene;

/// Edge of a square pixel tile, the unit of parallel work.
pub const TILE: u32 = 8;

/// The CPU reference renderer: an instanced two-level BVH and the path loop of
/// docs/PHYSICS_CHOICES.md on a rayon thread pool.
///
/// Output is bit-identical for any thread count: each pixel's samples are summed in sample order
/// in `f64` by one thread, and tiles are assembled in a fixed order.
///
/// The last acceleration structure built is kept, keyed by the scene's
/// [`Scene::geometry_hash`]: rendering the same geometry again (a sweep over optics,
/// temperatures, sun or views) skips the BVH build, and that render reports a `bvh_build` timing
/// of exactly 0 s. [`CpuRenderer::accel_builds`] counts the builds.
pub struct CpuRenderer {
    threads: usize,
    pool: Option<rayon::ThreadPool>,
    /// The last BVH built and the geometry hash of its scene.
    cached: Option<(String, Accel)>,
    accel_builds: u64,
}

impl CpuRenderer {
    /// A renderer on `threads` worker threads; `None` (or `Some(0)`) means one per logical core.
    /// The pool is created on the first render.
    pub fn new(threads: Option<usize>) -> Self {
        let threads = match threads {
            Some(n) if n > 0 => n,
            _ => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        CpuRenderer {
            threads,
            pool: None,
            cached: None,
            accel_builds: 0,
        }
    }

    /// How many times this renderer has built an acceleration structure (renders of a geometry
    /// equal to the previous render's reuse it and do not count).
    pub fn accel_builds(&self) -> u64 {
        self.accel_builds
    }

    /// Worker threads used.
    pub fn threads(&self) -> usize {
        self.threads
    }

    fn pool(&mut self) -> crate::Result<&rayon::ThreadPool> {
        if self.pool.is_none() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.threads)
                .thread_name(|i| format!("sylva-cpu-{i}"))
                .build()
                .map_err(|e| Error::ThreadPool {
                    threads: self.threads,
                    reason: e.to_string(),
                })?;
            self.pool = Some(pool);
        }
        Ok(self.pool.as_ref().expect("created above"))
    }
}

/// The CPU model from /proc/cpuinfo (`model name`), or a generic name where there is none.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| format!("{} CPU", std::env::consts::ARCH))
}

impl Renderer for CpuRenderer {
    fn backend(&self) -> &'static str {
        "cpu"
    }

    fn device(&self) -> String {
        format!("{}, {} threads", cpu_model(), self.threads)
    }

    fn render(
        &mut self,
        scene: &Scene,
        spec: &RenderSpec,
        progress: &dyn Progress,
    ) -> sylva_render::Result<Render> {
        let pass = Pass::new(scene, spec)?;
        self.pool()?;
        let key = scene.geometry_hash();
        let mut bvh_s = 0.0;
        if self.cached.as_ref().is_none_or(|(k, _)| *k != key) {
            // Drop the old BVH first so that two are never held at once.
            self.cached = None;
            let t0 = Instant::now();
            let traced = scene.traced_instances();
            let pool = self.pool.as_ref().expect("created above");
            let accel = pool.install(|| Accel::build(&scene.meshes, &traced))?;
            // A build always reports a positive time, so that 0 s means "reused".
            bvh_s = t0.elapsed().as_secs_f64().max(1e-9);
            self.accel_builds += 1;
            self.cached = Some((key, accel));
        }
        let pool = self.pool.as_ref().expect("created above");
        let accel = &self.cached.as_ref().expect("built or reused above").1;
        let world = World {
            accel,
            prism: pass.prism,
            periodic: pass.periodic,
        };
        let t1 = Instant::now();
        let mut views = Vec::with_capacity(pass.views.len());
        let mut rays = 0u64;
        for pv in &pass.views {
            let sensor = &spec.sensors[pv.sensor];
            let view = &sensor.views[pv.view];
            let name = if view.label.is_empty() {
                sensor.name.clone()
            } else {
                format!("{}_{}", sensor.name, view.label)
            };
            let (bands, nodata, r) = render_view(pool, &world, &pass, pv, &name, progress);
            rays += r;
            views.push(ViewImage {
                sensor: sensor.name.clone(),
                view: view.clone(),
                width: pv.grid.width,
                height: pv.grid.height,
                spp: pv.spp,
                bands,
                nodata,
            });
        }
        let trace_s = t1.elapsed().as_secs_f64();
        Ok(Render {
            backend: "cpu".into(),
            device: self.device(),
            views,
            timings: vec![
                Timing {
                    stage: "bvh_build".into(),
                    seconds: bvh_s,
                },
                Timing {
                    stage: "trace".into(),
                    seconds: trace_s,
                },
            ],
            rays,
        })
    }
}

/// Renders one view over tiles in parallel; returns its band images, its no-data pixel count
/// and the rays traced.
fn render_view(
    pool: &rayon::ThreadPool,
    world: &World,
    pass: &Pass,
    pv: &PassView,
    name: &str,
    progress: &dyn Progress,
) -> (Vec<BandImage>, u64, u64) {
    let (w, h) = (pv.grid.width, pv.grid.height);
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    progress.start(
        &format!("render {name}"),
        w as u64 * h as u64 * pv.spp as u64,
    );
    let tiles: Vec<(Vec<PixelSums>, u64)> = pool.install(|| {
        (0..tiles_x * tiles_y)
            .into_par_iter()
            .map(|ti| {
                let (tx, ty) = (ti % tiles_x, ti / tiles_x);
                let (c0, r0) = (tx * TILE, ty * TILE);
                let (c1, r1) = ((c0 + TILE).min(w), (r0 + TILE).min(h));
                let mut rays = 0u64;
                let mut px = Vec::with_capacity(((c1 - c0) * (r1 - r0)) as usize);
                for row in r0..r1 {
                    for col in c0..c1 {
                        px.push(render_pixel(world, pass, pv, col, row, &mut rays));
                    }
                }
                progress.advance(px.len() as u64 * pv.spp as u64);
                (px, rays)
            })
            .collect()
    });
    progress.finish();
    let n = pass.n_bands;
    let npx = (w * h) as usize;
    let mut sum = vec![vec![0.0f64; npx]; n];
    let mut sum_sq = vec![vec![0.0f64; npx]; n];
    let mut nodata = vec![false; npx];
    let mut rays = 0u64;
    for (ti, (px, r)) in tiles.iter().enumerate() {
        rays += r;
        let ti = ti as u32;
        let (c0, r0) = ((ti % tiles_x) * TILE, (ti / tiles_x) * TILE);
        let c1 = (c0 + TILE).min(w);
        let tw = c1 - c0;
        for (k, p) in px.iter().enumerate() {
            let k = k as u32;
            let i = ((r0 + k / tw) * w + c0 + k % tw) as usize;
            nodata[i] = p.nodata;
            for b in 0..n {
                sum[b][i] = p.sum[b];
                sum_sq[b][i] = p.sum_sq[b];
            }
        }
    }
    let bands = (0..n)
        .map(|b| BandImage::from_sums(&sum[b], &sum_sq[b], pv.spp, &nodata))
        .collect();
    let nodata_count = nodata.iter().filter(|&&x| x).count() as u64;
    (bands, nodata_count, rays)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_names_the_cpu_and_the_threads() {
        let r = CpuRenderer::new(Some(3));
        assert_eq!(r.threads(), 3);
        assert_eq!(r.backend(), "cpu");
        assert!(r.device().ends_with(", 3 threads"), "{}", r.device());
        assert!(CpuRenderer::new(None).threads() >= 1);
        assert_eq!(
            CpuRenderer::new(Some(0)).threads(),
            CpuRenderer::new(None).threads()
        );
    }

    /// A 4 m tile: soil ground and one tilted square leaf above it.
    fn small_scene(soil_r: f32, leaf_z: f32) -> Scene {
        use glam::{Affine3A, Vec3};
        use std::collections::BTreeMap;
        use sylva_optics::surface::Optics;
        use sylva_scene::{Boundary, Instance, Material, Mesh, Tile};
        let mut s = Scene::new(Tile {
            x: [0.0, 4.0],
            y: [0.0, 4.0],
            boundary: Boundary::Periodic,
        });
        let mat = |name: &str, r: f32, t: f32| Material {
            name: name.into(),
            optics: BTreeMap::from([(
                "nir".to_string(),
                Optics {
                    reflectance: r,
                    transmittance: t,
                },
            )]),
            temperature: None,
        };
        let soil = s.add_material(mat("soil", soil_r, 0.0));
        let leaf = s.add_material(mat("leaf", 0.45, 0.45));
        s.add_flat_ground(0.0, soil);
        let m = s.add_mesh(Mesh {
            name: "leaf".into(),
            positions: vec![
                Vec3::new(-1.0, -1.0, -0.3),
                Vec3::new(1.0, -1.0, -0.3),
                Vec3::new(1.0, 1.0, 0.3),
                Vec3::new(-1.0, 1.0, 0.3),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            materials: vec![leaf, leaf],
        });
        s.instances.push(Instance {
            mesh: m,
            transform: Affine3A::from_translation(Vec3::new(2.0, 2.0, leaf_z)),
        });
        s
    }

    fn small_spec() -> RenderSpec {
        use sylva_render::{Band, BandKind, Sensor, SensorKind, Sun, View};
        RenderSpec {
            bands: vec![Band {
                name: "nir".into(),
                range_um: Some([0.85, 1.0]),
                kind: BandKind::Reflective {
                    direct_fraction: 0.9,
                },
            }],
            sun: Sun {
                zenith_deg: 30.0,
                azimuth_deg: 120.0,
            },
            sensors: vec![Sensor {
                name: "nadir".into(),
                kind: SensorKind::Orthographic {
                    resolution_m: 0.5,
                    footprint: None,
                    z_ref: None,
                },
                views: vec![View {
                    label: String::new(),
                    zenith_deg: 0.0,
                    azimuth_deg: 0.0,
                    signed_zenith_deg: None,
                }],
                spp: 4,
            }],
            min_depth: 3,
            max_depth: 64,
            seed: 5,
        }
    }

    fn bvh_seconds(r: &Render) -> f64 {
        r.timings
            .iter()
            .find(|t| t.stage == "bvh_build")
            .expect("a bvh_build timing")
            .seconds
    }

    /// The BVH is built once per geometry: re-rendering the same geometry, with other optics or
    /// another spec, reuses it (bvh_build 0 s) and gives the same images as a fresh renderer;
    /// moving an instance builds it again.
    #[test]
    fn the_bvh_is_reused_while_the_geometry_is_unchanged() {
        let progress = sylva_render::NoProgress;
        let spec = small_spec();
        let mut r = CpuRenderer::new(Some(2));
        assert_eq!(r.accel_builds(), 0);
        let a = r
            .render(&small_scene(0.2, 1.0), &spec, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 1);
        assert!(bvh_seconds(&a) > 0.0);
        let b = r
            .render(&small_scene(0.2, 1.0), &spec, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 1);
        assert_eq!(bvh_seconds(&b), 0.0);
        assert_eq!(a.views, b.views);
        // Other optics: same geometry, reused, and the images of a fresh renderer.
        let bright = small_scene(0.6, 1.0);
        let c = r.render(&bright, &spec, &progress).expect("render");
        assert_eq!(r.accel_builds(), 1);
        assert_eq!(bvh_seconds(&c), 0.0);
        assert_ne!(c.views, a.views);
        let fresh = CpuRenderer::new(Some(1))
            .render(&bright, &spec, &progress)
            .expect("render");
        assert_eq!(c.views, fresh.views);
        // Another sun: reused too.
        let mut other = spec.clone();
        other.sun.zenith_deg = 50.0;
        r.render(&bright, &other, &progress).expect("render");
        assert_eq!(r.accel_builds(), 1);
        // Moved geometry: rebuilt, and again equal to a fresh render.
        let moved = small_scene(0.6, 1.5);
        let d = r.render(&moved, &spec, &progress).expect("render");
        assert_eq!(r.accel_builds(), 2);
        assert!(bvh_seconds(&d) > 0.0);
        let fresh = CpuRenderer::new(Some(1))
            .render(&moved, &spec, &progress)
            .expect("render");
        assert_eq!(d.views, fresh.views);
    }
}
