//! Bad sweeps are errors naming the key and its line: paths the experiment lacks, indices past
//! a list, non-numbers, malformed blocks, invalid points; the base experiment's errors keep
//! their lines.

mod common;

use common::*;

fn with_block(block: &str) -> String {
    format!("{FOREST}sweep:\n{block}")
}

#[test]
fn a_path_the_experiment_lacks_names_the_key_and_the_line_of_its_entry() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = with_block(
        "  parameters:\n    good: {path: illumination.sun.zenith, values: [10, 20]}\n    \
         leaf_r:\n      path: materials.leaf.optics.nir.reflectanse\n      values: [0.4]\n",
    );
    let e = load_error(dir.path(), &text);
    let line = line_of(&text, "reflectanse");
    assert!(
        e.contains(&format!(
            "bad.yaml:{line}:7: sweep.parameters.leaf_r.path: "
        )),
        "{e}"
    );
    assert!(
        e.contains("`materials.leaf.optics.nir.reflectanse` is not in the experiment file"),
        "{e}"
    );
    assert!(e.contains("did you mean `reflectance`"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn indices_past_a_list_missing_parents_and_non_numbers_are_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = with_block(
        "  parameters:\n\
         \x20   a: {path: 'scene.objects[1].leaf_cloud.lai', values: [1]}\n\
         \x20   b: {path: materials.bark.optics.nir.reflectance, values: [0.1]}\n\
         \x20   c: {path: scene.boundary, values: [1]}\n\
         \x20   d: {path: illumination.sun.zenith, values: [10, x]}\n\
         \x20   e: {path: 'illumination..sun', values: [1]}\n\
         \x20   f: {path: materials.leaf.temperature.sunlit, values: [300], range: [1, 2, 1]}\n\
         \x20   g: {path: materials.soil.temperature.shaded, range: [5, 1, 1]}\n",
    );
    let e = load_error(dir.path(), &text);
    let at = |key: &str, needle: &str| {
        let line = line_of(&text, needle);
        assert!(
            e.lines()
                .any(|l| l.contains(&format!("bad.yaml:{line}:")) && l.contains(key)),
            "no error at line {line} for {key}:\n{e}"
        );
    };
    at(
        "index [1] is past the end of a list of 1 item",
        "objects[1]",
    );
    at("no key `bark` under `materials`", "bark");
    at("`scene.boundary` is", "scene.boundary");
    at("sweep values are finite numbers, not `x`", "[10, x]");
    at("malformed key path", "illumination..sun");
    at(
        "give one of `values`, `range` or `random`, not values and range",
        "temperature.sunlit",
    );
    at("needs step > 0 and stop ≥ start", "temperature.shaded");
    // `scene.boundary` is absent from FOREST (default periodic): a missing key, not a string.
    assert!(e.contains("no key `boundary`"), "{e}");
    assert_eq!(e.lines().count(), 7, "{e}");
}

#[test]
fn malformed_blocks_are_reported_with_their_keys() {
    let dir = tempfile::tempdir().expect("temp dir");
    let e = load_error(
        dir.path(),
        &with_block(
            "  parameters:\n    a: {path: illumination.sun.zenith, values: [10, 20]}\n  \
             combine: zipp\n  image: true\n",
        ),
    );
    assert!(
        e.contains("sweep.combine: `combine` is `grid` or `zip`, not `zipp`"),
        "{e}"
    );
    assert!(e.contains("sweep.image: unknown key `image`"), "{e}");
    assert!(e.contains("did you mean `images`?"), "{e}");

    let e = load_error(
        dir.path(),
        &with_block(
            "  combine: zip\n  parameters:\n    a: {path: illumination.sun.zenith, values: [10, 20]}\n    \
             b: {path: illumination.sun.azimuth, values: [1, 2, 3]}\n",
        ),
    );
    assert!(
        e.contains("`combine: zip` needs parameters of equal length") && e.contains("`a` 2, `b` 3"),
        "{e}"
    );

    let e = load_error(
        dir.path(),
        &with_block(
            "  parameters:\n    a: {path: illumination.sun.zenith, random: {min: 10, max: 20}}\n",
        ),
    );
    assert!(e.contains("random parameters need `samples: N`"), "{e}");

    let e = load_error(
        dir.path(),
        &with_block("  parameters:\n    value: {path: illumination.sun.zenith, values: [1]}\n"),
    );
    assert!(
        e.contains("`value` is a column of the sweep table already"),
        "{e}"
    );

    let e = load_error(
        dir.path(),
        &with_block(
            "  parameters:\n    a: {path: illumination.sun.zenith, values: [1]}\n    \
             b: {path: illumination.sun.zenith, values: [2]}\n",
        ),
    );
    assert!(
        e.contains("parameters `a` and `b` both set `illumination.sun.zenith`"),
        "{e}"
    );

    let e = load_error(dir.path(), FOREST);
    assert!(e.contains("no `sweep:` block"), "{e}");
}

#[test]
fn an_invalid_point_names_the_point_and_the_line_of_the_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    // ρ + τ = 0.7 + 0.4 > 1 at the second value.
    let text = with_block(
        "  parameters:\n    leaf_nir: {path: materials.leaf.optics.nir.reflectance, values: [0.5, 0.7]}\n",
    );
    let e = load_error(dir.path(), &text);
    let line = line_of(&text, "nir: {reflectance: 0.45");
    assert!(e.starts_with("sweep point 1 (leaf_nir = 0.7): "), "{e}");
    assert!(
        e.contains(&format!("bad.yaml:{line}:")) && e.contains("exceeds 1"),
        "{e}"
    );
    // A sun zenith of 90 is out of range: the line of `sun:`.
    let text =
        with_block("  parameters:\n    sz: {path: illumination.sun.zenith, values: [10, 95]}\n");
    let e = load_error(dir.path(), &text);
    assert!(e.starts_with("sweep point 1 (sz = 95): "), "{e}");
    assert!(
        e.contains(&format!("bad.yaml:{}:", line_of(&text, "sun: {zenith"))),
        "{e}"
    );
}

#[test]
fn errors_of_the_base_experiment_keep_their_lines() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "sweep:\n  parameters:\n    sz: {{path: illumination.sun.zenith, values: [10]}}\n{}",
        FOREST.replace("    spp: 4\n", "    spp: 0\n")
    );
    let e = load_error(dir.path(), &text);
    let line = line_of(&text, "spp: 0");
    assert!(e.contains(&format!("bad.yaml:{line}:")), "{e}");
    assert!(e.contains("sensors.nadir.spp"), "{e}");
    // An unknown key of the experiment is still caught (the schema is strict).
    let text = format!(
        "{}sweep:\n  parameters:\n    sz: {{path: illumination.sun.zenith, values: [10]}}\n",
        FOREST.replace("seed: 11\n", "seed: 11\nsed: 2\n")
    );
    let e = load_error(dir.path(), &text);
    assert!(
        e.contains(&format!("bad.yaml:{}:", line_of(&text, "sed: 2"))),
        "{e}"
    );
    assert!(e.contains("did you mean `seed`"), "{e}");
}

#[test]
fn latin_hypercube_points_are_seeded_and_zip_with_lists() {
    let dir = tempfile::tempdir().expect("temp dir");
    let block = "  combine: zip\n  samples: 5\n  seed: 9\n  parameters:\n    \
                 rho: {path: materials.soil.optics.nir.reflectance, random: {min: 0.1, max: 0.6}}\n    \
                 sz: {path: illumination.sun.zenith, values: [0, 10, 20, 30, 40]}\n";
    let a = sweep(dir.path(), "a.yaml", &with_block(block));
    let b = sweep(dir.path(), "b.yaml", &with_block(block));
    assert_eq!(a.points, b.points);
    assert_eq!(a.hash, b.hash);
    assert_eq!(a.len(), 5);
    let mut strata: Vec<usize> = a
        .points
        .iter()
        .map(|p| {
            assert!((0.1..0.6).contains(&p.values[0]));
            ((p.values[0] - 0.1) / 0.5 * 5.0) as usize
        })
        .collect();
    strata.sort_unstable();
    assert_eq!(strata, [0, 1, 2, 3, 4]);
    let sz: Vec<f64> = a.points.iter().map(|p| p.values[1]).collect();
    assert_eq!(sz, [0.0, 10.0, 20.0, 30.0, 40.0]);
    let c = sweep(
        dir.path(),
        "c.yaml",
        &with_block(&block.replace("seed: 9", "seed: 10")),
    );
    assert_ne!(c.points, a.points);
    assert_ne!(c.hash, a.hash);
    // In a grid, the random block is one axis: 5 draws × 2 zeniths.
    let grid = "  samples: 5\n  parameters:\n    \
                rho: {path: materials.soil.optics.nir.reflectance, random: {min: 0.1, max: 0.6}}\n    \
                sz: {path: illumination.sun.zenith, values: [0, 10]}\n";
    let g = sweep(dir.path(), "g.yaml", &with_block(grid));
    assert_eq!(g.len(), 10);
}

/// A `--spp` override is budgeted as in `sylva run`: over `limits.max_samples` the sweep stops
/// at its first point with the limit's message, before rendering; within it, it runs.
#[test]
fn an_spp_override_over_the_sample_budget_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 16 pixels × 4 spp = 64 samples per point, within a budget of 1000; --spp 100 is 1600.
    let text = format!(
        "{FLAT}limits: {{max_samples: 1000}}\nsweep:\n  parameters:\n    \
         rho: {{path: materials.soil.optics.red.reflectance, values: [0.2, 0.4]}}\n"
    );
    let s = sweep(dir.path(), "budget.yaml", &text);
    let opts = |spp| sylva_sweep::SweepOptions {
        output: Some(dir.path().join(format!("out{spp}"))),
        spp: Some(spp),
        ..sylva_sweep::SweepOptions::default()
    };
    let mut r = sylva_cpu::CpuRenderer::new(Some(1));
    let Err(e) = sylva_sweep::run_sweep(&s, &mut r, &opts(100)) else {
        panic!("--spp 100 is over the budget");
    };
    let e = e.to_string();
    assert!(e.contains("max_samples"), "{e}");
    assert_eq!(r.accel_builds(), 0, "nothing was rendered");
    sylva_sweep::run_sweep(&s, &mut r, &opts(8)).expect("within the budget");
}
