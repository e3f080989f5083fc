//! Times `PlanckTable::for_response` for the box band of `scenes/perf/trees-300k.yaml`'s TIR
//! band (10.5–12.5 µm) and for Landsat 8 TIRS B10's 1 nm response table, and prints a checksum
//! of what each table answers (brightness temperatures and dL/dT every 0.1 K), so that a faster
//! build can be shown to tabulate the same values.
//!
//! `cargo run --release -p sylva-optics --example planck_table_bench -- [RUNS]`

use std::time::Instant;
use sylva_optics::spectrum::Response;
use sylva_optics::thermal::PlanckTable;

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let b10 = sylva_optics::srf::sensor("landsat-8-tirs").expect("bundled")[0]
        .1
        .clone();
    let cases = [
        (
            "box 10.5-12.5 um",
            Response::Box {
                range_um: [10.5, 12.5],
            },
        ),
        ("landsat-8-tirs B10", Response::Table(b10)),
    ];
    for (name, response) in cases {
        let mut times = Vec::new();
        let mut table = None;
        for _ in 0..runs.max(1) {
            let t = Instant::now();
            table = Some(PlanckTable::for_response(response.clone()));
            times.push(t.elapsed().as_secs_f64());
        }
        let table = table.expect("one run");
        // Every 0.1 K: the table's temperature of the exact radiance, and its dL/dT.
        let (mut sum_t, mut sum_dt) = (0.0, 0.0);
        for i in 0..=3000 {
            let t = PlanckTable::T_MIN + 0.1 * i as f64;
            sum_t += table.temperature(table.radiance(t));
            sum_dt += table.radiance_dt(t);
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{name}: min {:.2} ms, median {:.2} ms over {} runs; sum T {sum_t:.9}, sum dL/dT {sum_dt:.12e}",
            times[0] * 1e3,
            times[times.len() / 2] * 1e3,
            times.len()
        );
    }
}
