//! Vulkan against the CPU reference per pixel in a thermal band (issue 5, "Vulkan versus CPU
//! per pixel, as for the reflective bands"): a periodic tile with a leaf-cloud crown over soil,
//! distinct sunlit and shaded temperatures (so the shadow test decides emission), oblique sun
//! and view, red and TIR in one path.

mod util;

use util::*;

const SCENE: &str = r#"
name: thermal-agreement
seed: 3
scene:
  extent: [[0, 8], [0, 8]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crown
      leaf_cloud:
        shape: {ellipsoid: {radii: [2.2, 2.2, 1.6]}}
        offset: [0, 0, 2.4]
        leaf: {shape: disc, radius: 0.08, lad: spherical}
        lai: 2.5
        material: leaf
      placement: {at: [[3, 4]]}
materials:
  soil:
    optics: {red: {reflectance: 0.12}, tir: {emissivity: 0.93}}
    temperature: {sunlit: 320, shaded: 300}
  leaf:
    optics:
      red: {reflectance: 0.07, transmittance: 0.04}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 305, shaded: 297}
bands:
  red: {range_um: [0.62, 0.67], direct_fraction: 0.85}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 255}}
illumination:
  sun: {zenith: 40, azimuth: 135}
sensors:
  oblique:
    orthographic: {zenith: 30, azimuth: 300, resolution: 0.4}
    spp: 32
output: ../../out/test/thermal-agreement
"#;

/// Per-pixel z = (v − c) / sqrt(σv² + σc²) over pixels with noise; pixels without variance on
/// both sides must be equal.
fn z_scores(v: &sylva_render::BandImage, c: &sylva_render::BandImage) -> Vec<f64> {
    let mut z = Vec::new();
    for p in 0..v.mean.len() {
        let (m1, s1, m2, s2) = (
            v.mean[p] as f64,
            v.stderr[p] as f64,
            c.mean[p] as f64,
            c.stderr[p] as f64,
        );
        let var = s1 * s1 + s2 * s2;
        if var == 0.0 {
            assert!(
                (m1 - m2).abs() <= 1e-5 * m2.abs().max(1e-3),
                "pixel {p}: {m1} vs {m2} without noise"
            );
            continue;
        }
        z.push((m1 - m2) / var.sqrt());
    }
    z
}

#[test]
fn vulkan_matches_cpu_per_pixel_in_a_thermal_band() {
    let Some(mut vk) = vulkan() else { return };
    let mut exp = inline("thermal-agreement", SCENE);
    let scene = exp.build_scene().expect("builds");
    exp.seed = 11;
    let v = vk
        .resolve_and_render(&scene, &exp.render_spec(None), &sylva_render::NoProgress)
        .expect("vulkan render");
    exp.seed = 12;
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    use sylva_render::Renderer;
    let c = cpu
        .resolve_and_render(&scene, &exp.render_spec(None), &sylva_render::NoProgress)
        .expect("cpu render");
    let (vv, cv) = (&v.views[0], &c.views[0]);
    assert_eq!((vv.width, vv.height), (20, 20));
    let table = sylva_optics::thermal::PlanckTable::new([8.0, 14.0]);
    for (b, name) in [(0usize, "red"), (1, "tir")] {
        let z = z_scores(&vv.bands[b], &cv.bands[b]);
        // 400 pixels: the sd of z estimates 1 to about ±0.035 (one sigma), the mean 0 to ±0.05;
        // the bounds below are 2-3 sigma of that sampling noise.
        assert!(
            z.len() >= 300,
            "{name}: most pixels carry noise ({})",
            z.len()
        );
        let n = z.len() as f64;
        let mean = z.iter().sum::<f64>() / n;
        let sd = (z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let (mv, sv) = vv.bands[b].image_mean();
        let (mc, sc) = cv.bands[b].image_mean();
        let image_z = (mv - mc) / (sv * sv + sc * sc).sqrt();
        eprintln!(
            "{name}: {} pixels, z mean {mean:.3} sd {sd:.3}, image z {image_z:.2}",
            z.len()
        );
        assert!(mean.abs() <= 0.15, "{name}: per-pixel z mean {mean}");
        assert!((0.88..=1.12).contains(&sd), "{name}: per-pixel z sd {sd}");
        assert!(
            image_z.abs() <= 3.0,
            "{name}: image means differ by {image_z} SE"
        );
        if b == 1 {
            // The image BT (inverse of the mean radiance) agrees within 3 combined SE in K.
            let (tv, tc) = (table.temperature(mv), table.temperature(mc));
            let (ev, ec) = (
                table.temperature_stderr(mv, sv),
                table.temperature_stderr(mc, sc),
            );
            eprintln!("tir: image BT vulkan {tv:.3} ± {ev:.3} K, cpu {tc:.3} ± {ec:.3} K");
            assert!(
                (tv - tc).abs() <= 3.0 * (ev * ev + ec * ec).sqrt(),
                "image BT {tv} vs {tc}"
            );
            // Sunlit soil (320 K) and shaded canopy (297 K) both appear: the scene tests the
            // shadow decision, not only a uniform temperature.
            let bt: Vec<f64> = cv.bands[1]
                .mean
                .iter()
                .map(|&l| table.temperature(l as f64))
                .collect();
            let (lo, hi) = bt
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &t| (a.min(t), b.max(t)));
            assert!(hi - lo > 8.0, "BT spans only {lo:.1}..{hi:.1} K");
        }
    }
}
