//! Times `Experiment::build_scene` of an experiment (default: the issue-4 generation benchmark,
//! `scenes/bench/generate-300k.yaml`) and prints the build report, the scene's size and the
//! process's peak resident memory.
//!
//! `cargo run --release -p sylva-exp --example generate_bench -- [EXP.yaml] [RUNS]`

use std::time::Instant;

fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let file = args.next().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/bench/generate-300k.yaml"
        )
        .into()
    });
    let runs: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    let t = Instant::now();
    let exp = match sylva_exp::load(std::path::Path::new(&file)) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!("load: {:.3} s", t.elapsed().as_secs_f64());
    let mut times = Vec::new();
    for _ in 1..runs.max(1) {
        let t = Instant::now();
        let built = exp.build_scene_with_report();
        times.push(t.elapsed().as_secs_f64());
        // Each scene is dropped before the next is built, so the peak memory is one scene's.
        if let Err(e) = built {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
    let t = Instant::now();
    let (scene, report) = exp.build_scene_with_report().expect("built before");
    times.push(t.elapsed().as_secs_f64());
    for l in report.lines() {
        println!("{l}");
    }
    let s = scene.stats();
    println!(
        "scene: {} unique meshes, {} instances, {} unique triangles, {} instanced triangles",
        s.meshes, s.instances, s.unique_triangles, s.instanced_triangles
    );
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    println!(
        "build_scene: {} runs, min {:.3} s, median {:.3} s, max {:.3} s",
        sorted.len(),
        sorted[0],
        sorted[sorted.len() / 2],
        sorted[sorted.len() - 1]
    );
    let mesh_bytes: usize = scene
        .meshes
        .iter()
        .map(|m| m.positions.len() * 12 + m.triangles.len() * 16)
        .sum();
    println!(
        "scene memory: meshes {:.1} MB, instances {:.1} MB",
        mesh_bytes as f64 / 1e6,
        (scene.instances.len() * std::mem::size_of::<sylva_scene::Instance>()) as f64 / 1e6
    );
    if let Some(kib) = peak_rss_kib() {
        println!("peak RSS: {:.1} MB", kib as f64 / 1024.0);
    }
}
