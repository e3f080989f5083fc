//! Validation of the bands (reflective and thermal) and the materials' optics and temperatures.

use crate::schema::{ExperimentFile, MaterialDef, OpticsDef};
use crate::suggest;
use sylva_optics::spectrum::Response;
use sylva_optics::surface::Optics;
use sylva_render::{Band, BandKind};
use sylva_scene::{Material, Temperature};

use super::validate::is_simple_name;
use super::Validator;

impl Validator<'_> {
    pub(super) fn bands(
        &mut self,
        src: &ExperimentFile,
        expanded: &[crate::spectral::ExpandedBand],
    ) -> (Vec<Band>, Vec<bool>) {
        if src.bands.is_empty() {
            self.err("bands", "at least one band is needed");
        }
        let mut bands = Vec::new();
        let mut centre = Vec::new();
        for eb in expanded {
            let (name, def, key) = (&eb.name, &eb.def, eb.key.clone());
            if !is_simple_name(name) {
                self.err(
                    &key,
                    format!("band name `{name}` may use only letters, digits, `_` and `-`"),
                );
            }
            let b = self.band(&key, eb);
            centre.push(def.thermal.is_some_and(|t| t.band_centre));
            bands.push(b);
        }
        (bands, centre)
    }

    fn band(&mut self, key: &str, eb: &crate::spectral::ExpandedBand) -> Band {
        let (name, def) = (&eb.name, &eb.def);
        // A tabulated response (a sensor's band or an `srf:` file) weights the band's Planck
        // radiance; without one a band with a range is a box.
        let srf = match &eb.response {
            Some(Response::Table(s)) => Some(s.clone()),
            _ => None,
        };
        let range_ok = match def.range_um {
            Some(r) => {
                let ok = self.range_pair(&format!("{key}.range_um"), r, "wavelength range");
                if ok && r[0] <= 0.0 {
                    self.err(
                        &format!("{key}.range_um"),
                        "wavelengths must be positive (µm)",
                    );
                    false
                } else {
                    ok
                }
            }
            None => false,
        };
        let kind = match &def.thermal {
            Some(t) => {
                if def.direct_fraction.is_some() {
                    self.err(
                        &format!("{key}.direct_fraction"),
                        "a thermal band has no direct fraction (the sun adds nothing in a \
                         thermal band)",
                    );
                }
                if def.range_um.is_none() {
                    self.err(
                        key,
                        "missing field `range_um` (or `srf`): a thermal band needs its range",
                    );
                }
                let tkey = format!("{key}.thermal");
                let sky = match (t.sky_temperature, t.sky_radiance) {
                    (Some(_), Some(_)) => {
                        self.err(&tkey, "give sky_temperature or sky_radiance, not both");
                        f64::NAN
                    }
                    (None, None) => {
                        self.err(&tkey, "missing field `sky_temperature` (or `sky_radiance`)");
                        f64::NAN
                    }
                    (Some(tk), None) => {
                        self.positive(&format!("{tkey}.sky_temperature"), tk);
                        tk
                    }
                    (None, Some(l)) => {
                        let response = eb.response.as_ref().filter(|_| range_ok);
                        if let (true, Some(r)) =
                            (self.positive(&format!("{tkey}.sky_radiance"), l), response)
                        {
                            // The band's own (response-weighted) radiance.
                            sylva_render::planck_table(r).temperature(l)
                        } else {
                            f64::NAN
                        }
                    }
                };
                BandKind::Thermal {
                    sky_temperature_k: sky,
                }
            }
            None => {
                let f = match def.direct_fraction {
                    Some(f) => {
                        self.within(&format!("{key}.direct_fraction"), f, 0.0, 1.0, false);
                        f
                    }
                    None => {
                        self.err(
                            key,
                            "missing field `direct_fraction` (or `thermal` for a thermal band)",
                        );
                        1.0
                    }
                };
                BandKind::Reflective { direct_fraction: f }
            }
        };
        Band {
            name: name.to_string(),
            range_um: def.range_um,
            srf,
            kind,
        }
    }

    pub(super) fn material(
        &mut self,
        name: &str,
        def: &MaterialDef,
        band_names: &[&str],
        bands: &[Band],
        expanded: &[crate::spectral::ExpandedBand],
        solar: &sylva_optics::spectrum::Spectrum,
    ) -> (Material, Vec<String>) {
        let key = format!("materials.{name}");
        let mut optics = std::collections::BTreeMap::new();
        let (per_band, sources) = self.band_optics(&key, &def.optics, expanded, solar);
        for (band, okey, o) in &per_band {
            if !band_names.contains(&band.as_str()) {
                self.err(okey, suggest::unknown("band", band, band_names));
                continue;
            }
            let thermal = bands
                .iter()
                .any(|b| b.name == *band && matches!(b.kind, BandKind::Thermal { .. }));
            if let Some(op) = self.optics(okey, o, thermal) {
                optics.insert(band.clone(), op);
            }
        }
        let temperature = def.temperature.map(|t| {
            if !self.spans.contains(&format!("{key}.temperature.sunlit")) {
                self.positive(&format!("{key}.temperature"), t.sunlit);
            } else {
                self.positive(&format!("{key}.temperature.sunlit"), t.sunlit);
                self.positive(&format!("{key}.temperature.shaded"), t.shaded);
            }
            Temperature {
                sunlit_k: t.sunlit,
                shaded_k: t.shaded,
            }
        });
        (
            Material {
                name: name.to_string(),
                optics,
                temperature,
            },
            sources,
        )
    }

    fn optics(&mut self, key: &str, o: &OpticsDef, _thermal: bool) -> Option<Optics> {
        if let Some(e) = o.emissivity {
            let mut ok = true;
            if o.reflectance.is_some() {
                self.err(
                    &format!("{key}.emissivity"),
                    "give reflectance or emissivity, not both (ε = 1 − ρ − τ)",
                );
                ok = false;
            }
            if o.transmittance.is_some_and(|t| t != 0.0) {
                self.err(
                    &format!("{key}.emissivity"),
                    "emissivity is for opaque materials; give reflectance and transmittance \
                     instead (ε = 1 − ρ − τ)",
                );
                ok = false;
            }
            ok &= self.within(&format!("{key}.emissivity"), e, 0.0, 1.0, false);
            return ok.then_some(Optics {
                reflectance: (1.0 - e) as f32,
                transmittance: 0.0,
            });
        }
        let Some(r) = o.reflectance else {
            self.err(
                key,
                "missing field `reflectance` (or `emissivity` for an opaque material)",
            );
            return None;
        };
        let t = o.transmittance.unwrap_or(0.0);
        let mut ok = self.within(&format!("{key}.reflectance"), r, 0.0, 1.0, false);
        ok &= self.within(&format!("{key}.transmittance"), t, 0.0, 1.0, false);
        if ok && r + t > 1.0 + 1e-9 {
            self.err(
                &format!("{key}.reflectance"),
                format!("reflectance {r} + transmittance {t} = {} exceeds 1", r + t),
            );
            ok = false;
        }
        ok.then_some(Optics {
            reflectance: r as f32,
            transmittance: t as f32,
        })
    }
}
