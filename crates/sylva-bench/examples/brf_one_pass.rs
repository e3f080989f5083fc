//! Issue 9 benchmark (not a test): the 31-view solar principal plane of forest385 (view zeniths
//! −75…75° in steps of 5°) rendered as 31 orthographic images at the experiment's settings (1 m
//! pixels, 16 spp) and as one directional-BRF sensor whose spp is chosen so that its image-mean
//! standard error is at most the orthographic one in red and NIR at every direction. Prints
//! both render times, the errors, the agreement and the speed-up.
//!
//! Run (release; the thermal band is left out of both, so that the comparison is the paper's
//! red and NIR): `cargo run --release -p sylva-bench --example brf_one_pass --
//! [scenes/forest385.yaml] [cells] [threads | vulkan]` (`vulkan`: the first ray-tracing GPU
//! instead of the CPU).
//!
//! The brf spp comes from a pilot render at 8 spp: the standard error falls as 1/sqrt(spp), so
//! spp = ceil(8 · max over directions and bands of (σ_brf / σ_ortho)² · 1.1); the final render
//! is checked and, should a direction still miss, re-run with the spp scaled up again. The
//! pilot's time is reported separately (and included in the second speed-up).

use std::error::Error;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;
use sylva_cpu::CpuRenderer;
use sylva_render::{BandKind, NoProgress, Render, RenderSpec, Renderer, Sensor, SensorKind};
use sylva_vk::{DeviceSelector, VulkanRenderer};

fn trace_seconds(r: &Render) -> f64 {
    r.timings
        .iter()
        .filter(|t| t.stage == "trace")
        .map(|t| t.seconds)
        .sum()
}

/// (BRF, standard error) per view and band.
fn brfs(r: &Render) -> Vec<Vec<(f64, f64)>> {
    r.views
        .iter()
        .map(|v| {
            v.bands
                .iter()
                .map(|b| {
                    let (m, e) = b.image_mean();
                    (PI * m, PI * e)
                })
                .collect()
        })
        .collect()
}

fn brf_spec(base: &RenderSpec, pp: &Sensor, cells: u32, spp: u32) -> RenderSpec {
    let mut s = base.clone();
    s.sensors = vec![Sensor {
        name: "brf".into(),
        kind: SensorKind::Brf { cells },
        views: pp.views.clone(),
        spp,
        stderr_target: None,
    }];
    s
}

/// The largest (σ_brf / σ_ortho)² over directions and bands.
fn worst_ratio2(brf: &[Vec<(f64, f64)>], ortho: &[Vec<(f64, f64)>]) -> f64 {
    brf.iter()
        .zip(ortho)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x.1 / y.1).powi(2)))
        .fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or("scenes/forest385.yaml", String::as_str);
    let cells: u32 = args.get(2).map_or(Ok(100), |s| s.parse())?;
    let backend = args.get(3).map_or("cpu", String::as_str);
    let t0 = Instant::now();
    let exp = sylva_exp::load(Path::new(path))?;
    let scene = exp.build_scene()?;
    println!(
        "{path}: scene built in {:.2} s ({} instances)",
        t0.elapsed().as_secs_f64(),
        scene.instances.len()
    );
    let mut spec = exp.render_spec(None);
    spec.bands
        .retain(|b| matches!(b.kind, BandKind::Reflective { .. }));
    let pp = spec
        .sensors
        .iter()
        .find(|s| s.name == "principal_plane")
        .cloned()
        .ok_or("the experiment has no `principal_plane` sensor")?;
    spec.sensors = vec![pp.clone()];
    let band_names: Vec<String> = spec.bands.iter().map(|b| b.name.clone()).collect();

    let mut renderer: Box<dyn Renderer> = if backend == "vulkan" {
        let mut vk = VulkanRenderer::new(DeviceSelector::Auto)?;
        // The images as before views shared launches, for the record.
        vk.set_max_views_per_launch(1);
        let apart = vk.resolve_and_render(&scene, &spec, &NoProgress)?;
        println!(
            "orthographic, one launch per view: trace {:.2} s, {} launches",
            trace_seconds(&apart),
            vk.last_stats().map_or(0, |s| s.launches)
        );
        vk.set_max_views_per_launch(u32::MAX);
        Box::new(vk)
    } else {
        let threads: Option<usize> = args.get(3).map(|s| s.parse()).transpose()?;
        Box::new(CpuRenderer::new(threads))
    };
    println!("device: {}", renderer.device());
    let ortho = renderer.resolve_and_render(&scene, &spec, &NoProgress)?;
    let ortho_s = trace_seconds(&ortho);
    let ob = brfs(&ortho);
    println!(
        "orthographic: {} views, {} spp, trace {ortho_s:.2} s, {:.1} M rays",
        ortho.views.len(),
        pp.spp,
        ortho.rays as f64 * 1e-6
    );

    let pilot_spp = 8;
    let pilot = renderer.resolve_and_render(
        &scene,
        &brf_spec(&spec, &pp, cells, pilot_spp),
        &NoProgress,
    )?;
    let pilot_s = trace_seconds(&pilot);
    let mut spp = (pilot_spp as f64 * worst_ratio2(&brfs(&pilot), &ob) * 1.1).ceil() as u32;
    spp = spp.max(1);
    println!("brf pilot: {cells}² cells, {pilot_spp} spp, trace {pilot_s:.2} s → {spp} spp");
    let (brf, bb) = loop {
        let r =
            renderer.resolve_and_render(&scene, &brf_spec(&spec, &pp, cells, spp), &NoProgress)?;
        let bb = brfs(&r);
        let w = worst_ratio2(&bb, &ob);
        if w <= 1.0 {
            break (r, bb);
        }
        println!("  {spp} spp: worst (σ_brf/σ_ortho)² = {w:.3}, again");
        spp = (spp as f64 * w * 1.05).ceil() as u32;
    };
    let brf_s = trace_seconds(&brf);
    println!(
        "brf: {cells}² cells, {spp} spp, trace {brf_s:.2} s, {:.1} M rays",
        brf.rays as f64 * 1e-6
    );

    println!();
    print!("{:>6}", "vz");
    for b in &band_names {
        print!(
            " | {:>9} {:>8} {:>9} {:>8} {:>6}",
            format!("{b} ortho"),
            "σ",
            "brf",
            "σ",
            "z"
        );
    }
    println!();
    let mut worst_z = 0.0f64;
    for (k, v) in pp.views.iter().enumerate() {
        print!("{:>6.0}", v.signed_zenith_deg.unwrap_or(v.zenith_deg));
        for b in 0..band_names.len() {
            let (a, sa) = ob[k][b];
            let (m, sm) = bb[k][b];
            let z = (m - a) / (sa * sa + sm * sm).sqrt();
            worst_z = worst_z.max(z.abs());
            print!(" | {a:>9.5} {sa:>8.5} {m:>9.5} {sm:>8.5} {z:>6.2}");
        }
        println!();
    }
    println!();
    println!(
        "largest |z| over {} comparisons: {worst_z:.2}",
        2 * pp.views.len()
    );
    println!(
        "speed-up (trace time, equal or smaller error everywhere): {:.2}× ({ortho_s:.2} s / {brf_s:.2} s); with the pilot: {:.2}×",
        ortho_s / brf_s,
        ortho_s / (brf_s + pilot_s)
    );
    // The error falls as 1/sqrt(spp) and the time grows as spp: at exactly the orthographic
    // error in the worst direction the brf sensor would take brf_s · (σ_brf / σ_ortho)².
    let w = worst_ratio2(&bb, &ob);
    println!(
        "at exactly equal worst error (σ² ∝ 1/spp): {:.2} s, speed-up {:.2}× (worst (σ_brf/σ_ortho)² = {w:.3} at {spp} spp)",
        brf_s * w,
        ortho_s / (brf_s * w)
    );
    Ok(())
}
