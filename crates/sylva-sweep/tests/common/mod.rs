//! Shared test helpers: tiny experiments, sweep files in temporary folders, CPU renders.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use sylva_cpu::CpuRenderer;
use sylva_sweep::{run_sweep, Sweep, SweepOptions, SweepReport};

/// A small forest: one leaf-cloud crown over soil, red + NIR + a thermal band (with the
/// band-centre BT), a nadir image and a three-view principal plane. Renders in milliseconds.
pub const FOREST: &str = "\
name: tiny-forest
seed: 11
scene:
  extent: [[0, 6], [0, 6]]
  ground: {material: soil}
  objects:
    - name: crown
      leaf_cloud:
        shape: {sphere: {radius: 1.2}}
        offset: [0, 0, 2]
        leaf: {shape: disc, radius: 0.1, lad: spherical}
        lai: 2
        material: leaf
      placement:
        at: [[3, 3]]
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}, tir: {emissivity: 0.95}}
    temperature: {sunlit: 315, shaded: 300}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.40}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 303, shaded: 299}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 260, band_centre: true}}
illumination:
  sun: {zenith: 30, azimuth: 120}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
  pp:
    principal_plane: {zeniths: [-30, 30, 30]}
    resolution: 2
    spp: 2
output: out/tiny
";

/// A flat Lambertian ground of reflectance 0.3 in two bands.
pub const FLAT: &str = "\
name: flat
seed: 3
scene:
  extent: [[0, 4], [0, 4]]
  ground: {material: soil}
materials:
  soil:
    optics: {red: {reflectance: 0.3}, nir: {reflectance: 0.3}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.5}
  nir: {range_um: [0.8, 0.9], direct_fraction: 1.0}
illumination:
  sun: {zenith: 30, azimuth: 45}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
output: out/flat
";

/// Writes `text` as `name` in `dir` and returns its path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write the test file");
    p
}

/// Loads a sweep from `text` written to `dir/name`.
pub fn sweep(dir: &Path, name: &str, text: &str) -> Sweep {
    let p = write(dir, name, text);
    match sylva_sweep::load(&p) {
        Ok(s) => s,
        Err(e) => panic!("the test sweep should load: {e}"),
    }
}

/// Runs `sweep` on a two-thread CPU renderer into `out` (optionally one shard).
pub fn run(sweep: &Sweep, out: &Path, shard: Option<&str>) -> SweepReport {
    let mut r = CpuRenderer::new(Some(2));
    let opts = SweepOptions {
        output: Some(out.to_path_buf()),
        shard: shard.map(|s| s.parse().expect("shard spec")),
        ..SweepOptions::default()
    };
    run_sweep(sweep, &mut r, &opts).expect("the sweep runs")
}

/// The error text of loading `text` as a sweep.
pub fn load_error(dir: &Path, text: &str) -> String {
    let p = write(dir, "bad.yaml", text);
    match sylva_sweep::load(&p) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// 1-based line of the first line of `text` containing `needle`.
pub fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` not in the text"))
        + 1
}
