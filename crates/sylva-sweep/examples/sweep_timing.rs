//! Times a sweep on the CPU renderer with reuse (one renderer, scenes and BVHs reused) against
//! no reuse (every point built and rendered from scratch, as separate `sylva run`s would), and
//! checks that both give the same table.
//!
//! `cargo run -p sylva-sweep --profile test --example sweep_timing -- scenes/sweeps/forest-lut.yaml [SPP] [THREADS]`

use std::time::Instant;
use sylva_cpu::CpuRenderer;
use sylva_render::{NoProgress, Renderer};
use sylva_sweep::{run_sweep, table_rows, SweepOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let file = args
        .get(1)
        .map_or("scenes/sweeps/forest-lut.yaml", String::as_str);
    let spp: Option<u32> = args.get(2).map(|s| s.parse()).transpose()?;
    let threads: Option<usize> = args.get(3).map(|s| s.parse()).transpose()?;
    let t = Instant::now();
    let sweep = sylva_sweep::load(std::path::Path::new(file))?;
    println!(
        "loaded {} points, {} parameters in {:.3} s",
        sweep.len(),
        sweep.parameters.len(),
        t.elapsed().as_secs_f64()
    );
    let out = tempfile::tempdir()?;

    let mut r = CpuRenderer::new(threads);
    let t = Instant::now();
    let report = run_sweep(
        &sweep,
        &mut r,
        &SweepOptions {
            output: Some(out.path().to_path_buf()),
            spp,
            ..SweepOptions::default()
        },
    )?;
    let with_reuse = t.elapsed().as_secs_f64();
    println!(
        "with reuse: {with_reuse:.3} s, {} renders, {} scene builds, {} accel builds, {} rows, {:.1} ms/point",
        report.renders,
        report.scene_builds,
        report.accel_builds,
        report.table.rows.len(),
        1e3 * with_reuse / report.renders as f64
    );
    for tm in &report.timings {
        println!("  {:12} {:.3} s", tm.stage, tm.seconds);
    }

    let t = Instant::now();
    let mut rows = Vec::new();
    let (mut t_gen, mut t_bvh) = (0.0, 0.0);
    for (k, p) in sweep.points.iter().enumerate() {
        let exp = sweep.experiment(k)?;
        let tg = Instant::now();
        let scene = exp.build_scene()?;
        t_gen += tg.elapsed().as_secs_f64();
        let mut fresh = CpuRenderer::new(threads);
        let render = fresh.resolve_and_render(&scene, &exp.render_spec(spp), &NoProgress)?;
        t_bvh += render
            .timings
            .iter()
            .filter(|t| t.stage == "bvh_build")
            .map(|t| t.seconds)
            .sum::<f64>();
        let tables = sylva_exp::summary::band_tables(&exp.bands);
        let summary = sylva_exp::summary_rows(&exp, &render, &tables)?;
        rows.extend(table_rows(k, &p.values, &summary));
    }
    let without = t.elapsed().as_secs_f64();
    println!(
        "without reuse: {without:.3} s (generate {t_gen:.3} s, bvh_build {t_bvh:.3} s), {:.1} ms/point",
        1e3 * without / sweep.len() as f64
    );
    println!(
        "tables identical: {}",
        format!("{:?}", rows) == format!("{:?}", report.table.rows)
    );
    Ok(())
}
