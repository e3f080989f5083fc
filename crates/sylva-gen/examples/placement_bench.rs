//! Times `placement::random` for the perf scenes' forest (`scenes/perf/trees-300k.yaml`:
//! 300,000 trees 2 m apart on a 2449.4897 m periodic tile) and prints a checksum of the
//! positions, so that a faster placement can be shown to place the same trees.
//!
//! `cargo run --release -p sylva-gen --example placement_bench -- [COUNT] [RUNS]`

use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(300_000);
    let runs: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    // The perf scenes keep 20 m² per tree.
    let side = (20.0 * count as f64).sqrt();
    let mut times = Vec::new();
    let mut checksum = 0u64;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let placed = sylva_gen::placement::random([[0.0, side], [0.0, side]], count, 2.0, true, 1)
            .expect("placement");
        times.push(t.elapsed().as_secs_f64());
        // FNV-1a over the coordinates' bits.
        checksum = placed
            .iter()
            .flat_map(|p| p.xy)
            .fold(0xcbf2_9ce4_8422_2325, |h, v| {
                (h ^ v.to_bits()).wrapping_mul(0x100_0000_01b3)
            });
    }
    times.sort_by(f64::total_cmp);
    println!(
        "placement::random {count} points: min {:.4} s, median {:.4} s over {} runs; checksum {checksum:016x}",
        times[0],
        times[times.len() / 2],
        times.len()
    );
}
