//! The validated experiment: [`load`] parses and checks a file, reporting every problem with its
//! file, line, column and key path; [`Experiment::build_scene`] and [`Experiment::render_spec`]
//! turn it into what the generators and renderers take.

use crate::error::{Diagnostic, Diagnostics, Error, Result};
use crate::schema::{
    AssignDef, BandDef, ExperimentFile, LadDef, LeafDef, LeafShapeKind, ListFormat, MaterialDef,
    ObjectDef, OpticsDef, PlacementDef, SensorDef, ShapeDef,
};
use crate::span::SpanIndex;
use crate::suggest;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use sylva_gen::corn::CornParams;
use sylva_gen::leaf_cloud::{Amount, CrownShape, Lad, LeafCloud, LeafShape};
use sylva_gen::lsystem::{Grammar, TurtleOptions};
use sylva_gen::model::{MaterialMap, NameSource};
use sylva_gen::placement::{Placed, Rows};
use sylva_gen::tree::TreeParams;
use sylva_optics::surface::Optics;
use sylva_optics::thermal::PlanckTable;
use sylva_optics::MAX_BANDS;
use sylva_render::{Band, BandKind, RenderSpec, Sensor, SensorKind, Sun, View};
use sylva_scene::{Boundary, Crs, Material, Temperature, Tile};

/// Largest image of one view (pixels), the same limit as the renderers'.
pub const MAX_VIEW_PIXELS: u64 = 100_000_000;
/// Most views of one principal-plane sweep.
pub const MAX_SWEEP_VIEWS: usize = 1000;
/// Largest `render.max_depth`.
pub const MAX_DEPTH_LIMIT: u32 = 100_000;
/// Largest height difference between opposite edges of a periodic terrain (m).
pub const MAX_SEAM_STEP_M: f64 = 0.05;

mod build;
mod objects;
mod sensors;
mod world;

pub use sensors::{
    DEFAULT_BRF_CELLS, MAX_BRF_CELLS, MAX_FISHEYE_RINGS, MAX_TARGET_SPP, SCALAR_TARGET_FIRST_SPP,
};

pub use build::{ObjectReport, SceneReport};
pub(crate) use objects::region_area;

/// A validated experiment: every name resolved, every number checked, paths absolute.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// The experiment file.
    pub file: PathBuf,
    /// The experiment's name (`name:` or the file stem).
    pub name: String,
    /// The seed of every random stream.
    pub seed: u64,
    /// BLAKE3 (hex) of the experiment file's bytes.
    pub hash: String,
    /// The coordinate reference system of the world coordinates (`crs:`), if given.
    pub crs: Option<Crs>,
    /// The tile and its boundary.
    pub tile: Tile,
    /// Materials that the scene uses, in file order; indices below refer to this list, which is
    /// also the scene's material list.
    pub materials: Vec<Material>,
    /// The ground's material index, if there is a ground.
    pub ground: Option<u32>,
    /// The DEM the ground is built from; `None` means a flat plane at z = 0.
    pub dem: Option<PathBuf>,
    /// Objects in file order.
    pub objects: Vec<Object>,
    /// Bands in file order.
    pub bands: Vec<Band>,
    /// Per band: report the band-centre brightness temperature too (thermal bands only).
    pub band_centre: Vec<bool>,
    /// The sun.
    pub sun: Sun,
    /// Sensors in file order, principal-plane sweeps expanded into views.
    pub sensors: Vec<Sensor>,
    /// Russian roulette begins after this depth.
    pub min_depth: u32,
    /// Hard maximum of path vertices.
    pub max_depth: u32,
    /// Output folder (absolute, or relative to the working directory when the file's path was).
    pub output: PathBuf,
    /// Whether orthographic views are also written as GeoTIFF (`output: {geotiff: false}`
    /// turns it off).
    pub geotiff: bool,
    /// Whether every row of a species-filtered tree list must be claimed by an object
    /// (`scene.species_required`).
    pub species_required: bool,
    /// The file as written.
    pub source: ExperimentFile,
    pub(crate) spans: SpanIndex,
}

/// One object of the scene: a geometry built once, instanced at every placement.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Its name.
    pub name: String,
    /// Its key path, `scene.objects[i]`.
    pub key: String,
    /// The geometry.
    pub geometry: Geometry,
    /// Where it goes.
    pub placement: Placement,
}

/// An object's geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A crown volume filled with generated leaves.
    LeafCloud(LeafCloud),
    /// Explicit disc leaves from a file.
    LeafFile {
        /// The leaf file.
        path: PathBuf,
        /// Crown centre relative to the object origin (m).
        offset: [f64; 3],
        /// Material index.
        material: u32,
    },
    /// A mesh from an OBJ or glTF file.
    Model(ModelGeometry),
    /// Procedural trees, `variants` of them seeded apart.
    Tree {
        /// The tree's parameters (materials as scene indices).
        params: TreeParams,
        /// Variants and how they are assigned.
        variants: Variants,
    },
    /// Calibrated maize plants.
    Corn {
        /// The plant's parameters (materials as scene indices, leaf area resolved).
        params: CornParams,
        /// The target LAI and its row cell `[row_width, plant_spacing]` (m), when given.
        target_lai: Option<(f64, [f64; 2])>,
        /// Variants and how they are assigned.
        variants: Variants,
    },
    /// Plants from an L-system grammar.
    Lsystem {
        /// The grammar file.
        path: PathBuf,
        /// The parsed grammar.
        grammar: Grammar,
        /// Parameter overrides, in file order.
        params: Vec<(String, f64)>,
        /// Turtle step, angle, width and materials.
        turtle: TurtleOptions,
        /// Variants and how they are assigned.
        variants: Variants,
    },
}

/// How many differently seeded meshes a generated object has, and which placement gets which.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variants {
    /// Number of meshes (≥ 1).
    pub count: usize,
    /// Round robin or seeded random.
    pub assign: AssignDef,
}

/// Most variants of one object.
pub const MAX_VARIANTS: u64 = 1000;

/// Which file format a model comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelFormat {
    /// Wavefront OBJ.
    Obj,
    /// glTF or glb.
    Gltf,
}

/// A model object: its file and how the file's names become materials.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelGeometry {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: ModelFormat,
    /// File name → scene material index.
    pub materials: MaterialMap,
    /// Which names are looked up.
    pub by: NameSource,
    /// Whether the file is +y up (turned to +z up).
    pub y_up: bool,
}

/// An object's placements.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// Seeded random positions in the tile.
    Random {
        /// Number of objects.
        count: usize,
        /// Minimum distance between origins (m).
        min_distance: f64,
        /// Whether each gets a random rotation about z.
        random_rotation: bool,
    },
    /// Explicit positions (already wrapped into the tile under a periodic boundary).
    At(Vec<Placed>),
    /// A tree list.
    File(TreeList),
    /// Crop rows.
    Rows(Rows),
}

/// A tree-list placement.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeList {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: ListFormat,
    /// LESS/DART: the scene corner their x and y are measured from.
    pub corner: [f64; 2],
    /// Only rows of these species, if given.
    pub species: Option<Vec<String>>,
}

/// Parses and validates the experiment file at `path`.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::Invalid`] with every problem found
/// (malformed YAML and type errors stop at the first one; semantic problems are all reported).
pub fn load(path: &Path) -> Result<Experiment> {
    let bytes = sylva_scene::input::read_capped(path, sylva_scene::input::MAX_YAML_BYTES).map_err(
        |source| Error::Io {
            path: path.to_path_buf(),
            source,
        },
    )?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            // Where the first byte that is not UTF-8 sits (1-based line and byte column).
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            return Err(Error::Invalid(Diagnostics(vec![Diagnostic {
                file: path.to_path_buf(),
                line: 1 + good.iter().filter(|&&b| b == b'\n').count(),
                column: 1 + good.len() - line_start,
                path: String::new(),
                message: format!("not UTF-8 text: {}", e.utf8_error()),
            }])));
        }
    };
    from_str(&text, path)
}

/// Parses and validates experiment `text` as if read from `path` (relative paths in it are
/// relative to `path`'s folder).
///
/// # Errors
/// As [`load`], except that the file itself is not read.
pub fn from_str(text: &str, path: &Path) -> Result<Experiment> {
    // A UTF-8 byte-order mark (as some Windows editors write) is not part of the YAML; the
    // hash below still covers the file's bytes.
    let whole = text;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Some((line, column)) = crate::span::too_deep(text, crate::span::MAX_YAML_DEPTH) {
        return Err(Error::Invalid(Diagnostics(vec![Diagnostic {
            file: path.to_path_buf(),
            line,
            column,
            path: String::new(),
            message: format!(
                "the YAML is nested more than {} levels deep (`[`, `{{` or indentation); an \
                 experiment needs a few",
                crate::span::MAX_YAML_DEPTH
            ),
        }])));
    }
    let spans = SpanIndex::new(text);
    let source: ExperimentFile = match serde_yaml_ng::from_str(text) {
        Ok(s) => s,
        Err(e) => {
            return Err(Error::Invalid(Diagnostics(vec![serde_diagnostic(
                &e, path, &spans,
            )])))
        }
    };
    let hash = blake3::hash(whole.as_bytes()).to_hex().to_string();
    Validator {
        file: path,
        dir: path.parent().unwrap_or(Path::new("")),
        spans: &spans,
        diags: Vec::new(),
    }
    .run(source, hash, spans.clone())
}

/// A diagnostic from a serde_yaml_ng error: its location, the key path serde reports, and the
/// message with a suggestion for unknown keys and variants.
fn serde_diagnostic(e: &serde_yaml_ng::Error, file: &Path, spans: &SpanIndex) -> Diagnostic {
    let (line, column) = e.location().map_or((0, 0), |l| (l.line(), l.column()));
    let mut msg = e.to_string();
    if let Some(i) = msg.rfind(" at line ") {
        if e.location().is_some() {
            msg.truncate(i);
        }
    }
    let (path, message) = match msg.split_once(": ") {
        Some((p, m))
            if !p.is_empty()
                && p.chars()
                    .all(|c| c.is_alphanumeric() || "_-.[]".contains(c)) =>
        {
            (p.to_string(), m.to_string())
        }
        _ => (String::new(), msg.clone()),
    };
    // A conversion error about a child key (`@shape: ...`, see `schema::one_of`).
    if let Some(rest) = message.strip_prefix('@') {
        if let Some((child, m)) = rest.split_once(": ") {
            let child_path = if path.is_empty() {
                child.to_string()
            } else {
                format!("{path}.{child}")
            };
            let (line, column) = if spans.contains(&child_path) {
                spans.locate(&child_path)
            } else {
                (line, column)
            };
            return Diagnostic {
                file: file.to_path_buf(),
                line,
                column,
                path: child_path,
                message: m.to_string(),
            };
        }
    }
    Diagnostic {
        file: file.to_path_buf(),
        line,
        column,
        path,
        message: suggest::improve_serde_message(&message),
    }
}

/// A 64-bit seed for one random stream of the experiment: (seed, what, object name) hashed.
pub fn derive_seed(seed: u64, what: &str, name: &str) -> u64 {
    let mut h = blake3::Hasher::new();
    h.update(&seed.to_le_bytes());
    h.update(what.as_bytes());
    h.update(&[0]);
    h.update(name.as_bytes());
    let out = h.finalize();
    u64::from_le_bytes(out.as_bytes()[..8].try_into().expect("8 bytes"))
}

/// Whether `s` is a usable file-name and channel-name component.
fn is_simple_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

pub(crate) struct Validator<'a> {
    file: &'a Path,
    dir: &'a Path,
    spans: &'a SpanIndex,
    diags: Vec<Diagnostic>,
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
        let (line, column) = self.spans.locate(path);
        self.diags.push(Diagnostic {
            file: self.file.to_path_buf(),
            line,
            column,
            path: path.to_string(),
            message: message.into(),
        });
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

    fn run(mut self, src: ExperimentFile, hash: String, spans: SpanIndex) -> Result<Experiment> {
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

        // Bands.
        let (bands, band_centre) = self.bands(&src);
        let band_names: Vec<&str> = src.bands.iter().map(|(n, _)| n.as_str()).collect();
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
            let m = self.material(mname, mdef, &band_names, &bands);
            if used.contains(mname.as_str()) {
                let key = format!("materials.{mname}");
                for (b, band) in bands.iter().enumerate() {
                    if mdef.optics.get(&band.name).is_none() {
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
        let (output, geotiff) = match &src.output {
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
                (dir, o.geotiff)
            }
            None => (self.dir.join("out").join(&name), true),
        };

        let pv = crate::limits::path_vertices(r.min_depth, r.max_depth);
        crate::limits::check(
            &mut self,
            src.limits.as_ref(),
            &tile,
            &objects,
            &sensors,
            pv,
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
            materials,
            ground,
            objects,
            bands,
            band_centre,
            sun,
            sensors,
            min_depth: r.min_depth,
            max_depth: r.max_depth,
            output,
            geotiff,
            species_required: src.scene.species_required,
            source: src,
            spans,
        })
    }

    fn bands(&mut self, src: &ExperimentFile) -> (Vec<Band>, Vec<bool>) {
        if src.bands.is_empty() {
            self.err("bands", "at least one band is needed");
        }
        if src.bands.len() > MAX_BANDS {
            self.err(
                "bands",
                format!(
                    "{} bands given; one pass carries at most {MAX_BANDS}",
                    src.bands.len()
                ),
            );
        }
        let mut bands = Vec::new();
        let mut centre = Vec::new();
        for (name, def) in src.bands.iter() {
            let key = format!("bands.{name}");
            if !is_simple_name(name) {
                self.err(
                    &key,
                    format!("band name `{name}` may use only letters, digits, `_` and `-`"),
                );
            }
            let b = self.band(&key, name, def);
            centre.push(def.thermal.is_some_and(|t| t.band_centre));
            bands.push(b);
        }
        (bands, centre)
    }

    fn band(&mut self, key: &str, name: &str, def: &BandDef) -> Band {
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
                        "missing field `range_um`: a thermal band needs its range",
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
                        if self.positive(&format!("{tkey}.sky_radiance"), l) && range_ok {
                            let r = def.range_um.expect("range_ok");
                            PlanckTable::new(r).temperature(l)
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
            kind,
        }
    }

    fn material(
        &mut self,
        name: &str,
        def: &MaterialDef,
        band_names: &[&str],
        bands: &[Band],
    ) -> Material {
        let key = format!("materials.{name}");
        let mut optics = std::collections::BTreeMap::new();
        for (band, o) in def.optics.iter() {
            let okey = format!("{key}.optics.{band}");
            if !band_names.contains(&band.as_str()) {
                self.err(&okey, suggest::unknown("band", band, band_names));
                continue;
            }
            let thermal = bands
                .iter()
                .any(|b| b.name == *band && matches!(b.kind, BandKind::Thermal { .. }));
            if let Some(op) = self.optics(&okey, o, thermal) {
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
        Material {
            name: name.to_string(),
            optics,
            temperature,
        }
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

    fn leaf_cloud(
        &mut self,
        key: &str,
        lc: &crate::schema::LeafCloudDef,
        material: u32,
    ) -> Option<Geometry> {
        let mut ok = true;
        for (i, v) in lc.offset.iter().enumerate() {
            ok &= self.length(&format!("{key}.offset[{i}]"), *v);
        }
        let given = [lc.lai.is_some(), lc.count.is_some(), lc.file.is_some()]
            .iter()
            .filter(|&&b| b)
            .count();
        if given != 1 {
            self.err(
                key,
                format!("give exactly one of `lai`, `count` or `file` ({given} given)"),
            );
            return None;
        }
        if let Some(f) = &lc.file {
            let path = self.existing_file(&format!("{key}.file"), f)?;
            return ok.then_some(Geometry::LeafFile {
                path,
                offset: lc.offset,
                material,
            });
        }
        let amount = if let Some(lai) = lc.lai {
            ok &= self.positive(&format!("{key}.lai"), lai);
            Amount::Lai(lai)
        } else {
            let n = lc.count.expect("one of three is given");
            if n == 0 {
                self.err(&format!("{key}.count"), "must be at least 1");
                ok = false;
            }
            Amount::Count(n)
        };
        let shape = match &lc.shape {
            Some(s) => self.shape(&format!("{key}.shape"), s),
            None => {
                self.err(key, "missing field `shape` (needed with `lai` or `count`)");
                None
            }
        };
        let leaf = match &lc.leaf {
            Some(l) => {
                let (leaf, lad_ok) = self.leaf(&format!("{key}.leaf"), l);
                ok &= lad_ok;
                leaf
            }
            None => {
                self.err(key, "missing field `leaf` (needed with `lai` or `count`)");
                None
            }
        };
        let (shape, (leaf, lad)) = (shape?, leaf?);
        ok.then_some(Geometry::LeafCloud(LeafCloud {
            shape,
            offset: lc.offset,
            leaf,
            lad,
            amount,
            material,
        }))
    }

    /// The leaf shape and LAD of `leaf` at `lkey`; the flag is false when the LAD is invalid.
    fn leaf(&mut self, lkey: &str, l: &LeafDef) -> (Option<(LeafShape, Lad)>, bool) {
        let mut ok = true;
        let shape = match l.shape {
            LeafShapeKind::Disc => {
                if l.size.is_some() {
                    self.err(
                        &format!("{lkey}.size"),
                        "a disc leaf takes `radius`, not `size`",
                    );
                }
                match l.radius {
                    Some(r) if self.leaf_size(&format!("{lkey}.radius"), r) => {
                        Some(LeafShape::Disc { radius: r })
                    }
                    Some(_) => None,
                    None => {
                        self.err(lkey, "missing field `radius` (disc leaves)");
                        None
                    }
                }
            }
            LeafShapeKind::Square => {
                if l.radius.is_some() {
                    self.err(
                        &format!("{lkey}.radius"),
                        "a square leaf takes `size`, not `radius`",
                    );
                }
                match l.size {
                    Some(s) if self.leaf_size(&format!("{lkey}.size"), s) => {
                        Some(LeafShape::Square { size: s })
                    }
                    Some(_) => None,
                    None => {
                        self.err(lkey, "missing field `size` (square leaves)");
                        None
                    }
                }
            }
        };
        let lad = match l.lad {
            LadDef::Spherical => Lad::Spherical,
            LadDef::Planophile => Lad::Planophile,
            LadDef::Erectophile => Lad::Erectophile,
            LadDef::Uniform => Lad::Uniform,
            LadDef::Horizontal => Lad::Horizontal,
            LadDef::Vertical => Lad::Vertical,
            LadDef::MeanInclination(m) => {
                let p = format!("{lkey}.lad.mean_inclination");
                if self.finite(&p, m) && !(m > 0.0 && m < 90.0) {
                    self.err(&p, format!("must be in (0, 90), not {m}"));
                    ok = false;
                }
                Lad::MeanInclination(m)
            }
        };
        (shape.map(|s| (s, lad)), ok)
    }

    pub(crate) fn shape(&mut self, key: &str, s: &ShapeDef) -> Option<CrownShape> {
        let ok = match *s {
            ShapeDef::Box { size } => (0..3)
                .map(|i| self.size(&format!("{key}.box.size[{i}]"), size[i]))
                .fold(true, |a, b| a & b),
            ShapeDef::Sphere { radius } => self.size(&format!("{key}.sphere.radius"), radius),
            ShapeDef::Ellipsoid { radii } => (0..3)
                .map(|i| self.size(&format!("{key}.ellipsoid.radii[{i}]"), radii[i]))
                .fold(true, |a, b| a & b),
            ShapeDef::Cylinder { radius, height } => {
                self.size(&format!("{key}.cylinder.radius"), radius)
                    & self.size(&format!("{key}.cylinder.height"), height)
            }
            ShapeDef::Cone { radius, height } => {
                self.size(&format!("{key}.cone.radius"), radius)
                    & self.size(&format!("{key}.cone.height"), height)
            }
        };
        ok.then_some(match *s {
            ShapeDef::Box { size } => CrownShape::Box { size },
            ShapeDef::Sphere { radius } => CrownShape::Sphere { radius },
            ShapeDef::Ellipsoid { radii } => CrownShape::Ellipsoid { radii },
            ShapeDef::Cylinder { radius, height } => CrownShape::Cylinder { radius, height },
            ShapeDef::Cone { radius, height } => CrownShape::Cone { radius, height },
        })
    }

    fn placement(
        &mut self,
        key: &str,
        p: &PlacementDef,
        tile: &Tile,
        tile_ok: bool,
    ) -> Option<Placement> {
        match p {
            PlacementDef::Random {
                count,
                min_distance,
                random_rotation,
            } => {
                let mut ok = true;
                if *count == 0 {
                    self.err(&format!("{key}.random.count"), "must be at least 1");
                    ok = false;
                }
                let dkey = format!("{key}.random.min_distance");
                ok &= self.non_negative(&dkey, *min_distance)
                    && (*min_distance == 0.0 || self.size(&dkey, *min_distance));
                if ok && tile_ok && *min_distance > 0.0 {
                    // No packing of discs of diameter d covers more than π/(2√3) of the plane.
                    let r = 0.5 * min_distance;
                    let needed = *count as f64 * std::f64::consts::PI * r * r;
                    let densest = std::f64::consts::PI / (2.0 * 3f64.sqrt()) * tile.area();
                    if needed > densest {
                        self.err(
                            &format!("{key}.random"),
                            format!(
                                "{count} objects at least {min_distance} m apart cannot fit \
                                 in the {} m² tile",
                                tile.area()
                            ),
                        );
                        ok = false;
                    }
                }
                ok.then_some(Placement::Random {
                    count: *count,
                    min_distance: *min_distance,
                    random_rotation: *random_rotation,
                })
            }
            PlacementDef::At(points) => {
                if points.is_empty() {
                    self.err(&format!("{key}.at"), "at least one position is needed");
                    return None;
                }
                let mut out = Vec::with_capacity(points.len());
                let mut ok = true;
                for (i, pt) in points.iter().enumerate() {
                    let pkey = format!("{key}.at[{i}]");
                    if pt.len() != 2 && pt.len() != 3 {
                        self.err(
                            &pkey,
                            format!(
                                "a position is [x, y] or [x, y, z], not {} numbers",
                                pt.len()
                            ),
                        );
                        ok = false;
                        continue;
                    }
                    for (j, v) in pt.iter().enumerate() {
                        let jkey = format!("{pkey}[{j}]");
                        ok &= if j < 2 {
                            self.world_xy(&jkey, *v)
                        } else {
                            self.finite(&jkey, *v)
                                && self.in_range(&jkey, *v, sylva_scene::range::WORLD_Z)
                        };
                    }
                    let mut xy = [pt[0], pt[1]];
                    if tile_ok && tile.boundary == Boundary::Periodic {
                        xy = wrap_xy(xy, tile);
                    }
                    out.push(Placed {
                        xy,
                        z: pt.get(2).copied(),
                        rotation_deg: 0.0,
                        scale: 1.0,
                        ..Placed::default()
                    });
                }
                ok.then_some(Placement::At(out))
            }
            PlacementDef::File {
                path,
                format,
                corner,
                species,
            } => self.file_placement(key, path, *format, *corner, species.as_deref(), tile),
            PlacementDef::Rows(r) => self.rows_placement(&format!("{key}.rows"), r, tile),
        }
    }

    fn sensor(
        &mut self,
        name: &str,
        s: &SensorDef,
        tile: &Tile,
        tile_ok: bool,
        sun: &Sun,
        ground: sensors::GroundAt,
    ) -> Option<Sensor> {
        let key = format!("sensors.{name}");
        let mut ok = true;
        if !is_simple_name(name) {
            self.err(
                &key,
                format!("sensor name `{name}` may use only letters, digits, `_` and `-`"),
            );
            ok = false;
        }
        let kinds: Vec<&str> = [
            ("orthographic", s.orthographic.is_some()),
            ("principal_plane", s.principal_plane.is_some()),
            ("zenith_sweep", s.zenith_sweep.is_some()),
            ("perspective", s.perspective.is_some()),
            ("fisheye", s.fisheye.is_some()),
            ("brf", s.brf.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, given)| given.then_some(k))
        .collect();
        const ALL: &str = "`orthographic`, `principal_plane`, `zenith_sweep`, `perspective`, \
                           `fisheye` or `brf`";
        let kind_key = match kinds.as_slice() {
            [k] => *k,
            [] => {
                self.err(&key, format!("missing {ALL}"));
                return None;
            }
            [a, b, ..] => {
                self.err(
                    &key,
                    format!("give one of {ALL}, not several (`{a}` and `{b}` given)"),
                );
                return None;
            }
        };
        let brf_cells = s
            .brf
            .as_ref()
            .map(|b| b.cells.unwrap_or(sensors::DEFAULT_BRF_CELLS));
        let spp = self.sensor_spp(&key, s.spp, s.paths, brf_cells);
        ok &= spp.is_some();
        let (target, spp) = match (&s.stderr_target, spp) {
            (Some(t), Some(n)) => match self.stderr_target(&format!("{key}.stderr_target"), t, n) {
                Some((t, first)) => (Some(t), first),
                None => {
                    ok = false;
                    (None, n)
                }
            },
            (_, n) => (None, n.unwrap_or(1)),
        };
        let geometry = match kind_key {
            "perspective" | "fisheye" | "brf" => {
                for (field, given) in [
                    ("resolution", s.resolution.is_some()),
                    ("footprint", s.footprint.is_some()),
                    ("z_ref", s.z_ref.is_some()),
                ] {
                    if given {
                        self.err(
                            &format!("{key}.{field}"),
                            format!("`{field}` is for orthographic sensors, not `{kind_key}` ones"),
                        );
                        ok = false;
                    }
                }
                let k = format!("{key}.{kind_key}");
                if let Some(p) = &s.perspective {
                    self.perspective(&k, p, ground).map(|(g, v)| (g, vec![v]))
                } else if let Some(f) = &s.fisheye {
                    self.fisheye(&k, f, ground).map(|(g, v)| (g, vec![v]))
                } else {
                    let b = s.brf.as_ref().expect("one of the three");
                    self.brf(&k, b, tile, sun)
                }
            }
            _ => self.orthographic_sensor(&key, kind_key, s, tile, tile_ok, sun),
        };
        let (kind, views) = geometry?;
        ok.then(|| Sensor {
            name: name.to_string(),
            kind,
            views,
            spp,
            stderr_target: target,
        })
    }

    /// The geometry and views of an `orthographic`, `principal_plane` or `zenith_sweep` sensor
    /// at `key`.
    fn orthographic_sensor(
        &mut self,
        key: &str,
        kind_key: &str,
        s: &SensorDef,
        tile: &Tile,
        tile_ok: bool,
        sun: &Sun,
    ) -> Option<(SensorKind, Vec<View>)> {
        let mut ok = true;
        if s.paths.is_some() {
            // Reported by `sensor_spp`.
            ok = false;
        }
        // The block's own resolution, footprint and z_ref, or the sensor level's.
        let inner = match (&s.orthographic, &s.principal_plane, &s.zenith_sweep) {
            (Some(o), _, _) => (o.resolution, o.footprint, o.z_ref),
            (_, Some(p), _) => (p.resolution, p.footprint, p.z_ref),
            (_, _, Some(z)) => (z.resolution, z.footprint, z.z_ref),
            (None, None, None) => unreachable!("the caller checked the kind"),
        };
        let mut pick = |v: &mut Self, field: &str, a: bool, b: bool| -> bool {
            if a && b {
                v.err(
                    &format!("{key}.{field}"),
                    format!("`{field}` is given both here and in `{kind_key}`"),
                );
                ok = false;
            }
            a
        };
        let res = if pick(
            self,
            "resolution",
            inner.0.is_some(),
            s.resolution.is_some(),
        ) {
            (inner.0, format!("{key}.{kind_key}.resolution"))
        } else {
            (s.resolution, format!("{key}.resolution"))
        };
        let fp = if pick(self, "footprint", inner.1.is_some(), s.footprint.is_some()) {
            (inner.1, format!("{key}.{kind_key}.footprint"))
        } else {
            (s.footprint, format!("{key}.footprint"))
        };
        let zr = if pick(self, "z_ref", inner.2.is_some(), s.z_ref.is_some()) {
            (inner.2, format!("{key}.{kind_key}.z_ref"))
        } else {
            (s.z_ref, format!("{key}.z_ref"))
        };
        let resolution = match res.0 {
            Some(r) => {
                ok &= self.size(&res.1, r);
                r
            }
            None => {
                self.err(
                    key,
                    "missing field `resolution` (ground size of a pixel, m)",
                );
                ok = false;
                1.0
            }
        };
        if let Some(f) = fp.0 {
            ok &= self.range_pair(&format!("{}[0]", fp.1), f[0], "footprint x range");
            ok &= self.range_pair(&format!("{}[1]", fp.1), f[1], "footprint y range");
            for (i, r) in f.iter().enumerate() {
                for (j, v) in r.iter().enumerate() {
                    ok &= self.world_xy(&format!("{}[{i}][{j}]", fp.1), *v);
                }
            }
        }
        if let Some(z) = zr.0 {
            ok &= self.finite(&zr.1, z) && self.in_range(&zr.1, z, sylva_scene::range::WORLD_Z);
        }
        if ok && (tile_ok || fp.0.is_some()) {
            let f = fp.0.unwrap_or([tile.x, tile.y]);
            let path = if fp.0.is_some() {
                fp.1.clone()
            } else {
                res.1.clone()
            };
            let mut pixels = 1u64;
            // Counted in f64 too: a tiny resolution gives more pixels than a u64 holds.
            let mut pixels_f = 1.0f64;
            for (axis, (lo, hi)) in [("x", (f[0][0], f[0][1])), ("y", (f[1][0], f[1][1]))] {
                let cells = (hi - lo) / resolution;
                let r = cells.round();
                if r < 1.0 || (cells - r).abs() > 1e-6 * r.max(1.0) {
                    self.err(
                        &path,
                        format!(
                            "the footprint's {axis} range {lo}..{hi} is not a whole number of \
                             {resolution} m pixels"
                        ),
                    );
                    ok = false;
                } else {
                    pixels = pixels.saturating_mul(r as u64);
                    pixels_f *= r;
                }
            }
            if ok && pixels > MAX_VIEW_PIXELS {
                let n = if pixels_f < 1e15 {
                    format!("{pixels}")
                } else {
                    format!("{pixels_f:e}")
                };
                self.err(
                    &res.1,
                    format!("{n} pixels per image exceeds the limit of {MAX_VIEW_PIXELS}"),
                );
                ok = false;
            }
        }
        let views = if let Some(o) = &s.orthographic {
            ok &= self.within(
                &format!("{key}.orthographic.zenith"),
                o.zenith,
                0.0,
                90.0,
                true,
            );
            let akey = format!("{key}.orthographic.azimuth");
            ok &= self.finite(&akey, o.azimuth)
                && self.in_range(&akey, o.azimuth, sylva_scene::range::ANGLE_DEG);
            vec![View {
                label: String::new(),
                zenith_deg: o.zenith,
                azimuth_deg: o.azimuth.rem_euclid(360.0),
                signed_zenith_deg: None,
            }]
        } else if let Some(z) = &s.zenith_sweep {
            let (views, zok) = self.zenith_sweep(key, z);
            ok &= zok;
            views
        } else {
            let p = s.principal_plane.as_ref().expect("one of the three");
            let zkey = format!("{key}.principal_plane.zeniths");
            match self.principal_plane_views(&zkey, p.zeniths, sun) {
                Some(v) => v,
                None => {
                    ok = false;
                    Vec::new()
                }
            }
        };
        ok.then_some((
            SensorKind::Orthographic {
                resolution_m: resolution,
                footprint: fp.0,
                z_ref: zr.0,
            },
            views,
        ))
    }
}

/// File labels of a sweep's signed zeniths: `vz+30`, `vz-05`, or with as many decimals as it
/// takes to tell them apart (`vz+02.5`).
pub fn sweep_labels(zeniths: &[f64]) -> Vec<String> {
    let integral = zeniths.iter().all(|z| (z - z.round()).abs() < 1e-9);
    if integral {
        return zeniths
            .iter()
            .map(|z| format!("vz{:+03}", z.round() as i64))
            .collect();
    }
    for decimals in 1..=4 {
        let labels: Vec<String> = zeniths
            .iter()
            .map(|z| format!("vz{:+0w$.d$}", z, w = 4 + decimals, d = decimals))
            .collect();
        let unique: BTreeSet<&String> = labels.iter().collect();
        if unique.len() == labels.len() {
            return labels;
        }
    }
    zeniths.iter().map(|z| format!("vz{z:+}")).collect()
}

/// Wraps a point into the tile [x0, x1) × [y0, y1).
pub(crate) fn wrap_xy(xy: [f64; 2], tile: &Tile) -> [f64; 2] {
    let w = |v: f64, lo: f64, hi: f64| lo + (v - lo).rem_euclid(hi - lo);
    [
        w(xy[0], tile.x[0], tile.x[1]),
        w(xy[1], tile.y[0], tile.y[1]),
    ]
}

impl Experiment {
    /// The render spec: bands, sun, sensors (a principal-plane sweep is one view per signed
    /// zenith, labelled `vz+30`), depth settings and seed; `spp_override` replaces every
    /// sensor's `spp`.
    pub fn render_spec(&self, spp_override: Option<u32>) -> RenderSpec {
        let mut sensors = self.sensors.clone();
        if let Some(n) = spp_override {
            for s in &mut sensors {
                s.spp = n;
                // With a target, `--spp` sets the first round; the cap is at least that.
                if let Some(t) = &mut s.stderr_target {
                    t.max_spp = t.max_spp.max(n);
                }
            }
        }
        RenderSpec {
            bands: self.bands.clone(),
            sun: self.sun,
            sensors,
            min_depth: self.min_depth,
            max_depth: self.max_depth,
            seed: self.seed,
        }
    }

    /// The line and column of key `path` in the experiment file (or of its nearest ancestor).
    pub fn locate(&self, path: &str) -> (usize, usize) {
        self.spans.locate(path)
    }

    /// Resolves the render spec against the built `scene` ([`sylva_render::Pass::new`]) and
    /// reports a problem that only the scene shows — a camera below a DEM ground, say — as a
    /// diagnostic at the sensor's line (`sensors.NAME.KIND.position` for a camera's height).
    ///
    /// # Errors
    /// [`Error::Invalid`] with that diagnostic; [`Error::Render`] for a spec error that names no
    /// sensor.
    pub fn check_render(
        &self,
        scene: &sylva_scene::Scene,
        spp_override: Option<u32>,
    ) -> Result<()> {
        let spec = self.render_spec(spp_override);
        match sylva_render::Pass::new(scene, &spec) {
            Ok(_) => Ok(()),
            Err(sylva_render::Error::Spec(message)) => {
                let named = self.sensors.iter().find_map(|s| {
                    let prefix = format!("sensor `{}`: ", s.name);
                    message
                        .strip_prefix(&prefix)
                        .map(|rest| (s, rest.to_string()))
                });
                let Some((sensor, rest)) = named else {
                    return Err(Error::Render(sylva_render::Error::Spec(message)));
                };
                let key = format!("sensors.{}", sensor.name);
                let kind = match sensor.kind {
                    SensorKind::Orthographic { .. } => None,
                    SensorKind::Perspective { .. } => Some("perspective"),
                    SensorKind::Fisheye { .. } => Some("fisheye"),
                    SensorKind::Brf { .. } => Some("brf"),
                };
                let mut path = match kind {
                    Some(k) if self.spans.contains(&format!("{key}.{k}")) => format!("{key}.{k}"),
                    _ => key.clone(),
                };
                if rest.contains("below the ground") || rest.contains("the camera position") {
                    let p = format!("{path}.position");
                    if self.spans.contains(&p) {
                        path = p;
                    }
                }
                let (line, column) = self.spans.locate(&path);
                Err(Error::Invalid(Diagnostics(vec![Diagnostic {
                    file: self.file.clone(),
                    line,
                    column,
                    path,
                    message: rest,
                }])))
            }
            Err(e) => Err(Error::Render(e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_labels_are_signed_and_padded() {
        assert_eq!(
            sweep_labels(&[-30.0, -5.0, 0.0, 5.0, 30.0]),
            ["vz-30", "vz-05", "vz+00", "vz+05", "vz+30"]
        );
        assert_eq!(
            sweep_labels(&[-2.5, 0.0, 2.5]),
            ["vz-02.5", "vz+00.0", "vz+02.5"]
        );
    }

    #[test]
    fn wrap_moves_points_into_the_tile() {
        let t = Tile {
            x: [-50.0, 50.0],
            y: [0.0, 10.0],
            boundary: Boundary::Periodic,
        };
        assert_eq!(wrap_xy([60.0, -1.0], &t), [-40.0, 9.0]);
        assert_eq!(wrap_xy([0.0, 5.0], &t), [0.0, 5.0]);
    }

    #[test]
    fn derived_seeds_differ_by_stream_and_name() {
        let a = derive_seed(1, "leaf_cloud", "a");
        assert_ne!(a, derive_seed(1, "placement", "a"));
        assert_ne!(a, derive_seed(1, "leaf_cloud", "b"));
        assert_ne!(a, derive_seed(2, "leaf_cloud", "a"));
        assert_eq!(a, derive_seed(1, "leaf_cloud", "a"));
    }
}
