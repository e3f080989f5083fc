//! The two-column spectrum CSV reader (`wavelength_nm,value`), directly and through the
//! experiment layer, where one file is a material's reflectance, a band's SRF and the solar
//! spectrum at once (so its band averages are computed too).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_optics::spectrum::{solar_spectrum, Bounds, Response, Spectrum};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for bounds in [Bounds::UnitInterval, Bounds::NonNegative] {
        if let Ok(s) = Spectrum::parse_csv(text, bounds) {
            let _ = s.at(550.0);
            let r = Response::Table(s.clone());
            let _ = r.support_um();
            let _ = r.band_mean(&s, Some(solar_spectrum()));
            let _ = r.mean_of(|um| um);
        }
    }
    let csv = sylva_fuzz::scratch_file("spectrum_csv", "csv", data);
    let yaml = format!(
        "scene: {{extent: [[0, 1], [0, 1]], ground: {{material: soil}}}}\n\
         materials:\n  soil: {{optics: {{reflectance: {{file: {f}}}}}}}\n\
         bands: {{red: {{srf: {f}, direct_fraction: 0.8}}}}\n\
         illumination: {{sun: {{zenith: 30}}, solar_spectrum: {{file: {f}}}}}\n\
         sensors: {{nadir: {{orthographic: {{zenith: 0, resolution: 0.5}}, spp: 4}}}}\n",
        f = csv.display()
    );
    let _ = sylva_exp::from_str(&yaml, &csv.with_extension("yaml"));
});
