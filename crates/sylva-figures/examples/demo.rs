//! Draws the three figure kinds and the table from synthetic data into a directory, to look at
//! the layout: `cargo run -p sylva-figures --example demo -- OUT_DIR`.

use std::path::PathBuf;

use sylva_figures::*;

/// A deterministic pseudo-noise in [−1, 1].
fn noise(i: usize, k: u64) -> f64 {
    let mut z = (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ k;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn pp_panel(title: &str, y_label: &str, unit: &str, base: f64, amp: f64, se: f64) -> PpPanel {
    let x: Vec<f64> = (-15..=15).map(|i| i as f64 * 5.0).collect();
    // A bowl with a hotspot at +30° (the sun's side).
    let cpu: Vec<f64> = x
        .iter()
        .map(|v: &f64| base + amp * (0.3 * (v / 75.0).powi(2) + (-(v - 30.0).powi(2) / 50.0).exp()))
        .collect();
    let vk: Vec<f64> = cpu
        .iter()
        .enumerate()
        .map(|(i, c)| c + se * noise(i, 1))
        .collect();
    let series = |label: &str, y: Vec<f64>| Series {
        label: label.into(),
        x: x.clone(),
        stderr: Some(vec![se; y.len()]),
        y,
    };
    PpPanel {
        title: title.into(),
        x_label: VIEW_ZENITH_LABEL.into(),
        y_label: y_label.into(),
        unit: unit.into(),
        series: vec![series("CPU", cpu), series("Vulkan", vk)],
    }
}

fn scatter_panel(
    title: &str,
    what: &str,
    unit: &str,
    n: usize,
    base: f64,
    spread: f64,
    sd: f64,
) -> ScatterPanel {
    let cpu: Vec<f64> = (0..n)
        .map(|i| base + spread * (noise(i, 2) + 1.0).powi(2) / 4.0)
        .collect();
    let vk: Vec<f64> = cpu
        .iter()
        .enumerate()
        .map(|(i, c)| c + sd * noise(i, 3))
        .collect();
    ScatterPanel {
        title: title.into(),
        x_label: format!("CPU {what}"),
        y_label: format!("Vulkan {what}"),
        unit: unit.into(),
        names: ("Vulkan".into(), "CPU".into()),
        reference: cpu,
        test: vk,
    }
}

fn main() -> Result<()> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "figures-demo".into()),
    );
    let pp = [
        pp_panel("Red BRF", "BRF", "", 0.03, 0.03, 0.001),
        pp_panel("NIR BRF", "BRF", "", 0.25, 0.15, 0.004),
        pp_panel(
            "TIR BT anisotropy",
            "BT − BT(nadir) (K)",
            "K",
            -0.5,
            2.0,
            0.05,
        ),
    ];
    let mut out = principal_plane_figure(&pp, &dir.join("figure4"))?;
    let sc = [
        scatter_panel("Red BRF, 0.2 m", "BRF", "", 250_000, 0.0, 0.1, 0.004),
        scatter_panel("NIR BRF, 0.2 m", "BRF", "", 250_000, 0.05, 0.5, 0.017),
        scatter_panel("BT, 0.2 m", "BT (K)", "K", 250_000, 295.0, 15.0, 0.365),
        scatter_panel("Red BRF, 1.0 m", "BRF", "", 10_000, 0.0, 0.1, 0.002),
        scatter_panel("NIR BRF, 1.0 m", "BRF", "", 10_000, 0.05, 0.5, 0.008),
        scatter_panel("BT, 1.0 m", "BT (K)", "K", 10_000, 295.0, 15.0, 0.2),
    ];
    out.extend(scatter_figure(&sc, &dir.join("figure5"))?);
    let rows = vec![RunTimeRow {
        scene: "trees-50k".into(),
        backend: "vulkan".into(),
        device: "demo".into(),
        spp: 16,
        generate_s: 1.0,
        accel_build_s: 0.1,
        render_s: 2.0,
        write_s: 0.2,
        total_s: 3.4,
    }];
    write_runtime_markdown(&rows, &dir.join("table1.md"))?;
    write_runtime_csv(&rows, &dir.join("table1.csv"))?;
    for p in out {
        println!(
            "{} ({} bytes)",
            p.display(),
            std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0)
        );
    }
    Ok(())
}
