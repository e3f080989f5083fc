//! Budgets are checked before memory is taken (issue 18): each refusal below is made while the
//! process's peak heap, measured by a counting global allocator, stays far below what the
//! refused input would have taken.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static A: Counting = Counting;

/// One measurement at a time (the tests of this binary share the counters).
static SERIAL: Mutex<()> = Mutex::new(());

/// Runs `f` and returns its result and the heap it took at its peak above what was live
/// before it (bytes).
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed).saturating_sub(base))
}

const MIB: usize = 1 << 20;

fn experiment(sensor: &str, placement: &str, limits: &str) -> String {
    format!(
        "scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {{material: soil}}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {{sphere: {{radius: 1}}}}
        leaf: {{shape: square, size: 0.1, lad: spherical}}
        count: 10
        material: soil
      placement: {placement}
materials:
  soil: {{optics: {{red: {{reflectance: 0.1}}}}}}
bands:
  red: {{range_um: [0.6, 0.7], direct_fraction: 0.8}}
illumination:
  sun: {{zenith: 30, azimuth: 0}}
sensors:
  s:
{sensor}
{limits}
"
    )
}

fn err_text(r: sylva_exp::Result<impl Sized>) -> String {
    match r {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_tiny_hemisphere_step_is_refused_before_any_view_is_made() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // 3·10²² directions: the views (~100 B each) would not fit any machine.
    let yaml = experiment(
        "    brf: {hemisphere: {step: 1e-9}}\n    spp: 4",
        "{random: {count: 2}}",
        "",
    );
    let (e, peak) = peak_of(|| err_text(sylva_exp::from_str(&yaml, Path::new("/nowhere/e.yaml"))));
    assert!(e.contains("directions exceed the limit of 1000"), "{e}");
    assert!(peak < 4 * MIB, "validation took {peak} bytes");
}

#[test]
fn tree_list_rows_stop_at_the_instance_budget() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().expect("tempdir");
    // 400000 rows (5 MB of text); as placements they would take about 40 MB.
    let mut csv = String::from("x,y\n");
    for i in 0..400_000 {
        csv.push_str(&format!("{}.5,{}.5\n", i % 10, (i / 10) % 10));
    }
    let list = dir.path().join("trees.csv");
    std::fs::write(&list, &csv).expect("write");
    let text_bytes = csv.len();
    drop(csv);
    let (e, peak) = peak_of(|| {
        err_text(
            sylva_gen::placement::from_csv_limited(&list, 1000).map_err(|e| {
                sylva_exp::Error::Invalid(sylva_exp::Diagnostics(vec![sylva_exp::Diagnostic {
                    file: list.clone(),
                    line: 0,
                    column: 0,
                    path: String::new(),
                    message: e.to_string(),
                }]))
            }),
        )
    });
    assert!(e.contains("trees.csv:1002: more than 1000 rows"), "{e}");
    // The text is read once; the rows stop at the budget (1000 placements, ~100 kB).
    assert!(
        peak < text_bytes + MIB,
        "reading took {peak} bytes for {text_bytes} bytes of text"
    );
    // Without the budget the same file takes the placements too: the bound above is tight.
    let (n, full) = peak_of(|| sylva_gen::placement::from_csv(&list).expect("reads").len());
    assert_eq!(n, 400_000);
    assert!(
        full > text_bytes + 10 * MIB,
        "all rows took only {full} bytes"
    );
}

#[test]
fn a_file_over_its_cap_is_not_read() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().expect("tempdir");
    let big = dir.path().join("big.txt");
    std::fs::write(&big, vec![b'#'; 3 * MIB]).expect("write");
    let (r, peak) = peak_of(|| sylva_scene::input::read_capped(&big, 2 * MIB as u64));
    let e = r.unwrap_err().to_string();
    assert!(e.contains("larger than the 2 MiB"), "{e}");
    assert!(peak < 64 * 1024, "refusing took {peak} bytes");
    let (r, peak) = peak_of(|| sylva_scene::input::read_capped(Path::new("/dev/zero"), 1 << 40));
    assert!(r.unwrap_err().to_string().contains("not a regular file"));
    assert!(peak < 64 * 1024, "refusing /dev/zero took {peak} bytes");
    // The experiment loader reads through it (the corpus cannot hold a link to /dev/zero: the
    // repository's own checks read every tracked file).
    let (e, peak) = peak_of(|| err_text(sylva_exp::load(Path::new("/dev/zero"))));
    assert!(e.contains("/dev/zero: is not a regular file"), "{e}");
    assert!(peak < 64 * 1024, "loading /dev/zero took {peak} bytes");
}

#[test]
fn lsystem_variants_are_refused_after_the_first_one() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().expect("tempdir");
    // One variant of this grammar is ~10⁴ triangles (~0.5 MB); 1000 of them ~0.5 GB.
    std::fs::write(
        dir.path().join("plant.lsys"),
        "axiom: !(0.05) A(0)\niterations: 10\nA(d) -> F(0.1) [ +(30) A(d + 1) ] A(d + 1)\n",
    )
    .expect("write");
    let yaml = "scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
  objects:
    - name: plants
      lsystem: {grammar: plant.lsys, materials: {stem: soil, leaf: soil}, variants: 1000}
      placement: {at: [[5, 5]]}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  s:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 1
limits: {max_triangles: 100000}
";
    let file = dir.path().join("e.yaml");
    let exp = sylva_exp::from_str(yaml, &file).expect("valid");
    let (e, peak) = peak_of(|| err_text(exp.build_scene()));
    assert!(
        e.contains("1000 variants ×") && e.contains("triangles of the first one"),
        "{e}"
    );
    assert!(peak < 64 * MIB, "building took {peak} bytes");
}

/// An experiment of `bands` box bands (0.40–0.41 µm, 0.41–0.42 µm, ...) over flat ground, one
/// orthographic view of `side` × `side` pixels at `spp`.
fn band_experiment(bands: usize, side: u32, spp: u32, limits: &str) -> String {
    let mut b = String::new();
    for i in 0..bands {
        let lo = 0.4 + 0.01 * i as f64;
        b.push_str(&format!(
            "  b{i}: {{range_um: [{lo:.2}, {:.2}], direct_fraction: 0.8}}\n",
            lo + 0.01
        ));
    }
    format!(
        "scene:
  extent: [[0, {side}], [0, {side}]]
  boundary: periodic
  ground: {{material: soil}}
materials:
  soil: {{optics: {{reflectance: 0.1}}}}
bands:
{b}illumination:
  sun: {{zenith: 30, azimuth: 0}}
sensors:
  s:
    orthographic: {{zenith: 0, azimuth: 0, resolution: 1}}
    spp: {spp}
{limits}
"
    )
}

/// The peak heap (bytes) of a whole CPU run of `yaml`, outputs included.
fn run_peak(yaml: &str) -> usize {
    let dir = tempfile::tempdir().expect("tempdir");
    let exp = sylva_exp::from_str(yaml, &dir.path().join("e.yaml")).expect("valid");
    let opts = sylva_exp::RunOptions {
        output: Some(dir.path().join("out")),
        execute: sylva_exp::ExecuteOptions::new(&sylva_render::NoProgress),
    };
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(1));
    let (r, peak) = peak_of(|| sylva_exp::run::run(&exp, &mut cpu, &opts).map(|_| ()));
    r.expect("runs");
    peak
}

#[test]
fn a_runs_memory_grows_with_its_bands_as_the_pixel_budget_counts_them() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // 200 × 200 pixels; the scene is one ground quad, so what grows with the bands is the
    // images, output channels and pass accumulators.
    let side = 200u64;
    let pixels = side * side;
    let peak = |bands: usize| {
        let p = run_peak(&band_experiment(bands, side as u32, 1, "")) as u64;
        eprintln!("{bands} bands: {p} bytes at peak, {} B a pixel", p / pixels);
        p
    };
    let two = peak(2);
    for bands in [8u64, 24] {
        let extra = peak(bands as usize).saturating_sub(two);
        // The budget's model: 200 B a pixel at 2 bands, and each further band a sixth of that.
        let counted = (sylva_exp::limits::pixel_units(pixels, bands) - pixels) * 200;
        assert!(
            extra <= counted,
            "{bands} bands: {extra} bytes more than 2 bands, the budget counts {counted}"
        );
        // And memory does grow with the bands (by at least 10 B a pixel and band), so a
        // budget that did not count them would let a many-band run past it.
        assert!(
            extra >= pixels * 10 * (bands - 2),
            "{bands} bands: only {extra} bytes more"
        );
    }
}

#[test]
fn work_and_pixel_budgets_count_the_bands() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // 100 × 100 pixels at 10 spp: 10⁵ samples × 4 path vertices = 4·10⁵ per pass. 211 bands
    // take 27 passes (1.08·10⁷) and count as 10⁴ × 215/6 = 358333 pixels.
    let limits = "limits: {max_work: 1e7, max_pixels: 3e5}";
    for bands in [1usize, 2, 8] {
        let yaml = band_experiment(bands, 100, 10, limits);
        sylva_exp::from_str(&yaml, Path::new("/nowhere/e.yaml"))
            .unwrap_or_else(|e| panic!("{bands} bands: {e}"));
    }
    let yaml = band_experiment(211, 100, 10, limits);
    let (e, peak) = peak_of(|| err_text(sylva_exp::from_str(&yaml, Path::new("/nowhere/e.yaml"))));
    assert!(
        e.contains(
            "sensors.s: pixels (1 view(s) × 10000 pixels × (211 + 4)/6 for 211 bands) = 358333 \
             exceeds the limit max_pixels = 300000"
        ),
        "{e}"
    );
    assert!(
        e.contains(
            "sensors.s: work (1 view(s) × 10000 pixels × 10 spp × 4 path vertices × 27 passes \
             (211 bands)) = 10800000 exceeds the limit max_work = 10000000"
        ),
        "{e}"
    );
    // Refused at validation, long before the 211 bands' images (~10⁴ × 211 × 8 B) exist.
    assert!(peak < 16 * MIB, "validation took {peak} bytes");
    // 9 bands: 2 passes and 10⁴ × 13/6 = 21666 pixels, each just over these limits.
    let yaml = band_experiment(9, 100, 10, "limits: {max_work: 7.9e5, max_pixels: 21600}");
    let e = err_text(sylva_exp::from_str(&yaml, Path::new("/nowhere/e.yaml")));
    assert!(e.contains("× 2 passes (9 bands)) = 800000"), "{e}");
    assert!(e.contains("× (9 + 4)/6 for 9 bands) = 21666"), "{e}");
    let yaml = band_experiment(9, 100, 10, "limits: {max_work: 8e5, max_pixels: 21666}");
    sylva_exp::from_str(&yaml, Path::new("/nowhere/e.yaml")).unwrap_or_else(|e| panic!("{e}"));
    // A --spp override counts the passes too: 10⁴ pixels × 200 spp × 4 vertices is 8·10⁶ for
    // 8 bands (one pass), 1.6·10⁷ for 9 (two).
    let load = |bands| {
        let yaml = band_experiment(bands, 100, 10, "limits: {max_work: 1e7}");
        sylva_exp::from_str(&yaml, Path::new("/nowhere/e.yaml")).unwrap_or_else(|e| panic!("{e}"))
    };
    load(8).check_spp_override(Some(200)).expect("8 bands fit");
    let e = err_text(load(9).check_spp_override(Some(200)));
    assert!(
        e.contains("--spp: work (samples of all sensors at --spp 200 × 4 path vertices × 2 passes (9 bands)) = 16000000"),
        "{e}"
    );
}
