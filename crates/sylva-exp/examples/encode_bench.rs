//! Times the output encoders on a 1000 × 1000 view like `scenes/perf/trees-300k.yaml`'s (red +
//! NIR + TIR: 8 EXR channels, the reflective and the thermal quick look, the 6-band GeoTIFF),
//! best of RUNS, on the current rayon pool (`RAYON_NUM_THREADS` to change it). The channels
//! are synthetic noise, or those of a Sylva EXR file named by `FROM_EXR`; `ALL_EXR=1` times
//! every `exr_compression` (none, rle, zips (the default), zip, piz), else only the default.
//!
//! `FROM_EXR=out/perf/trees-300k/nadir.exr ALL_EXR=1 cargo run --release -p sylva-exp --example encode_bench -- [RUNS]`

use std::time::Instant;
use sylva_exp::exr_file::encode_exr;
use sylva_exp::geotiff::GeoBand;
use sylva_exp::ExrCompression;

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

/// CPU seconds of this process so far, every thread's (user + system).
fn cpu_seconds() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage fills the struct it is given.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// The best wall time over `runs` calls of `f`, the CPU time of that call, and `f`'s result.
/// On a shared machine the CPU time is the steadier figure.
fn time<T>(runs: usize, f: impl Fn() -> T) -> (String, T) {
    let mut best = (f64::MAX, 0.0);
    let mut out = f();
    for _ in 0..runs {
        let (t, c) = (Instant::now(), cpu_seconds());
        out = f();
        let wall = t.elapsed().as_secs_f64();
        if wall < best.0 {
            best = (wall, cpu_seconds() - c);
        }
    }
    (format!("{:.4} s (CPU {:.3} s)", best.0, best.1), out)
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
    let list: Vec<(&str, &[f32])> = channels
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let all = std::env::var_os("ALL_EXR").is_some();
    for c in ExrCompression::ALL {
        if !all && c != ExrCompression::default() {
            continue;
        }
        let (t, exr) = time(runs, || encode_exr(w, h, &list, &[], c).expect("exr"));
        println!(
            "EXR {}, {} channels: {t}, {} bytes",
            c.as_str(),
            list.len(),
            exr.len()
        );
    }
    if all {
        let (t, bytes) = time(runs, || exr_crate_zips(w, h, channels));
        println!("EXR zips by the exr crate's writer (before issue 17): {t}, {bytes} bytes");
    }
    // The brightness temperature and its standard error from the radiance, as a run computes
    // them before encoding (the perf scene's box band 7.5–14 µm).
    let table = sylva_optics::thermal::PlanckTable::new([7.5, 14.0]);
    let (radiance, radiance_se) = (find("tir.radiance"), find("tir.radiance.stderr"));
    let (t, bt) = time(runs, || {
        use rayon::prelude::*;
        radiance
            .par_iter()
            .zip(radiance_se)
            .with_min_len(1 << 14)
            .map(|(&m, &e)| sylva_exp::summary::bt_with_stderr(&table, m as f64, e as f64).0 as f32)
            .collect::<Vec<f32>>()
    });
    let bt_bits = bt
        .iter()
        .fold(0u64, |h, v| h.rotate_left(5) ^ v.to_bits() as u64);
    println!(
        "BT inversion, {} pixels: {t}, checksum {bt_bits:016x}",
        bt.len()
    );
    let (t, png) = time(runs, || {
        sylva_exp::quicklook::reflective_png(w, h, [find("nir"), find("red"), find("red")])
            .expect("png")
    });
    println!("reflective PNG: {t}, {} bytes", png.len());
    let (t, png) = time(runs, || {
        sylva_exp::quicklook::thermal_png(w, h, find("tir.bt"), (294.0, 306.0)).expect("png")
    });
    println!("thermal PNG: {t}, {} bytes", png.len());
    let grid = sylva_exp::georef::MapGrid {
        x: [0.0, 2449.4897],
        y: [0.0, 2449.4897],
        width: w,
        height: h,
        z_ref: 0.0,
    };
    let bands: Vec<GeoBand> = [
        "red",
        "red.stderr",
        "nir",
        "nir.stderr",
        "tir.bt",
        "tir.stderr",
    ]
    .iter()
    .map(|n| GeoBand {
        name: n,
        unit: "1",
        wavelength_um: None,
        values: find(n),
    })
    .collect();
    let (t, tif) = time(runs, || {
        sylva_exp::geotiff::encode_geotiff(&grid, None, &bands).expect("tif")
    });
    println!(
        "GeoTIFF, {} bands: {t}, {} bytes",
        bands.len(),
        tif.tif.len()
    );
}

/// The EXR as Sylva wrote it before issue 17: the exr crate's own writer, ZIPS (miniz_oxide,
/// level 4, on a thread pool of its own); returns its size.
fn exr_crate_zips(w: u32, h: u32, channels: &[(String, Vec<f32>)]) -> usize {
    use exr::prelude::*;
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .iter()
        .map(|(n, v)| AnyChannel::new(n.as_str(), FlatSamples::F32(v.clone())))
        .collect();
    let encoding = Encoding {
        compression: Compression::ZIP1,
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
        .expect("exr");
    buf.into_inner().len()
}
