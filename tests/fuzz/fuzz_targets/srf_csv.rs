//! The long-format SRF table reader (`band,wavelength_nm,response`), directly and through the
//! experiment layer as `bands: {srf: FILE}` (every band's solar-weighted average of a soil
//! spectrum).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_optics::spectrum::{parse_bands_csv, solar_spectrum, Response, Spectrum};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(bands) = parse_bands_csv(text) {
        let soil = Spectrum::constant([1.0, 1e6], 0.2);
        for (_, s) in bands {
            let r = Response::Table(s);
            let _ = r.support_um();
            let _ = r.band_mean(&soil, Some(solar_spectrum()));
            let _ = r.mean_of(|um| um);
        }
    }
    let csv = sylva_fuzz::scratch_file("srf_csv", "csv", data);
    let yaml = format!(
        "scene: {{extent: [[0, 1], [0, 1]], ground: {{material: soil}}}}\n\
         materials:\n  soil: {{optics: {{reflectance: \
         {{wavelength_nm: [280, 4000], value: [0.1, 0.4]}}}}}}\n\
         bands: {{srf: {f}, direct_fraction: 0.8}}\n\
         illumination: {{sun: {{zenith: 30}}}}\n\
         sensors: {{nadir: {{orthographic: {{zenith: 0, resolution: 0.5}}, spp: 4}}}}\n",
        f = csv.display()
    );
    let _ = sylva_exp::from_str(&yaml, &csv.with_extension("yaml"));
});
