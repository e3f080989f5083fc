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
pub struct CpuRenderer {
    threads: usize,
    pool: Option<rayon::ThreadPool>,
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
        }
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
        let pool = self.pool()?;
        let t0 = Instant::now();
        let traced = scene.traced_instances();
        let accel = pool.install(|| Accel::build(&scene.meshes, &traced))?;
        let bvh_s = t0.elapsed().as_secs_f64();
        let world = World {
            accel: &accel,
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
}
