//! The spectral keys of an experiment (docs/EXPERIMENTS.md, "Spectra"): optics given as spectra
//! or by PROSPECT-D, bands from a bundled sensor or a response file, and the solar spectrum;
//! resolved once per load into the per-band numbers the rest of the crate uses.
//!
//! Key design decision: everything spectral is resolved during validation. A material's
//! spectrum becomes, per band, the response- (and for reflective bands solar-) weighted mean
//! ([`sylva_optics::spectrum::Response::band_mean`]), written into the same per-band
//! [`OpticsDef`] a hand-written file has, so the checks of ρ and τ, the scene and the renderers
//! are those of a plain experiment. A sensor block expands into ordinary bands whose `range_um`
//! is the response's support. [`Spectral`] keeps where each band value came from for `run.json`.

use crate::experiment::Validator;
use crate::schema::{BandDef, NamedMap, OpticsDef, ThermalDef};
use crate::suggest;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;
use std::path::PathBuf;
use sylva_optics::prospect::{prospect_d, ProspectParams};
use sylva_optics::spectrum::{parse_bands_csv, solar_spectrum, Bounds, Response, Spectrum};
use sylva_optics::srf;

// ---------------------------------------------------------------------------------------------
// Schema

/// A value of `reflectance`, `transmittance` or `emissivity` for all bands, or of
/// `illumination.solar_spectrum`: a number, `{file: X.csv}` (header `wavelength_nm,value` or
/// `wavelength_um,value`) or an inline spectrum `{wavelength_nm: [..], value: [..]}`.
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumDef {
    /// The same value in every band.
    Number(f64),
    /// A spectrum from a file or inline.
    Table(SpectrumTableDef),
}

/// The map form of a [`SpectrumDef`].
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct SpectrumTableDef {
    /// A CSV file (relative to the experiment file): header `wavelength_nm,value` or
    /// `wavelength_um,value`, then one row per wavelength, increasing.
    pub file: Option<PathBuf>,
    /// Inline: wavelengths in nm, increasing (with `value`).
    pub wavelength_nm: Option<Vec<f64>>,
    /// Inline: wavelengths in µm, increasing (with `value`).
    pub wavelength_um: Option<Vec<f64>>,
    /// Inline: one value per wavelength.
    pub value: Option<Vec<f64>>,
}

impl<'de> Deserialize<'de> for SpectrumDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SpectrumDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, {file: X.csv} or {wavelength_nm: [..], value: [..]}")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<SpectrumDef, E> {
                Ok(SpectrumDef::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<SpectrumDef, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<SpectrumDef, E> {
                self.visit_f64(v as f64)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<SpectrumDef, A::Error> {
                SpectrumTableDef::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(SpectrumDef::Table)
            }
        }
        d.deserialize_any(V)
    }
}

impl JsonSchema for SpectrumDef {
    fn schema_name() -> Cow<'static, str> {
        "SpectrumDef".into()
    }
    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "a number, {file: X.csv} or {wavelength_nm: [..], value: [..]}",
            "anyOf": [{"type": "number"}, g.subschema_for::<SpectrumTableDef>()],
        })
    }
}

/// `optics: {prospect: {N, cab, car, ant, cbrown, cw, cm}}`: leaf reflectance and transmittance
/// from PROSPECT-D (Féret et al. 2017) at 1 nm from 400 to 2500 nm, band-averaged.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProspectDef {
    /// Leaf structure parameter, 1 ≤ N ≤ 4.
    #[serde(rename = "N")]
    pub n: f64,
    /// Chlorophyll a + b (µg cm⁻², 0–200).
    pub cab: f64,
    /// Carotenoids (µg cm⁻², 0–50).
    pub car: f64,
    /// Anthocyanins (µg cm⁻², 0–50). Default 0.
    #[serde(default)]
    pub ant: f64,
    /// Brown pigments (arbitrary units, 0–1). Default 0.
    #[serde(default)]
    pub cbrown: f64,
    /// Equivalent water thickness (cm, 0–0.2).
    pub cw: f64,
    /// Dry matter (g cm⁻², 0–0.1).
    pub cm: f64,
}

/// A material's `optics`: per band `{BAND: {reflectance, transmittance}}` or
/// `{BAND: {emissivity}}` (as always), and for all bands at once `reflectance`,
/// `transmittance` or `emissivity` (each a number or a spectrum) or `prospect`. A per-band
/// entry overrides the all-band value in its band.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct OpticsMapDef {
    /// Per-band optics by band name, in file order.
    pub bands: NamedMap<OpticsDef>,
    /// ρ for every band.
    pub reflectance: Option<SpectrumDef>,
    /// τ for every band.
    pub transmittance: Option<SpectrumDef>,
    /// ε for every band (opaque).
    pub emissivity: Option<SpectrumDef>,
    /// PROSPECT-D leaves.
    pub prospect: Option<ProspectDef>,
}

/// The keys of `optics` that apply to every band.
pub const ALL_BAND_OPTICS: [&str; 4] = ["reflectance", "transmittance", "emissivity", "prospect"];

impl OpticsMapDef {
    /// Whether band `name` gets optics (its own entry or an all-band value).
    pub fn covers(&self, name: &str) -> bool {
        self.bands.get(name).is_some() || self.has_all_band()
    }

    /// Whether an all-band value is given.
    pub fn has_all_band(&self) -> bool {
        self.reflectance.is_some() || self.emissivity.is_some() || self.prospect.is_some()
    }
}

impl<'de> Deserialize<'de> for OpticsMapDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = OpticsMapDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping from band names (or reflectance, transmittance, emissivity, prospect) to optics")
            }
            fn visit_unit<E: de::Error>(self) -> Result<OpticsMapDef, E> {
                Ok(OpticsMapDef::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<OpticsMapDef, A::Error> {
                let mut out = OpticsMapDef::default();
                while let Some(key) = map.next_key::<String>()? {
                    // A repeated key keeps its first value; the validator reports it with its
                    // line (from the span index).
                    match key.as_str() {
                        "reflectance" => {
                            let v = map.next_value()?;
                            out.reflectance.get_or_insert(v);
                        }
                        "transmittance" => {
                            let v = map.next_value()?;
                            out.transmittance.get_or_insert(v);
                        }
                        "emissivity" => {
                            let v = map.next_value()?;
                            out.emissivity.get_or_insert(v);
                        }
                        "prospect" => {
                            let v = map.next_value()?;
                            out.prospect.get_or_insert(v);
                        }
                        _ => {
                            let v: OpticsDef = map.next_value()?;
                            if out.bands.get(&key).is_none() {
                                out.bands.0.push((key, v));
                            }
                        }
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_map(V)
    }
}

impl JsonSchema for OpticsMapDef {
    fn schema_name() -> Cow<'static, str> {
        "OpticsMapDef".into()
    }
    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "Optics by band name ({BAND: {reflectance, transmittance}} or {BAND: {emissivity}}), and for every band at once `reflectance`, `transmittance`, `emissivity` (a number or a spectrum) or `prospect`.",
            "type": ["object", "null"],
            "properties": {
                "reflectance": g.subschema_for::<SpectrumDef>(),
                "transmittance": g.subschema_for::<SpectrumDef>(),
                "emissivity": g.subschema_for::<SpectrumDef>(),
                "prospect": g.subschema_for::<ProspectDef>(),
            },
            "additionalProperties": g.subschema_for::<OpticsDef>(),
        })
    }
}

/// `bands`: bands by name (as always), and optionally a sensor block that expands into bands:
/// `sensor: NAME` (a bundled sensor) or `srf: FILE.csv` (a table `band,wavelength_nm,response`),
/// with `only: [..]` (a subset, by the agency's band names) and `direct_fraction` (of every
/// band of the block, when they are reflective) or `thermal` (their sky, when they are thermal:
/// `landsat-8-tirs`).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BandsDef {
    /// Bands by name, in file order (after the block's).
    pub named: NamedMap<BandDef>,
    /// A bundled sensor ([`srf::SENSORS`]).
    pub sensor: Option<String>,
    /// Or a response table of several bands.
    pub srf: Option<PathBuf>,
    /// The block's bands to keep, in this order. Default: all, in the table's order.
    pub only: Option<Vec<String>>,
    /// The sun's share f of the block's bands (reflective), 0 ≤ f ≤ 1.
    pub direct_fraction: Option<f64>,
    /// Or makes the block's bands thermal, with this sky (as a thermal band's `thermal`).
    pub thermal: Option<ThermalDef>,
}

/// The keys of `bands` that belong to the sensor block.
pub const BAND_BLOCK_KEYS: [&str; 5] = ["sensor", "srf", "only", "direct_fraction", "thermal"];

impl BandsDef {
    /// Whether no band is given.
    pub fn is_empty(&self) -> bool {
        self.named.is_empty() && self.sensor.is_none() && self.srf.is_none()
    }
}

impl<'de> Deserialize<'de> for BandsDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = BandsDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a mapping from band names to bands (or sensor, srf, only, direct_fraction, \
                     thermal)",
                )
            }
            fn visit_unit<E: de::Error>(self) -> Result<BandsDef, E> {
                Ok(BandsDef::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<BandsDef, A::Error> {
                let mut out = BandsDef::default();
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "sensor" => {
                            let v = map.next_value()?;
                            out.sensor.get_or_insert(v);
                        }
                        "srf" => {
                            let v = map.next_value()?;
                            out.srf.get_or_insert(v);
                        }
                        "only" => {
                            let v = map.next_value()?;
                            out.only.get_or_insert(v);
                        }
                        "direct_fraction" => {
                            let v = map.next_value()?;
                            out.direct_fraction.get_or_insert(v);
                        }
                        "thermal" => {
                            let v = map.next_value()?;
                            out.thermal.get_or_insert(v);
                        }
                        _ => {
                            let v: BandDef = map.next_value()?;
                            if out.named.get(&key).is_none() {
                                out.named.0.push((key, v));
                            }
                        }
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_map(V)
    }
}

impl JsonSchema for BandsDef {
    fn schema_name() -> Cow<'static, str> {
        "BandsDef".into()
    }
    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "Bands by name, and optionally a sensor block: `sensor: NAME` or `srf: FILE.csv`, with `only: [..]` and `direct_fraction` (reflective) or `thermal` (thermal).",
            "type": ["object", "null"],
            "properties": {
                "sensor": {"type": "string", "enum": srf::SENSORS},
                "srf": {"type": "string"},
                "only": {"type": "array", "items": {"type": "string"}},
                "direct_fraction": {"type": "number"},
                "thermal": g.subschema_for::<ThermalDef>(),
            },
            "additionalProperties": g.subschema_for::<BandDef>(),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Resolved

/// One band after expansion: its name, key path, definition (a sensor band's `range_um` is its
/// response's support) and response.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpandedBand {
    /// Band name.
    pub name: String,
    /// Key path for its diagnostics (`bands.NAME`, or `bands.sensor` for a block band).
    pub key: String,
    /// The band as if written by hand.
    pub def: BandDef,
    /// Its spectral response, if known (a box from `range_um`, or a table).
    pub response: Option<Response>,
    /// Where the response comes from, for run.json.
    pub source: String,
}

/// What the spectral keys resolved to, kept for `run.json`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Spectral {
    /// Per band (the experiment's order): its response and where it comes from.
    pub bands: Vec<(String, Option<Response>, String)>,
    /// The solar spectrum's source (`ASTM G173-03 extraterrestrial` or the file).
    pub solar: String,
    /// Per material given by spectra or PROSPECT: its name and the sources of its optics.
    pub materials: Vec<(String, Vec<String>)>,
}

impl Spectral {
    /// The `spectral` object of `run.json`: each band's response (source, support, response-
    /// weighted centre), the solar spectrum, and the materials whose optics are band averages
    /// (their band values are the scene's materials, also in run.json's scene hash input).
    pub fn to_json(&self, materials: &[sylva_scene::Material]) -> serde_json::Value {
        let bands: Vec<serde_json::Value> = self
            .bands
            .iter()
            .map(|(name, r, source)| {
                let mut o = serde_json::json!({"name": name, "response": source});
                if let Some(r) = r {
                    o["support_um"] = serde_json::json!(r.support_um());
                    o["centre_um"] = serde_json::json!(r.centre_um());
                }
                o
            })
            .collect();
        let mats: Vec<serde_json::Value> = self
            .materials
            .iter()
            .map(|(name, sources)| {
                let values: serde_json::Map<String, serde_json::Value> = materials
                    .iter()
                    .find(|m| m.name == *name)
                    .map(|m| {
                        m.optics
                            .iter()
                            .map(|(b, o)| {
                                (
                                    b.clone(),
                                    serde_json::json!({
                                        "reflectance": o.reflectance,
                                        "transmittance": o.transmittance,
                                    }),
                                )
                            })
                            .collect()
                    })
                    .unwrap_or_default();
                serde_json::json!({"name": name, "from": sources, "bands": values})
            })
            .collect();
        serde_json::json!({"bands": bands, "solar_spectrum": self.solar, "materials": mats})
    }
}

// ---------------------------------------------------------------------------------------------
// Validation

/// A spectrum with the description of its source.
struct Sourced {
    spectrum: Spectrum,
    source: String,
}

impl Validator<'_> {
    /// Reads the text of `p` (key `key`), reporting a missing or unreadable file.
    fn read_text(&mut self, key: &str, p: &std::path::Path) -> Option<(PathBuf, String)> {
        let full = self.existing_file(key, p)?;
        match std::fs::read_to_string(&full) {
            Ok(t) => Some((full, t)),
            Err(e) => {
                self.err(key, format!("{}: {e}", full.display()));
                None
            }
        }
    }

    /// The spectrum of a table form at `key`, checked against `bounds`.
    fn table_spectrum(
        &mut self,
        key: &str,
        t: &SpectrumTableDef,
        bounds: Bounds,
    ) -> Option<Sourced> {
        let inline = t.wavelength_nm.is_some() || t.wavelength_um.is_some() || t.value.is_some();
        match (&t.file, inline) {
            (Some(_), true) => {
                self.err(
                    key,
                    "give `file` or an inline spectrum (`wavelength_nm`, `value`), not both",
                );
                None
            }
            (None, false) => {
                self.err(
                    key,
                    "give `file: X.csv` or `{wavelength_nm: [..], value: [..]}`",
                );
                None
            }
            (Some(f), false) => {
                let fkey = format!("{key}.file");
                let (full, text) = self.read_text(&fkey, f)?;
                match Spectrum::parse_csv(&text, bounds) {
                    Ok(spectrum) => Some(Sourced {
                        spectrum,
                        source: format!("file {}", full.display()),
                    }),
                    Err(e) => {
                        self.err(
                            &fkey,
                            format!("{}:{}: {}", full.display(), e.line, e.message),
                        );
                        None
                    }
                }
            }
            (None, true) => {
                let (wkey, nm) = match (&t.wavelength_nm, &t.wavelength_um) {
                    (Some(_), Some(_)) => {
                        self.err(key, "give `wavelength_nm` or `wavelength_um`, not both");
                        return None;
                    }
                    (Some(w), None) => ("wavelength_nm", w.clone()),
                    (None, Some(w)) => ("wavelength_um", w.iter().map(|v| v * 1000.0).collect()),
                    (None, None) => {
                        self.err(key, "missing field `wavelength_nm` (or `wavelength_um`)");
                        return None;
                    }
                };
                let Some(values) = &t.value else {
                    self.err(key, "missing field `value`");
                    return None;
                };
                match Spectrum::new(nm, values.clone(), bounds) {
                    Ok(spectrum) => Some(Sourced {
                        spectrum,
                        source: "inline spectrum".into(),
                    }),
                    Err(e) => {
                        let at = match e.index {
                            Some(i) if e.message.starts_with("value") => {
                                format!("{key}.value[{i}]")
                            }
                            Some(i) => format!("{key}.{wkey}[{i}]"),
                            None => key.to_string(),
                        };
                        self.err(&at, e.message);
                        None
                    }
                }
            }
        }
    }

    /// Expands `bands`: the sensor block's bands first, then the named ones, each with its
    /// response.
    pub(crate) fn expand_bands(&mut self, src: &BandsDef) -> Vec<ExpandedBand> {
        let mut out = Vec::new();
        let block = match (&src.sensor, &src.srf) {
            (Some(_), Some(_)) => {
                self.err("bands.srf", "give `sensor` or `srf`, not both");
                None
            }
            (Some(name), None) => {
                let key = "bands.sensor";
                if let Some(bands) = srf::sensor(name) {
                    Some((key, bands.to_vec(), name.clone()))
                } else {
                    self.err(key, suggest::unknown("sensor", name, &srf::SENSORS));
                    None
                }
            }
            (None, Some(file)) => {
                let key = "bands.srf";
                match self.read_text(key, file) {
                    None => None,
                    Some((full, text)) => match parse_bands_csv(&text) {
                        Ok(b) => Some((key, b, format!("srf {}", full.display()))),
                        Err(e) => {
                            self.err(key, format!("{}:{}: {}", full.display(), e.line, e.message));
                            None
                        }
                    },
                }
            }
            (None, None) => {
                for k in ["only", "direct_fraction", "thermal"] {
                    let present = match k {
                        "only" => src.only.is_some(),
                        "thermal" => src.thermal.is_some(),
                        _ => src.direct_fraction.is_some(),
                    };
                    if present {
                        self.err(
                            &format!("bands.{k}"),
                            format!(
                                "`{k}` belongs to a sensor block: give `sensor: NAME` or `srf: \
                                 FILE.csv` with it"
                            ),
                        );
                    }
                }
                None
            }
        };
        if let Some((key, table, source)) = block {
            let names: Vec<&str> = table.iter().map(|(n, _)| n.as_str()).collect();
            let chosen: Vec<usize> = match &src.only {
                None => (0..table.len()).collect(),
                Some(only) => {
                    if only.is_empty() {
                        self.err("bands.only", "must name at least one band");
                    }
                    let mut v = Vec::new();
                    for (i, b) in only.iter().enumerate() {
                        match names.iter().position(|n| n == b) {
                            Some(j) if v.contains(&j) => self.err(
                                &format!("bands.only[{i}]"),
                                format!("band `{b}` is named twice"),
                            ),
                            Some(j) => v.push(j),
                            None => self.err(
                                &format!("bands.only[{i}]"),
                                suggest::unknown(&format!("band of {source}"), b, &names),
                            ),
                        }
                    }
                    v
                }
            };
            let thermal_sensor = srf::THERMAL_SENSORS.contains(&source.as_str());
            let (f, thermal) = match (src.direct_fraction, src.thermal) {
                (Some(_), Some(_)) => {
                    self.err(
                        "bands.thermal",
                        "give `direct_fraction` (reflective bands) or `thermal` (thermal bands), \
                         not both",
                    );
                    (None, None)
                }
                (Some(_), None) if thermal_sensor => {
                    self.err(
                        "bands.direct_fraction",
                        format!(
                            "the bands of `{source}` are thermal: give `thermal: \
                             {{sky_temperature: K}}` instead of `direct_fraction`"
                        ),
                    );
                    (None, None)
                }
                (None, Some(_)) if src.sensor.is_some() && !thermal_sensor => {
                    self.err(
                        "bands.thermal",
                        format!(
                            "the bands of `{source}` are reflective: give `direct_fraction` \
                             instead of `thermal`"
                        ),
                    );
                    (None, None)
                }
                (f, t @ Some(_)) => (f, t),
                (Some(f), None) => (Some(f), None),
                (None, None) => {
                    let need = if thermal_sensor {
                        "`thermal`: the bands of `{}` are thermal"
                    } else {
                        "`direct_fraction` (or `thermal` for thermal bands): the bands of `{}` \
                         are reflective"
                    };
                    self.err(
                        "bands",
                        format!("missing field {}", need.replace("{}", &source)),
                    );
                    (None, None)
                }
            };
            for j in chosen {
                let (name, s) = &table[j];
                let response = Response::Table(s.clone());
                let def = BandDef {
                    range_um: Some(response.support_um()),
                    direct_fraction: f,
                    thermal,
                    srf: None,
                };
                out.push(ExpandedBand {
                    name: name.clone(),
                    key: key.to_string(),
                    def,
                    response: Some(response),
                    source: format!("{source} {name}"),
                });
            }
        }
        for (name, def) in src.named.iter() {
            let key = format!("bands.{name}");
            if out.iter().any(|b| b.name == *name) {
                self.err(
                    &key,
                    format!("band `{name}` is also a band of the sensor block"),
                );
                continue;
            }
            let mut def = def.clone();
            let (response, source) = match &def.srf {
                Some(file) => {
                    let fkey = format!("{key}.srf");
                    if def.range_um.is_some() {
                        self.err(&fkey, "give `range_um` or `srf`, not both (the range is the response's support)");
                    }
                    let Some((full, text)) = self.read_text(&fkey, file) else {
                        continue;
                    };
                    match Spectrum::parse_csv(&text, Bounds::NonNegative) {
                        Ok(s) => {
                            let r = Response::Table(s);
                            def.range_um = Some(r.support_um());
                            (Some(r), format!("srf {}", full.display()))
                        }
                        Err(e) => {
                            self.err(
                                &fkey,
                                format!("{}:{}: {}", full.display(), e.line, e.message),
                            );
                            continue;
                        }
                    }
                }
                None => match def.range_um {
                    Some(r) if r[0] > 0.0 && r[0] < r[1] && r[1].is_finite() => (
                        Some(Response::Box { range_um: r }),
                        format!("box {}–{} µm", r[0], r[1]),
                    ),
                    _ => (None, "none (no range_um)".into()),
                },
            };
            out.push(ExpandedBand {
                name: name.clone(),
                key,
                def,
                response,
                source,
            });
        }
        out
    }

    /// The solar spectrum of reflective bands: `illumination.solar_spectrum` or ASTM G173.
    pub(crate) fn solar(&mut self, def: Option<&SpectrumDef>) -> (Spectrum, String) {
        let default = || {
            (
                solar_spectrum().clone(),
                "ASTM G173-03 extraterrestrial (data/spectra/solar-astm-g173-etr.csv)".to_string(),
            )
        };
        match def {
            None => default(),
            Some(SpectrumDef::Number(_)) => {
                self.err(
                    "illumination.solar_spectrum",
                    "give a spectrum (`{file: X.csv}` or inline), not a number",
                );
                default()
            }
            Some(SpectrumDef::Table(t)) => {
                match self.table_spectrum("illumination.solar_spectrum", t, Bounds::NonNegative) {
                    Some(s) => (s.spectrum, s.source),
                    None => default(),
                }
            }
        }
    }

    /// The per-band optics of material `mkey` (`materials.NAME`): the file's per-band entries
    /// and, for the other bands, the band averages of the all-band values. Returns (band, key
    /// path, optics) in band order, then the per-band entries naming no band (for the unknown-
    /// band error), and the sources of the averaged optics.
    pub(crate) fn band_optics(
        &mut self,
        mkey: &str,
        optics: &OpticsMapDef,
        bands: &[ExpandedBand],
        solar: &Spectrum,
    ) -> (Vec<(String, String, OpticsDef)>, Vec<String>) {
        let okey = format!("{mkey}.optics");
        let mut out: Vec<(String, String, OpticsDef)> = optics
            .bands
            .iter()
            .map(|(b, o)| (b.clone(), format!("{okey}.{b}"), *o))
            .collect();
        let mut sources = Vec::new();
        if !optics.has_all_band() {
            if optics.transmittance.is_some() {
                self.err(
                    &format!("{okey}.transmittance"),
                    "an all-band `transmittance` needs an all-band `reflectance`",
                );
            }
            return (out, sources);
        }
        // The spectra (or numbers) of ρ, τ, ε.
        let mut one =
            |v: &mut Self, what: &str, d: &Option<SpectrumDef>| -> Option<Option<Value>> {
                let key = format!("{okey}.{what}");
                match d {
                    None => Some(None),
                    Some(SpectrumDef::Number(x)) => Some(Some(Value::Number(*x))),
                    Some(SpectrumDef::Table(t)) => {
                        let s = v.table_spectrum(&key, t, Bounds::UnitInterval)?;
                        sources.push(format!("{what}: {}", s.source));
                        Some(Some(Value::Spectrum(s.spectrum)))
                    }
                }
            };
        let (rho, tau, eps) = if let Some(p) = &optics.prospect {
            let pkey = format!("{okey}.prospect");
            for k in ["reflectance", "transmittance", "emissivity"] {
                let given = match k {
                    "reflectance" => optics.reflectance.is_some(),
                    "transmittance" => optics.transmittance.is_some(),
                    _ => optics.emissivity.is_some(),
                };
                if given {
                    self.err(
                        &format!("{okey}.{k}"),
                        format!("give `prospect` or `{k}`, not both (PROSPECT gives ρ and τ)"),
                    );
                }
            }
            let params = ProspectParams {
                n: p.n,
                cab: p.cab,
                car: p.car,
                ant: p.ant,
                cbrown: p.cbrown,
                cw: p.cw,
                cm: p.cm,
            };
            let problems = params.check();
            for (name, m) in &problems {
                self.err(
                    &format!("{pkey}.{name}"),
                    format!("PROSPECT-D `{name}` {m}"),
                );
            }
            if !problems.is_empty() {
                return (out, sources);
            }
            let (r, t) = prospect_d(&params);
            sources.push(format!(
                "prospect-d: N={} cab={} car={} ant={} cbrown={} cw={} cm={}",
                p.n, p.cab, p.car, p.ant, p.cbrown, p.cw, p.cm
            ));
            (Some(Value::Spectrum(r)), Some(Value::Spectrum(t)), None)
        } else {
            let r = one(self, "reflectance", &optics.reflectance);
            let t = one(self, "transmittance", &optics.transmittance);
            let e = one(self, "emissivity", &optics.emissivity);
            let (Some(r), Some(t), Some(e)) = (r, t, e) else {
                return (out, sources);
            };
            (r, t, e)
        };
        for b in bands {
            if optics.bands.get(&b.name).is_some() {
                continue;
            }
            let reflective = b.def.thermal.is_none();
            let weight = reflective.then_some(solar);
            let mut fail = false;
            let mut mean = |v: &mut Self, what: &str, x: &Option<Value>| -> Option<f64> {
                match x {
                    None => None,
                    Some(Value::Number(n)) => Some(*n),
                    Some(Value::Spectrum(s)) => {
                        let key = if optics.prospect.is_some() {
                            format!("{okey}.prospect")
                        } else {
                            format!("{okey}.{what}")
                        };
                        let Some(r) = &b.response else {
                            v.err(
                                &key,
                                format!(
                                    "band `{}` has no `range_um` or `srf`: a spectrum needs the \
                                     band's response",
                                    b.name
                                ),
                            );
                            fail = true;
                            return None;
                        };
                        match r.band_mean(s, weight) {
                            Ok(m) => Some(m),
                            Err(e) => {
                                v.err(&key, format!("band `{}`: {e}", b.name));
                                fail = true;
                                None
                            }
                        }
                    }
                }
            };
            let o = OpticsDef {
                reflectance: mean(self, "reflectance", &rho),
                transmittance: mean(self, "transmittance", &tau),
                emissivity: mean(self, "emissivity", &eps),
            };
            if !fail {
                out.push((b.name.clone(), format!("{okey}.{}", b.name), o));
            }
        }
        (out, sources)
    }
}

/// An all-band value: a number, or a spectrum to average.
enum Value {
    Number(f64),
    Spectrum(Spectrum),
}
