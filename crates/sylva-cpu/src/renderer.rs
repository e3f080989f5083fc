//! [`CpuRenderer`]: the `sylva_render::Renderer` of the CPU backend.

use crate::accel::Accel;
use crate::brf;
use crate::path::{render_pixel, PixelSums};
use crate::trace::World;
use crate::Error;
use rayon::prelude::*;
use std::time::Instant;
use sylva_render::brf_moments::{direction_bands, moments};
use sylva_render::rounds::next_round;
use sylva_render::{
    BandImage, Pass, PassCamera, PassView, Progress, Render, Renderer, Timing, ViewImage,
};
use sylva_scene::Scene;

/// Edge of a square pixel tile, the unit of parallel work.
pub const TILE: u32 = 8;

/// Most worker threads a [`CpuRenderer`] starts (more are clamped to it): 1024, far above any
/// machine's cores, and low enough that creating the pool cannot exhaust the system.
pub const MAX_THREADS: usize = 1024;
/// Paths per pass over a view's tiles, about: a round of more samples than this over the
/// view's pixels is taken in blocks of samples, with a check of [`Progress::cancelled`]
/// between blocks (besides the check before each tile), so that a small image at many samples
/// per pixel stops promptly too.
const CANCEL_CHECK_PATHS: u64 = 1 << 18;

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
    /// A renderer on `threads` worker threads (at most [`MAX_THREADS`]); `None` (or `Some(0)`)
    /// means one per logical core. The pool is created on the first render.
    pub fn new(threads: Option<usize>) -> Self {
        let threads = match threads {
            Some(n) if n > 0 => n,
            _ => std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
        .min(MAX_THREADS);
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
        pass: &Pass,
        progress: &dyn Progress,
    ) -> sylva_render::Result<Render> {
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
        let mut i = 0;
        while i < pass.views.len() {
            let pv = &pass.views[i];
            let sensor = &pass.spec.sensors[pv.sensor];
            if pv.camera == PassCamera::Brf {
                // The directions of one brf sensor are consecutive and share their samples.
                let j = i + pass.views[i..]
                    .iter()
                    .take_while(|v| v.sensor == pv.sensor && v.camera == PassCamera::Brf)
                    .count();
                let group = &pass.views[i..j];
                let (images, r) = render_brf(pool, &world, pass, group, &sensor.name, progress)?;
                rays += r;
                for (v, (bands, spp)) in group.iter().zip(images) {
                    views.push(ViewImage {
                        sensor: sensor.name.clone(),
                        view: sensor.views[v.view].clone(),
                        width: 1,
                        height: 1,
                        spp,
                        bands,
                        nodata: 0,
                        gap: None,
                    });
                }
                i = j;
                continue;
            }
            let view = &sensor.views[pv.view];
            let name = if view.label.is_empty() {
                sensor.name.clone()
            } else {
                format!("{}_{}", sensor.name, view.label)
            };
            let img = render_view(pool, &world, pass, pv, &name, progress)?;
            rays += img.rays;
            views.push(ViewImage {
                sensor: sensor.name.clone(),
                view: view.clone(),
                width: pv.grid.width,
                height: pv.grid.height,
                spp: img.spp,
                bands: img.bands,
                nodata: img.nodata,
                gap: img.gap,
            });
            i += 1;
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

/// A rendered image view.
struct ViewOut {
    bands: Vec<BandImage>,
    gap: Option<BandImage>,
    nodata: u64,
    spp: u32,
    rays: u64,
}

/// Renders one image view (orthographic or camera) over tiles in parallel, in rounds while
/// `next_round` asks for more samples (one round without a target).
///
/// # Errors
/// [`sylva_render::Error::Cancelled`] when `progress` asks to stop: tiles not yet started are
/// skipped, and the round's partial sums are discarded.
fn render_view(
    pool: &rayon::ThreadPool,
    world: &World,
    pass: &Pass,
    pv: &PassView,
    name: &str,
    progress: &dyn Progress,
) -> sylva_render::Result<ViewOut> {
    let (w, h) = (pv.grid.width, pv.grid.height);
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    let tile_rect = |ti: u32| {
        let (tx, ty) = (ti % tiles_x, ti / tiles_x);
        let (c0, r0) = (tx * TILE, ty * TILE);
        (c0, r0, (c0 + TILE).min(w), (r0 + TILE).min(h))
    };
    // Per tile: its pixels' sums (row-major inside the tile), kept across rounds.
    let mut tiles: Vec<Vec<PixelSums>> = (0..tiles_x * tiles_y)
        .map(|ti| {
            let (c0, r0, c1, r1) = tile_rect(ti);
            (r0..r1)
                .flat_map(|row| (c0..c1).map(move |col| (col, row)))
                .map(|(col, row)| PixelSums::new(pv, col, row))
                .collect()
        })
        .collect();
    let mut done = 0u32;
    let mut total = pv.spp;
    let mut rays = 0u64;
    loop {
        let round = done..total;
        let what = if done == 0 {
            format!("render {name}")
        } else {
            format!("render {name} (to {total} spp)")
        };
        progress.start(&what, w as u64 * h as u64 * (total - done) as u64);
        // The round in blocks of samples, so that a cancel is seen between blocks even when
        // the image is one tile; each pixel still adds its samples in sample order.
        let block = (CANCEL_CHECK_PATHS / (w as u64 * h as u64).max(1)).max(1) as u32;
        let mut s0 = round.start;
        while s0 < round.end {
            let samples = s0..round.end.min(s0.saturating_add(block));
            let tile_rays: Vec<u64> = pool.install(|| {
                tiles
                    .par_iter_mut()
                    .enumerate()
                    .map(|(ti, px)| {
                        if progress.cancelled() {
                            return 0;
                        }
                        let (c0, r0, c1, _) = tile_rect(ti as u32);
                        let tw = c1 - c0;
                        let mut rays = 0u64;
                        for (k, p) in px.iter_mut().enumerate() {
                            let k = k as u32;
                            let (col, row) = (c0 + k % tw, r0 + k / tw);
                            render_pixel(world, pass, pv, col, row, samples.clone(), p, &mut rays);
                        }
                        progress.advance(px.len() as u64 * samples.len() as u64);
                        rays
                    })
                    .collect()
            });
            if progress.cancelled() {
                progress.finish();
                return Err(sylva_render::Error::Cancelled);
            }
            rays += tile_rays.iter().sum::<u64>();
            s0 = samples.end;
        }
        progress.finish();
        done = total;
        let out = assemble(pass, pv, &tiles, &tile_rect, done);
        match next_round(pass, pv, &out.bands, done) {
            Some(t) => total = t,
            None => return Ok(ViewOut { rays, ..out }),
        }
    }
}

/// The band images (and the fisheye's gap image) of a view from its tiles' sums after `spp`
/// samples per pixel.
fn assemble(
    pass: &Pass,
    pv: &PassView,
    tiles: &[Vec<PixelSums>],
    tile_rect: &dyn Fn(u32) -> (u32, u32, u32, u32),
    spp: u32,
) -> ViewOut {
    let w = pv.grid.width;
    let n = pass.n_bands;
    let npx = (w * pv.grid.height) as usize;
    let mut sum = vec![vec![0.0f64; npx]; n];
    let mut sum_sq = vec![vec![0.0f64; npx]; n];
    let mut gaps = vec![0.0f64; npx];
    let mut nodata = vec![false; npx];
    for (ti, px) in tiles.iter().enumerate() {
        let (c0, r0, c1, _) = tile_rect(ti as u32);
        let tw = c1 - c0;
        for (k, p) in px.iter().enumerate() {
            let k = k as u32;
            let i = ((r0 + k / tw) * w + c0 + k % tw) as usize;
            nodata[i] = p.nodata;
            gaps[i] = p.gaps;
            for b in 0..n {
                sum[b][i] = p.sum[b];
                sum_sq[b][i] = p.sum_sq[b];
            }
        }
    }
    let bands = (0..n)
        .map(|b| BandImage::from_sums(&sum[b], &sum_sq[b], spp, &nodata))
        .collect();
    // An indicator's square is itself.
    let gap = matches!(pv.camera, PassCamera::Fisheye(_))
        .then(|| BandImage::from_sums(&gaps, &gaps, spp, &nodata));
    ViewOut {
        bands,
        gap,
        nodata: nodata.iter().filter(|&&x| x).count() as u64,
        spp,
        rays: 0,
    }
}

/// One direction of a brf sensor: its band images and the spp used.
type DirectionImages = (Vec<BandImage>, u32);

/// Cells per unit of parallel work of a brf sensor.
const BRF_CHUNK: usize = 16;

/// Renders the directions `group` of one brf sensor from one set of shared samples, in rounds while
/// `next_round` asks for more samples for any direction; returns each direction's band images
/// (1 × 1: the tile's mean radiance and its standard error) with the spp used,
/// and the rays traced.
///
/// # Errors
/// [`sylva_render::Error::Cancelled`] when `progress` asks to stop (checked between chunks of
/// cells).
fn render_brf(
    pool: &rayon::ThreadPool,
    world: &World,
    pass: &Pass,
    group: &[PassView],
    name: &str,
    progress: &dyn Progress,
) -> sylva_render::Result<(Vec<DirectionImages>, u64)> {
    let grid = group[0].grid;
    let cells = (grid.width * grid.height) as usize;
    let n = pass.n_bands;
    let k = group.len();
    let stride = k * moments(n);
    // Per cell, per direction: the moments of `sylva_render::brf_moments` (see `brf::slot`).
    let mut sums = vec![0.0f64; cells * stride];
    let mut done = 0u32;
    let mut total = group[0].spp;
    let mut rays = 0u64;
    loop {
        let round = done..total;
        progress.start(
            &format!("render {name} ({k} directions, to {total} spp)"),
            cells as u64 * (total - done) as u64,
        );
        let chunk_rays: Vec<u64> = pool.install(|| {
            sums.par_chunks_mut(BRF_CHUNK * stride)
                .enumerate()
                .map(|(ci, chunk)| {
                    if progress.cancelled() {
                        return 0;
                    }
                    let mut scratch = brf::Scratch::new(k);
                    let mut rays = 0u64;
                    for (j, cell_sums) in chunk.chunks_mut(stride).enumerate() {
                        let c = (ci * BRF_CHUNK + j) as u32;
                        let (col, row) = (c % grid.width, c / grid.width);
                        brf::render_cell(
                            world,
                            pass,
                            group,
                            col,
                            row,
                            round.clone(),
                            cell_sums,
                            &mut scratch,
                            &mut rays,
                        );
                    }
                    progress.advance((chunk.len() / stride) as u64 * round.len() as u64);
                    rays
                })
                .collect()
        });
        progress.finish();
        if progress.cancelled() {
            return Err(sylva_render::Error::Cancelled);
        }
        rays += chunk_rays.iter().sum::<u64>();
        done = total;
        let images: Vec<Vec<BandImage>> = (0..k)
            .map(|kk| {
                direction_bands(n, cells, done, |c, q| {
                    sums[c * stride + brf::slot(kk, q, n)]
                })
            })
            .collect();
        let next = group
            .iter()
            .zip(&images)
            .filter_map(|(pv, bands)| next_round(pass, pv, bands, done))
            .max();
        match next {
            Some(t) => total = t,
            None => return Ok((images.into_iter().map(|b| (b, done)).collect(), rays)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sylva_render::RenderSpec;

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
                srf: None,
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
                views: vec![View::nadir()],
                spp: 4,
                stderr_target: None,
            }],
            min_depth: 3,
            max_depth: 64,
            seed: 5,
            surround: sylva_render::Surround::NoData,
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
            .resolve_and_render(&small_scene(0.2, 1.0), &spec, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 1);
        assert!(bvh_seconds(&a) > 0.0);
        let b = r
            .resolve_and_render(&small_scene(0.2, 1.0), &spec, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 1);
        assert_eq!(bvh_seconds(&b), 0.0);
        assert_eq!(a.views, b.views);
        // Other optics: same geometry, reused, and the images of a fresh renderer.
        let bright = small_scene(0.6, 1.0);
        let c = r
            .resolve_and_render(&bright, &spec, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 1);
        assert_eq!(bvh_seconds(&c), 0.0);
        assert_ne!(c.views, a.views);
        let fresh = CpuRenderer::new(Some(1))
            .resolve_and_render(&bright, &spec, &progress)
            .expect("render");
        assert_eq!(c.views, fresh.views);
        // Another sun: reused too.
        let mut other = spec.clone();
        other.sun.zenith_deg = 50.0;
        r.resolve_and_render(&bright, &other, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 1);
        // Moved geometry: rebuilt, and again equal to a fresh render.
        let moved = small_scene(0.6, 1.5);
        let d = r
            .resolve_and_render(&moved, &spec, &progress)
            .expect("render");
        assert_eq!(r.accel_builds(), 2);
        assert!(bvh_seconds(&d) > 0.0);
        let fresh = CpuRenderer::new(Some(1))
            .resolve_and_render(&moved, &spec, &progress)
            .expect("render");
        assert_eq!(d.views, fresh.views);
    }

    /// Asks to stop once `after` units are done, and counts the units done.
    struct CancelAfter {
        after: u64,
        total: std::sync::atomic::AtomicU64,
        done: std::sync::atomic::AtomicU64,
    }

    impl CancelAfter {
        fn new(after: u64) -> CancelAfter {
            CancelAfter {
                after,
                total: 0.into(),
                done: 0.into(),
            }
        }
    }

    impl Progress for CancelAfter {
        fn start(&self, _: &str, total: u64) {
            self.total
                .fetch_add(total, std::sync::atomic::Ordering::SeqCst);
        }
        fn advance(&self, n: u64) {
            self.done.fetch_add(n, std::sync::atomic::Ordering::SeqCst);
        }
        fn finish(&self) {}
        fn cancelled(&self) -> bool {
            self.done.load(std::sync::atomic::Ordering::SeqCst) >= self.after
        }
    }

    /// A cancelled progress stops the render between tiles with `Error::Cancelled`, most
    /// tiles unrendered, and the renderer renders normally afterwards.
    #[test]
    fn a_cancelled_progress_stops_the_render_between_tiles() {
        let mut spec = small_spec();
        // 80 × 80 pixels: 100 tiles of 8 × 8.
        spec.sensors[0].kind = sylva_render::SensorKind::Orthographic {
            resolution_m: 0.05,
            footprint: None,
            z_ref: None,
        };
        let scene = small_scene(0.2, 1.0);
        let mut r = CpuRenderer::new(Some(2));
        let progress = CancelAfter::new(1);
        let e = r
            .resolve_and_render(&scene, &spec, &progress)
            .expect_err("cancelled");
        assert!(matches!(e, sylva_render::Error::Cancelled), "{e:?}");
        let (done, total) = (
            progress.done.load(std::sync::atomic::Ordering::SeqCst),
            progress.total.load(std::sync::atomic::Ordering::SeqCst),
        );
        assert_eq!(total, 80 * 80 * 4);
        // At most one tile per thread was under way when the flag went up.
        assert!(done <= 2 * 64 * 4, "{done} of {total} samples done");
        // Stopped before any sample: nothing rendered at all.
        let never = CancelAfter::new(0);
        let e = r
            .resolve_and_render(&scene, &spec, &never)
            .expect_err("cancelled");
        assert!(matches!(e, sylva_render::Error::Cancelled), "{e:?}");
        assert_eq!(never.done.load(std::sync::atomic::Ordering::SeqCst), 0);
        // One tile at many samples per pixel stops between blocks of samples.
        let mut one_tile = small_spec();
        one_tile.sensors[0].spp = 1_000_000;
        let progress = CancelAfter::new(1);
        let e = r
            .resolve_and_render(&scene, &one_tile, &progress)
            .expect_err("cancelled");
        assert!(matches!(e, sylva_render::Error::Cancelled), "{e:?}");
        let done = progress.done.load(std::sync::atomic::Ordering::SeqCst);
        assert!(done <= CANCEL_CHECK_PATHS, "{done} samples done");
        // The renderer is unharmed: the next render equals a fresh renderer's.
        let progress = sylva_render::NoProgress;
        let a = r
            .resolve_and_render(&scene, &spec, &progress)
            .expect("render");
        let b = CpuRenderer::new(Some(1))
            .resolve_and_render(&scene, &spec, &progress)
            .expect("render");
        assert_eq!(a.views, b.views);
    }
}
