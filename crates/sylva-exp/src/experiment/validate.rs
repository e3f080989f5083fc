//! The validator: the checks every key shares (finite, positive, within a range, an existing
//! file, reported at the key's line) and [`Validator::run`], which checks a whole file and
//! builds the [`Experiment`].

use crate::error::{Diagnostic, Diagnostics, Error, Result};
use crate::exr_file::ExrCompression;
use crate::schema::{ExperimentFile, ObjectDef, PlacementDef};
use crate::span::SpanIndex;
use crate::suggest;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use sylva_render::{BandKind, Sun};
use sylva_scene::{Boundary, Crs, Material, Tile};

use super::{sensors, Experiment, Object, MAX_DEPTH_LIMIT};

/// Whether `s` is a usable file-name and channel-name component.
pub(super) fn is_simple_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

pub(crate) struct Validator<'a> {
    pub(super) file: &'a Path,
    pub(super) dir: &'a Path,
    pub(super) spans: &'a SpanIndex,
    pub(super) diags: Vec<Diagnostic>,
}

/// Every material name object `o` (at key path `key`) refers to, with the key path of the
/// reference.
fn material_refs(o: &ObjectDef, key: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    if let Some(lc) = &o.leaf_cloud {
        out.push((format!("{key}.leaf_cloud.material"), lc.material.clone()));
    }
    if let Some(m) = &o.model {
        for (name, mat) in m.materials.iter() {
            out.push((format!("{key}.model.materials.{name}"), mat.clone()));
        }
    }
    if let Some(t) = &o.tree {
        out.push((
            format!("{key}.tree.materials.leaf"),
            t.materials.leaf.clone(),
        ));
        if let Some(m) = &t.materials.trunk {
            out.push((format!("{key}.tree.materials.trunk"), m.clone()));
        }
    }
    for (kind, m) in [
        ("corn", o.corn.as_ref().map(|c| &c.materials)),
        ("lsystem", o.lsystem.as_ref().map(|l| &l.materials)),
    ] {
        if let Some(m) = m {
            out.push((format!("{key}.{kind}.materials.stem"), m.stem.clone()));
            out.push((format!("{key}.{kind}.materials.leaf"), m.leaf.clone()));
        }
    }
    out
}

impl Validator<'_> {
    pub(crate) fn err(&mut self, path: &str, message: impl Into<String>) {
        self.diags
            .push(Diagnostic::at_key(self.file, self.spans, path, message));
    }

    /// Checks that `v` is finite; reports and returns false otherwise.
    pub(crate) fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.err(path, format!("must be a finite number, not {v}"));
            false
        }
    }

    pub(crate) fn positive(&mut self, path: &str, v: f64) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        if v > 0.0 {
            true
        } else {
            self.err(path, format!("must be positive, not {v}"));
            false
        }
    }

    pub(crate) fn non_negative(&mut self, path: &str, v: f64) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        if v >= 0.0 {
            true
        } else {
            self.err(path, format!("must not be negative, not {v}"));
            false
        }
    }

    /// Checks lo ≤ v ≤ hi (or v < hi when `open_hi`).
    pub(crate) fn within(&mut self, path: &str, v: f64, lo: f64, hi: f64, open_hi: bool) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        let ok = v >= lo && if open_hi { v < hi } else { v <= hi };
        if !ok {
            let close = if open_hi { ")" } else { "]" };
            self.err(path, format!("must be in [{lo}, {hi}{close}, not {v}"));
        }
        ok
    }

    pub(crate) fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }

    pub(crate) fn existing_file(&mut self, path: &str, p: &Path) -> Option<PathBuf> {
        let full = self.resolve(p);
        match sylva_scene::input::check_file(&full, u64::MAX) {
            Ok(_) => Some(full),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                self.err(path, format!("file not found: {}", full.display()));
                None
            }
            Err(e) => {
                self.err(path, format!("{}: {e}", full.display()));
                None
            }
        }
    }

    pub(crate) fn range_pair(&mut self, path: &str, r: [f64; 2], what: &str) -> bool {
        let ok0 = self.finite(&format!("{path}[0]"), r[0]);
        let ok1 = self.finite(&format!("{path}[1]"), r[1]);
        if ok0 && ok1 && r[0] >= r[1] {
            self.err(
                path,
                format!(
                    "{what} [{}, {}] is empty: the first value must be smaller",
                    r[0], r[1]
                ),
            );
            return false;
        }
        ok0 && ok1
    }

    pub(super) fn run(
        mut self,
        src: ExperimentFile,
        hash: String,
        spans: SpanIndex,
    ) -> Result<Experiment> {
        for (path, (line, column)) in self.spans.duplicates() {
            let (l0, _) = self.spans.locate(path);
            self.diags.push(Diagnostic {
                file: self.file.to_path_buf(),
                line: *line,
                column: *column,
                path: crate::span::parent(path).to_string(),
                message: format!(
                    "duplicate key `{}` (first given on line {l0})",
                    &path[crate::span::parent(path).len()..].trim_start_matches('.')
                ),
            });
        }
        let name = match &src.name {
            Some(n) if n.trim().is_empty() => {
                self.err("name", "must not be empty");
                String::new()
            }
            // The name is the default output folder `out/NAME` and goes into file names: one
            // plain path component, never one that leaves `out/`.
            Some(n)
                if n.contains(['/', '\\', '\0'])
                    || n == "."
                    || n == ".."
                    || n.chars().any(char::is_control) =>
            {
                self.err(
                    "name",
                    format!(
                        "`{}` cannot be a folder name (the default output is `out/NAME`): no \
                         `/`, `\\`, control characters, `.` or `..`",
                        n.escape_debug()
                    ),
                );
                String::new()
            }
            Some(n) => n.clone(),
            None => self
                .file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "experiment".into()),
        };

        let crs = src.crs.as_deref().and_then(|t| match Crs::parse(t) {
            Ok(c) => Some(c),
            Err(m) => {
                self.err("crs", m);
                None
            }
        });

        // Scene tile.
        let ext = src.scene.extent;
        let ok_x = self.range_pair("scene.extent[0]", ext[0], "x range");
        let ok_y = self.range_pair("scene.extent[1]", ext[1], "y range");
        let tile = Tile {
            x: ext[0],
            y: ext[1],
            boundary: src.scene.boundary,
        };
        let tile_ok = ok_x
            && ok_y
            && self.extent_side("scene.extent[0]", ext[0])
                & self.extent_side("scene.extent[1]", ext[1]);
        let surround = match src.scene.surround {
            crate::schema::SurroundDef::Nodata => sylva_render::Surround::NoData,
            crate::schema::SurroundDef::Black => {
                if tile.boundary != Boundary::Open {
                    self.err(
                        "scene.surround",
                        "a surround lies outside an open tile: it needs `boundary: open` (a \
                         periodic tile has no outside)",
                    );
                }
                sylva_render::Surround::Black
            }
        };

        // Bands (a sensor block expanded) and the solar spectrum of band averages.
        let expanded = self.expand_bands(&src.bands);
        let (solar, solar_source) = self.solar(src.illumination.solar_spectrum.as_ref());
        let (bands, band_centre) = self.bands(&src, &expanded);
        let band_names: Vec<&str> = expanded.iter().map(|b| b.name.as_str()).collect();
        let mut spectral = crate::spectral::Spectral {
            bands: expanded
                .iter()
                .map(|b| (b.name.clone(), b.response.clone(), b.source.clone()))
                .collect(),
            solar: solar_source,
            materials: Vec::new(),
        };
        let any_thermal = bands
            .iter()
            .any(|b| matches!(b.kind, BandKind::Thermal { .. }));

        // Material references, in the order they appear.
        let material_names: Vec<&str> = src.materials.iter().map(|(n, _)| n.as_str()).collect();
        let mut used: BTreeSet<String> = BTreeSet::new();
        let mut check_ref = |v: &mut Self, path: &str, m: &str| {
            if material_names.contains(&m) {
                used.insert(m.to_string());
            } else {
                v.err(path, suggest::unknown("material", m, &material_names));
            }
        };
        let mut dem = None;
        if let Some(g) = &src.scene.ground {
            if let Some(d) = &g.dem {
                dem = self.existing_file("scene.ground.dem", d);
            }
            match &g.material {
                Some(m) => check_ref(&mut self, "scene.ground.material", m),
                None => self.err("scene.ground", "missing field `material`"),
            }
        }
        for (i, o) in src.scene.objects.iter().enumerate() {
            for (path, m) in material_refs(o, &format!("scene.objects[{i}]")) {
                check_ref(&mut self, &path, &m);
            }
        }

        // Materials: every declared one is checked; the used ones go into the scene.
        let mut materials = Vec::new();
        for (mname, mdef) in src.materials.iter() {
            let (m, sources) = self.material(mname, mdef, &band_names, &bands, &expanded, &solar);
            if used.contains(mname.as_str()) {
                if !sources.is_empty() {
                    spectral.materials.push((mname.clone(), sources));
                }
                let key = format!("materials.{mname}");
                for (b, band) in bands.iter().enumerate() {
                    if !mdef.optics.covers(&band.name) {
                        self.err(
                            &format!("{key}.optics"),
                            format!(
                                "no optics for band `{}`: a material in the scene needs \
                                 optics for every band",
                                band_names[b]
                            ),
                        );
                    }
                }
                if any_thermal && mdef.temperature.is_none() {
                    self.err(
                        &key,
                        "missing `temperature`: a material in the scene needs one when \
                         a band is thermal",
                    );
                }
                materials.push(m);
            }
        }
        let index_of = |name: &str| -> u32 {
            materials
                .iter()
                .position(|m: &Material| m.name == name)
                .unwrap_or(0) as u32
        };
        let ground = src
            .scene
            .ground
            .as_ref()
            .and_then(|g| g.material.as_deref())
            .filter(|m| used.contains(*m))
            .map(index_of);

        // Objects.
        let mut objects = Vec::new();
        let mut seen_names = BTreeSet::new();
        for (i, o) in src.scene.objects.iter().enumerate() {
            let key = format!("scene.objects[{i}]");
            if o.name.trim().is_empty() {
                self.err(&format!("{key}.name"), "must not be empty");
            } else if !seen_names.insert(o.name.clone()) {
                self.err(
                    &format!("{key}.name"),
                    format!("object name `{}` is used twice", o.name),
                );
            }
            let pkey = format!("{key}.placement");
            let placement = self.placement(&pkey, &o.placement, &tile, tile_ok);
            let rows_cell = match &o.placement {
                PlacementDef::Rows(r) => Some([r.row_width, r.plant_spacing]),
                _ => None,
            };
            let geometry = self.geometry(&key, o, &index_of, rows_cell);
            if let (Some(geometry), Some(placement)) = (geometry, placement) {
                objects.push(Object {
                    name: o.name.clone(),
                    key,
                    geometry,
                    placement,
                });
            }
        }

        // Illumination.
        let sun = src.illumination.sun;
        self.within("illumination.sun.zenith", sun.zenith, 0.0, 90.0, true);
        if self.finite("illumination.sun.azimuth", sun.azimuth) {
            self.in_range(
                "illumination.sun.azimuth",
                sun.azimuth,
                sylva_scene::range::ANGLE_DEG,
            );
        }
        let sun = Sun {
            zenith_deg: sun.zenith,
            azimuth_deg: sun.azimuth.rem_euclid(360.0),
        };

        // Sensors.
        if src.sensors.is_empty() {
            self.err("sensors", "at least one sensor is needed");
        }
        let mut sensors = Vec::new();
        let ground_at = match &src.scene.ground {
            None => sensors::GroundAt::None,
            Some(g) if g.dem.is_some() => sensors::GroundAt::Dem,
            Some(_) => sensors::GroundAt::Flat(0.0),
        };
        for (sname, sdef) in src.sensors.iter() {
            if let Some(s) = self.sensor(sname, sdef, &tile, tile_ok, &sun, ground_at) {
                sensors.push(s);
            }
        }

        // Render settings.
        let r = src.render;
        if r.min_depth == 0 {
            self.err("render.min_depth", "must be at least 1");
        }
        if r.max_depth < r.min_depth.max(1) {
            self.err(
                "render.max_depth",
                format!(
                    "must be at least min_depth ({}), not {}",
                    r.min_depth, r.max_depth
                ),
            );
        } else if r.max_depth > MAX_DEPTH_LIMIT {
            self.err(
                "render.max_depth",
                format!("must be at most {MAX_DEPTH_LIMIT}, not {}", r.max_depth),
            );
        }

        if src.sweep.is_some() {
            self.err(
                "sweep",
                "this is a sweep file (it has a `sweep:` block): run it with `sylva sweep`, \
                 which renders the experiment at every point",
            );
        }
        let (output, geotiff, exr_compression, quicklooks) = match &src.output {
            Some(o) => {
                let key = if self.spans.contains("output.dir") {
                    "output.dir"
                } else {
                    "output"
                };
                let dir = match &o.dir {
                    Some(p) if p.as_os_str().is_empty() => {
                        self.err(key, "must not be empty");
                        PathBuf::new()
                    }
                    Some(p) => self.resolve(p),
                    None => self.dir.join("out").join(&name),
                };
                (dir, o.geotiff, o.exr_compression, o.quicklooks)
            }
            None => (
                self.dir.join("out").join(&name),
                true,
                ExrCompression::default(),
                true,
            ),
        };

        let pv = crate::limits::path_vertices(r.min_depth, r.max_depth);
        crate::limits::check(
            &mut self,
            src.limits.as_ref(),
            &tile,
            &objects,
            &sensors,
            pv,
            bands.len() as u64,
        );
        if !self.diags.is_empty() {
            // File order: by line, then column.
            self.diags.sort_by_key(|d| (d.line, d.column));
            return Err(Error::Invalid(Diagnostics(self.diags)));
        }
        Ok(Experiment {
            file: self.file.to_path_buf(),
            dem,
            name,
            seed: src.seed,
            hash,
            crs,
            tile,
            surround,
            materials,
            ground,
            objects,
            bands,
            band_centre,
            spectral,
            sun,
            sensors,
            min_depth: r.min_depth,
            max_depth: r.max_depth,
            output,
            geotiff,
            exr_compression,
            quicklooks,
            species_required: src.scene.species_required,
            source: src,
            spans,
        })
    }
}
