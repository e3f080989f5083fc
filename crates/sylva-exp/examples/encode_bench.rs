//! Times the output encoders on a 1000 × 1000 view like `scenes/perf/trees-300k.yaml`'s (red +
//! NIR + TIR: 8 EXR channels, the reflective and the thermal quick look), best of RUNS, on the
//! current rayon pool (`RAYON_NUM_THREADS` to change it). The channels are synthetic noise, or
//! those of a Sylva EXR file named by `FROM_EXR`; `ALL_EXR=1` also times the EXR compressions
//! none, RLE, ZIP1 (Sylva's), ZIP16 and PIZ.
//!
//! `FROM_EXR=out/perf/trees-300k/nadir.exr ALL_EXR=1 cargo run --release -p sylva-exp --example encode_bench -- [RUNS]`

use std::time::Instant;

/// A reproducible noisy image: `base` ± `spread`, uniform, from a 64-bit LCG.
fn noisy(seed: u64, n: usize, base: f32, spread: f32) -> Vec<f32> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            base + spread * (((s >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0)
        })
        .collect()
}

fn time<T>(runs: usize, f: impl Fn() -> T) -> (f64, T) {
    let mut best = f64::MAX;
    let mut out = f();
    for _ in 0..runs {
        let t = Instant::now();
        out = f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, out)
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let (w, h) = (1000u32, 1000u32);
    let n = (w * h) as usize;
    let channels: Vec<(String, Vec<f32>)> = match std::env::var_os("FROM_EXR") {
        Some(f) => from_exr(std::path::Path::new(&f)),
        None => synthetic(n),
    };
    run_all(w, h, &channels, runs);
}

/// The channels of an EXR file written by Sylva (1000 × 1000).
fn from_exr(path: &std::path::Path) -> Vec<(String, Vec<f32>)> {
    let img = exr::prelude::read_all_flat_layers_from_file(path).expect("readable EXR");
    img.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| {
            let v = match &c.sample_data {
                exr::prelude::FlatSamples::F32(v) => v.clone(),
                _ => panic!("f32 channels"),
            };
            (c.name.to_string(), v)
        })
        .collect()
}

fn synthetic(n: usize) -> Vec<(String, Vec<f32>)> {
    [
        ("red", 0.06, 0.05),
        ("red.stderr", 0.0, 0.0),
        ("nir", 0.3, 0.25),
        ("nir.stderr", 0.0, 0.0),
        ("tir.bt", 300.0, 6.0),
        ("tir.stderr", 0.0, 0.0),
        ("tir.radiance", 9.5, 1.0),
        ("tir.radiance.stderr", 0.0, 0.0),
    ]
    .iter()
    .enumerate()
    .map(|(i, &(name, base, spread))| (name.to_string(), noisy(i as u64, n, base, spread)))
    .collect()
}

fn run_all(w: u32, h: u32, channels: &[(String, Vec<f32>)], runs: usize) {
    let find = |n: &str| &channels.iter().find(|(c, _)| c == n).expect(n).1;
    let (t, exr) = time(runs, || {
        sylva_exp::output::encode_exr(w, h, channels, &[]).expect("exr")
    });
    println!("EXR, 8 channels: {t:.4} s, {} bytes", exr.len());
    let (t, png) = time(runs, || {
        sylva_exp::quicklook::reflective_png(w, h, [find("nir"), find("red"), find("red")])
            .expect("png")
    });
    println!("reflective PNG: {t:.4} s, {} bytes", png.len());
    let (t, png) = time(runs, || {
        sylva_exp::quicklook::thermal_png(w, h, find("tir.bt"), (294.0, 306.0)).expect("png")
    });
    println!("thermal PNG: {t:.4} s, {} bytes", png.len());
    if std::env::var_os("ALL_EXR").is_some() {
        compressions(w, h, channels, runs);
    }
}

fn compressions(w: u32, h: u32, channels: &[(String, Vec<f32>)], runs: usize) {
    use exr::prelude::*;
    for (name, c) in [
        ("none", Compression::Uncompressed),
        ("rle", Compression::RLE),
        ("zip1", Compression::ZIP1),
        ("zip16", Compression::ZIP16),
        ("piz", Compression::PIZ),
    ] {
        let (t, bytes) = time(runs, || {
            let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
                .iter()
                .map(|(n, v)| AnyChannel::new(n.as_str(), FlatSamples::F32(v.clone())))
                .collect();
            let encoding = Encoding {
                compression: c,
                blocks: Blocks::ScanLines,
                line_order: LineOrder::Increasing,
            };
            let layer = Layer::new(
                (w as usize, h as usize),
                LayerAttributes::default(),
                encoding,
                AnyChannels::sort(list),
            );
            let mut buf = std::io::Cursor::new(Vec::new());
            Image::from_layer(layer)
                .write()
                .to_buffered(&mut buf)
                .unwrap();
            buf.into_inner().len()
        });
        println!("EXR {name}: {t:.4} s, {bytes} bytes");
    }
}
