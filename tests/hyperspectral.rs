//! Any number of bands (issue 16): the 211-band hyperspectral example (scenes/hyperspectral.yaml,
//! 400–2500 nm in 10 nm bands) renders in passes of 8 bands over one scene, and each band's
//! images equal, bit for bit on the CPU, those of a separate run of its 8 bands; on Vulkan
//! (lavapipe in CI) it works too and agrees with the CPU band by band.

mod util;

use sylva_render::{render_bands, NoProgress, Render, Renderer};

const FILE: &str = "hyperspectral.yaml";
const BLOCK: &str = "bands: {srf: data/hyperspectral-211.csv, direct_fraction: 0.85}";

fn render_all(exp: &sylva_exp::Experiment, r: &mut dyn Renderer) -> Render {
    let scene = exp.build_scene().expect("scene");
    let passes = exp.check_render(&scene, None).expect("checks");
    render_bands(r, &scene, &passes, &NoProgress).expect("render")
}

#[test]
fn a_211_band_run_equals_its_bands_8_at_a_time_bit_for_bit_on_the_cpu() {
    let path = util::root().join("scenes").join(FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(BLOCK), "the example's band block");
    let exp = util::experiment(FILE);
    assert_eq!(exp.bands.len(), 211);
    assert_eq!(exp.bands[0].name, "h400");
    assert_eq!(exp.bands[210].name, "h2500");
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    let all = render_all(&exp, &mut cpu);
    assert_eq!(all.views[0].bands.len(), 211);
    assert_eq!(cpu.accel_builds(), 1, "27 passes, one BVH");

    let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
    for (k, chunk) in names.chunks(8).enumerate() {
        // The same experiment with only this chunk's bands, loaded, built and rendered anew.
        let only = text.replace(
            BLOCK,
            &format!(
                "bands: {{srf: data/hyperspectral-211.csv, only: [{}], direct_fraction: 0.85}}",
                chunk.join(", ")
            ),
        );
        let part = sylva_exp::from_str(&only, &path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(part.bands.len(), chunk.len());
        let mut fresh = sylva_cpu::CpuRenderer::new(Some(2));
        let r = render_all(&part, &mut fresh);
        for (v, (va, vp)) in all.views.iter().zip(&r.views).enumerate() {
            assert_eq!(va.spp, vp.spp);
            assert_eq!(va.nodata, vp.nodata);
            for (j, img) in vp.bands.iter().enumerate() {
                let whole = &va.bands[8 * k + j];
                let bits = |x: &[f32]| x.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                assert!(
                    bits(&whole.mean) == bits(&img.mean)
                        && bits(&whole.stderr) == bits(&img.stderr),
                    "view {v} band {}: the 211-band run differs from its chunk's run",
                    chunk[j]
                );
            }
        }
    }
}

#[test]
fn the_211_band_run_works_on_vulkan_and_agrees_with_the_cpu() {
    let Some(mut vk) = util::vulkan() else { return };
    let exp = util::experiment(FILE);
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let c = render_all(&exp, &mut cpu);
    let g = render_all(&exp, &mut vk);
    assert_eq!(g.views[0].bands.len(), 211);
    assert_eq!(
        vk.accel_builds(),
        1,
        "27 passes, one set of BLASes and TLAS"
    );
    for (b, band) in exp.bands.iter().enumerate() {
        let (mc, sc) = util::brf(&c, 0, b);
        let (mg, sg) = util::brf(&g, 0, b);
        // The same estimator on both: the difference is within 5 combined standard errors
        // (211 bands: a 5σ bound keeps a chance false alarm below 1e-4).
        let se = (sc * sc + sg * sg).sqrt();
        assert!(
            (mc - mg).abs() <= 5.0 * se + 1e-6,
            "{}: cpu {mc} ± {sc}, vulkan {mg} ± {sg}",
            band.name
        );
        assert!(mc > 0.0 && mc < 1.0, "{}: BRF {mc}", band.name);
    }
}
