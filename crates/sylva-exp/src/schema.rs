//! The experiment file, version 1, as written by hand: one struct per YAML key.
//!
//! The doc comment of each struct and field is the user reference for its key (docs/EXPERIMENTS.md
//! quotes them). Angles are in degrees, lengths in metres, temperatures in kelvin, wavelengths in
//! micrometres. Relative paths are relative to the experiment file. Unknown keys are errors, with
//! the closest known key suggested. These structs hold the file as written; [`crate::load`]
//! checks them and resolves them into an [`crate::Experiment`].

use crate::exr_file::ExrCompression;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;
use std::path::PathBuf;

pub use sylva_scene::Boundary;

/// A YAML mapping from names to values that keeps the file's order (bands, materials and sensors
/// are rendered and written in the order the file gives them). A repeated name is an error
/// (reported by validation with both lines).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedMap<T>(pub Vec<(String, T)>);

impl<T> Default for NamedMap<T> {
    fn default() -> Self {
        NamedMap(Vec::new())
    }
}

impl<T> NamedMap<T> {
    /// The value named `name`.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
    /// Entries in file order.
    pub fn iter(&self) -> impl Iterator<Item = (&String, &T)> {
        self.0.iter().map(|(n, v)| (n, v))
    }
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.0.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for NamedMap<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = NamedMap<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping from names to entries")
            }
            fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
                Ok(NamedMap(Vec::new()))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(String, T)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    let value = map.next_value::<T>()?;
                    // A repeated name keeps its first entry; the validator reports it with
                    // its line (from the span index).
                    if !out.iter().any(|(n, _)| *n == key) {
                        out.push((key, value));
                    }
                }
                Ok(NamedMap(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

impl<T: JsonSchema> JsonSchema for NamedMap<T> {
    fn schema_name() -> Cow<'static, str> {
        format!("NamedMap_{}", T::schema_name()).into()
    }
    /// A mapping (or nothing) whose every value is a `T`.
    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "type": ["object", "null"],
            "additionalProperties": g.subschema_for::<T>(),
        })
    }
}

/// The JSON Schema (draft 7) of the experiment file, derived from the types of this module (their
/// doc comments become the descriptions an editor shows). `sylva schema` prints it; an editor
/// with the YAML language server completes and checks keys with it (docs/EXPERIMENTS.md). It
/// checks the form of the file (keys, types, enumerations); the value checks of [`crate::load`]
/// (ranges, names, files) remain the reference. The `sweep` block is not described (any value).
pub fn json_schema() -> serde_json::Value {
    let generator = schemars::generate::SchemaSettings::draft07().into_generator();
    let mut schema = generator.into_root_schema_for::<ExperimentFile>();
    schema.insert("title".into(), "Sylva experiment file".into());
    schema.to_value()
}

/// Makes `alias` (a `#[serde(alias)]` of `key`, which schemars does not describe) a property of
/// the object `schema` like `key`; a required `key` becomes "exactly one of the two".
fn accept_alias(schema: &mut Schema, alias: &str, key: &str) {
    let obj = schema.ensure_object();
    let props = obj
        .get_mut("properties")
        .and_then(serde_json::Value::as_object_mut);
    let Some(props) = props else { return };
    let mut property = props[key].clone();
    if let Some(p) = property.as_object_mut() {
        p.insert(
            "description".into(),
            format!("Another name for `{key}`.").into(),
        );
    }
    props.insert(alias.into(), property);
    let required = obj
        .get_mut("required")
        .and_then(serde_json::Value::as_array_mut);
    if let Some(required) = required.filter(|r| r.iter().any(|k| k == key)) {
        required.retain(|k| k != key);
        let one = serde_json::json!({"oneOf": [{"required": [key]}, {"required": [alias]}]});
        match obj
            .get_mut("allOf")
            .and_then(serde_json::Value::as_array_mut)
        {
            Some(all) => all.push(one),
            None => {
                obj.insert("allOf".into(), serde_json::json!([one]));
            }
        }
    }
}

/// The whole experiment file.
///
/// Required keys: `scene`, `materials`, `bands`, `illumination`, `sensors`. Optional: `name`,
/// `seed`, `render`, `output`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct ExperimentFile {
    /// Name of the experiment, written to `run.json`. Default: the file name without extension.
    pub name: Option<String>,
    /// Seed of every random choice (leaf positions and angles, random placement, the samples of
    /// every pixel): the same file and seed give the same scene and images bit for bit.
    /// Default 0.
    #[serde(default)]
    pub seed: u64,
    /// The coordinate reference system of the experiment's world coordinates (extent, DEM,
    /// tree lists, placements, cameras): an EPSG code such as `EPSG:32650` or a WKT
    /// definition. Optional; when given, a georeferenced DEM must be in the same CRS and the
    /// map outputs carry it. Sylva does not reproject.
    pub crs: Option<String>,
    /// The geometry: tile, boundary, ground and objects.
    pub scene: SceneDef,
    /// Materials by name: optics per band and, for thermal bands, temperatures.
    pub materials: NamedMap<MaterialDef>,
    /// Spectral bands by name (any number: more than 8 are rendered in passes of 8 over the same
    /// scene, sylva_render::render_bands). Band names are used in
    /// `optics`, EXR channel names and `summary.csv`; letters, digits, `_` and `-` only. A
    /// sensor block (`sensor: NAME` or `srf: FILE.csv`, `only`, `direct_fraction` or `thermal`) adds a
    /// sensor's bands (docs/EXPERIMENTS.md, "Spectra").
    pub bands: crate::spectral::BandsDef,
    /// The sun.
    pub illumination: IlluminationDef,
    /// Sensors by name; the name is the stem of its output files (letters, digits, `_`, `-`).
    pub sensors: NamedMap<SensorDef>,
    /// Path-depth settings. Default: `{min_depth: 3, max_depth: 256}`.
    #[serde(default)]
    pub render: RenderDef,
    /// Output folder, relative to the experiment file, or `{dir: PATH, geotiff: BOOL,
    /// exr_compression: NAME, quicklooks: BOOL}`; the CLI's `--output` overrides the folder.
    /// Default: `out/NAME` beside the experiment file, with GeoTIFFs, ZIPS-compressed EXRs and
    /// quick looks.
    pub output: Option<OutputDef>,
    /// A parameter sweep (docs/SWEEPS.md): read by `sylva sweep`, which renders the experiment at
    /// every point; a plain `run` refuses a file with this block rather than ignore it.
    #[schemars(with = "Option<serde_json::Value>")]
    pub sweep: Option<serde_yaml_ng::Value>,
    /// Resource budgets (docs/EXPERIMENTS.md, "limits"): raise a limit that a large scene
    /// reaches. Default: every limit at its default (`crate::limits`).
    pub limits: Option<crate::limits::LimitsDef>,
}

/// `scene`: the tile, its boundary, the ground and the objects on it.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct SceneDef {
    /// `[[x0, x1], [y0, y1]]`: the tile's x range and y range (m), x0 < x1, y0 < y1. Sensors
    /// image the tile unless they give a footprint.
    pub extent: [[f64; 2]; 2],
    /// `periodic` (default): the tile repeats without end in x and y (PHYSICS.md, "Boundary
    /// condition"); `open`: nothing repeats and rays leaving the tile sideways escape.
    #[serde(default)]
    pub boundary: Boundary,
    /// What lies outside an open tile, as a sensor's primary ray sees it: `nodata` (default; a
    /// pixel whose ray meets no surface is NaN) or `black` (it counts radiance 0, RAMI's "missed
    /// rays are dark"). Only with `boundary: open`.
    #[serde(default)]
    pub surround: SurroundDef,
    /// The ground. Without it, sensors that see through the objects see the sky and those pixels
    /// are no-data.
    pub ground: Option<GroundDef>,
    /// Objects placed on the ground. Default: none.
    #[serde(default)]
    pub objects: Vec<ObjectDef>,
    /// Whether every row of a tree list that objects read with `species:` filters must be
    /// claimed by one of them (an unclaimed species is then an error naming it and its line).
    /// `false` skips unclaimed rows. Default true.
    #[serde(default = "default_true")]
    pub species_required: bool,
}

/// `scene.surround`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SurroundDef {
    /// Nothing: missed primary rays give no-data pixels.
    #[default]
    Nodata,
    /// A black surround: missed primary rays count radiance 0.
    Black,
}

fn default_true() -> bool {
    true
}

/// `scene.ground`: a flat plane at z = 0 covering the tile, or terrain from a DEM.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct GroundDef {
    /// Material of the ground (a name from `materials`). Required.
    pub material: Option<String>,
    /// Terrain from a DEM file instead of the flat plane: an ESRI ASCII grid (`.asc`), a GeoTIFF
    /// (`.tif`, `.tiff`) or points (`.xyz`, `.csv`, `.txt`, `.pts`: x y z per line), triangulated.
    /// It must cover the tile; objects without a z sit on it. Under `periodic` it must not reach
    /// beyond the tile and its opposite edges must match (within 0.05 m), or the seams would show.
    pub dem: Option<PathBuf>,
}

/// One item of `scene.objects`: a named geometry and where it goes.
///
/// Exactly one geometry key: `leaf_cloud`, `model` (OBJ/glTF file), `tree` (procedural tree),
/// `corn` (calibrated maize plants) or `lsystem` (a grammar file). The geometry is built once
/// (or `variants` times) and instanced at every placement.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct ObjectDef {
    /// Name of the object (unique; used in statistics, the scene file and error messages, and to
    /// derive the object's random streams from the experiment seed).
    pub name: String,
    /// A crown volume filled with small flat leaves.
    pub leaf_cloud: Option<LeafCloudDef>,
    /// A mesh from an OBJ or glTF/glb file, its names mapped to Sylva materials.
    pub model: Option<ModelDef>,
    /// A procedural tree: a trunk under a crown of leaves with a given LAI.
    pub tree: Option<TreeDef>,
    /// Maize plants calibrated to a height, a mean leaf inclination and a leaf area or LAI.
    pub corn: Option<CornDef>,
    /// A plant from an L-system grammar file.
    pub lsystem: Option<LsystemDef>,
    /// Where the object goes: `random`, `at`, `file` or `rows`.
    pub placement: PlacementDef,
}

/// `model`: `{obj: FILE, materials: {NAME: material}, by: material|group, y_up: bool}` or
/// `{gltf: FILE, materials: {...}, by: ..., y_up: bool}`.
///
/// The model's origin is placed at each placement (so it should be the foot of the trunk); its
/// own units are metres. Every name of the file that `by` selects must be mapped.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct ModelDef {
    /// A Wavefront OBJ file (with its `.mtl` library when `by: material`).
    pub obj: Option<PathBuf>,
    /// A glTF file (`.gltf` or `.glb`); node transforms are applied.
    pub gltf: Option<PathBuf>,
    /// File name → Sylva material (a name from `materials`).
    pub materials: NamedMap<String>,
    /// Which names are mapped: `material` (default; OBJ `usemtl` / glTF material names) or
    /// `group` (OBJ `o`/`g` names / glTF mesh names).
    #[serde(default)]
    pub by: ModelNames,
    /// Whether the file's up axis is +y (turned into Sylva's +z: (x, y, z) ← (x, −z, y)).
    /// Default: true for glTF (its convention), false for OBJ.
    pub y_up: Option<bool>,
}

/// `model.by`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelNames {
    /// OBJ `usemtl` names, glTF material names.
    #[default]
    Material,
    /// OBJ object/group names, glTF mesh names.
    Group,
}

/// How the `variants` of a generated plant are spread over the placements.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum AssignDef {
    /// Placement i gets variant i mod K (default).
    #[default]
    RoundRobin,
    /// Each placement gets a variant drawn uniformly (seeded).
    Random,
}

/// `tree`: a procedural tree, a trunk (an opaque prism) under a crown of small flat leaves.
///
/// The crown spans `crown_base` to `height` and is `crown_diameter` wide; its leaves are
/// uniform in the crown volume with the given LAI (leaf area over the crown's largest
/// horizontal cross-section).
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct TreeDef {
    /// Tree top above its base (m, > 0).
    pub height: f64,
    /// Height of the crown's bottom (m, 0 ≤ crown_base < height); the trunk runs up to it.
    pub crown_base: f64,
    /// Crown width (m, > 0).
    pub crown_diameter: f64,
    /// Crown form: `ellipsoid` (default), `cone` (apex up) or `cylinder`.
    #[serde(default)]
    pub crown: CrownFormDef,
    /// Crown LAI: one-sided leaf area over the crown's largest horizontal cross-section (> 0).
    pub lai: f64,
    /// Leaf shape, size and angle distribution, as in `leaf_cloud`.
    pub leaf: LeafDef,
    /// Trunk diameter (m, ≥ 0). Default 0: no trunk.
    #[serde(default)]
    pub trunk_diameter: f64,
    /// `{leaf: MATERIAL, trunk: MATERIAL}`; `trunk` is needed when there is a trunk.
    pub materials: TreeMaterialsDef,
    /// Number of differently seeded trees (1 to 1000). Default 1.
    pub variants: Option<u64>,
    /// How variants are spread over the placements. Default `round_robin`.
    #[serde(default)]
    pub assign: AssignDef,
}

/// `tree.crown`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CrownFormDef {
    /// An ellipsoid of revolution.
    #[default]
    Ellipsoid,
    /// A cone, apex up.
    Cone,
    /// A vertical cylinder.
    Cylinder,
}

/// `tree.materials`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct TreeMaterialsDef {
    /// Material of the leaves.
    pub leaf: String,
    /// Material of the trunk (needed when `trunk_diameter` > 0).
    pub trunk: Option<String>,
}

/// `materials` of `corn` and `lsystem`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct PlantMaterialsDef {
    /// Material of the stem.
    pub stem: String,
    /// Material of the leaf blades.
    pub leaf: String,
}

/// `corn`: maize plants from the bundled `lsystems/corn.lsys`, calibrated so that the plant's
/// top is at `height`, its area-weighted mean leaf inclination is `mean_inclination`, and its
/// one-sided leaf area is `leaf_area` or gives `target_lai`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct CornDef {
    /// Plant height (m, > 0).
    pub height: f64,
    /// Number of leaves (1 to 100). Default 12.
    pub leaves: Option<u32>,
    /// Blade length of the longest leaf (m). Default 0.8.
    pub leaf_length: Option<f64>,
    /// Largest width of the longest leaf (m); scaled to meet the leaf area. Default 0.085.
    pub leaf_width: Option<f64>,
    /// Area-weighted mean leaf inclination (degrees from horizontal, 0 < θ < 90).
    pub mean_inclination: f64,
    /// `{value: LAI, row_width: m, plant_spacing: m}`: the leaf area per plant is
    /// LAI × row_width × plant_spacing; row_width and plant_spacing default to those of a
    /// `rows` placement. A bare number is `{value: N}`.
    pub target_lai: Option<TargetLaiDef>,
    /// One-sided leaf area per plant (m²), instead of `target_lai`.
    pub leaf_area: Option<f64>,
    /// Bending of each blade from base to tip (degrees, ≥ 0). Default 50.
    pub curvature: Option<f64>,
    /// Divergence angle between successive leaves (degrees). Default 180 (alternate).
    pub phyllotaxy: Option<f64>,
    /// Stem diameter (m, ≥ 0). Default 0.02.
    pub stem_diameter: Option<f64>,
    /// Random deviation of each leaf's azimuth (± degrees), per variant. Default 10.
    pub azimuth_jitter: Option<f64>,
    /// Random relative deviation of each blade's size (±, < 1), per variant. Default 0.05.
    pub size_jitter: Option<f64>,
    /// Number of differently seeded plants (1 to 1000), each calibrated. Default 1.
    pub variants: Option<u64>,
    /// How variants are spread over the placements. Default `round_robin`.
    #[serde(default)]
    pub assign: AssignDef,
    /// `{stem: MATERIAL, leaf: MATERIAL}`.
    pub materials: PlantMaterialsDef,
}

/// `output`: a folder, or `{dir: PATH, geotiff: BOOL, exr_compression: NAME, quicklooks: BOOL}`.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputDef {
    /// The folder; `None` in the map form without `dir` (the default folder).
    pub dir: Option<PathBuf>,
    /// Whether orthographic views are also written as GeoTIFF. Default true.
    pub geotiff: bool,
    /// How the EXR files are compressed. Default `zips`.
    pub exr_compression: ExrCompression,
    /// Whether the quick-look PNGs are written. Default true.
    pub quicklooks: bool,
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct OutputRepr {
    /// The folder, relative to the experiment file. Default: `out/NAME` beside it.
    dir: Option<PathBuf>,
    /// Whether orthographic views are also written as GeoTIFF. Default true.
    #[serde(default = "yes")]
    geotiff: bool,
    /// How the EXR files are compressed, losslessly: `none`, `rle`, `zips` (Deflate per line,
    /// the default), `zip` (Deflate per 16 lines) or `piz` (OpenEXR's names).
    #[serde(default)]
    exr_compression: ExrCompression,
    /// Whether the quick-look PNGs are written. Default true.
    #[serde(default = "yes")]
    quicklooks: bool,
}

const OUTPUT_FORMS: &str =
    "an output folder or {dir: PATH, geotiff: BOOL, exr_compression: NAME, quicklooks: BOOL}";

impl JsonSchema for OutputDef {
    fn schema_name() -> Cow<'static, str> {
        "OutputDef".into()
    }
    /// A folder, or `{dir: PATH, geotiff: BOOL, exr_compression: NAME, quicklooks: BOOL}`.
    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": OUTPUT_FORMS,
            "anyOf": [{"type": "string"}, g.subschema_for::<OutputRepr>()],
        })
    }
}

fn yes() -> bool {
    true
}

impl<'de> Deserialize<'de> for OutputDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = OutputDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(OUTPUT_FORMS)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                Ok(OutputDef {
                    dir: Some(PathBuf::from(v)),
                    geotiff: true,
                    exr_compression: ExrCompression::default(),
                    quicklooks: true,
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                let r = OutputRepr::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(OutputDef {
                    dir: r.dir,
                    geotiff: r.geotiff,
                    exr_compression: r.exr_compression,
                    quicklooks: r.quicklooks,
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// A key written either as a bare number or as a map (`Map`, with its own unknown-key checks).
trait NumberOrMap: Sized {
    /// The map form.
    type Map: for<'de> Deserialize<'de>;
    /// Both forms, for the error of a value that is neither.
    const EXPECTING: &'static str;
    /// The value of the bare-number form.
    fn from_number(v: f64) -> Self;
    /// The value of the map form.
    fn from_map(m: Self::Map) -> Self;
}

/// The JSON Schema of a [`NumberOrMap`] key: a number or the map form.
fn number_or_map_schema<T: NumberOrMap>(g: &mut SchemaGenerator) -> Schema
where
    T::Map: JsonSchema,
{
    json_schema!({
        "description": T::EXPECTING,
        "anyOf": [{"type": "number"}, g.subschema_for::<T::Map>()],
    })
}

/// Implements `JsonSchema` for a [`NumberOrMap`] type.
macro_rules! number_or_map_json_schema {
    ($t:ty) => {
        impl JsonSchema for $t {
            fn schema_name() -> Cow<'static, str> {
                stringify!($t).into()
            }
            fn json_schema(g: &mut SchemaGenerator) -> Schema {
                number_or_map_schema::<$t>(g)
            }
        }
    };
}

/// Deserializes a [`NumberOrMap`] key: integers count as numbers.
fn number_or_map<'de, D: Deserializer<'de>, T: NumberOrMap>(d: D) -> Result<T, D::Error> {
    struct V<T>(std::marker::PhantomData<T>);
    impl<'de, T: NumberOrMap> Visitor<'de> for V<T> {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(T::EXPECTING)
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
            Ok(T::from_number(v))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
            self.visit_f64(v as f64)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
            self.visit_f64(v as f64)
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            T::Map::deserialize(de::value::MapAccessDeserializer::new(map)).map(T::from_map)
        }
    }
    d.deserialize_any(V(std::marker::PhantomData))
}

/// `corn.target_lai`: `{value, row_width, plant_spacing}` or a bare number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetLaiDef {
    /// The LAI (> 0).
    pub value: f64,
    /// Distance between rows (m); default: the `rows` placement's.
    pub row_width: Option<f64>,
    /// Distance between plants in a row (m); default: the `rows` placement's.
    pub plant_spacing: Option<f64>,
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct TargetLaiRepr {
    value: f64,
    row_width: Option<f64>,
    plant_spacing: Option<f64>,
}

impl NumberOrMap for TargetLaiDef {
    type Map = TargetLaiRepr;
    const EXPECTING: &'static str = "an LAI or {value, row_width, plant_spacing}";
    fn from_number(value: f64) -> Self {
        TargetLaiDef {
            value,
            row_width: None,
            plant_spacing: None,
        }
    }
    fn from_map(r: TargetLaiRepr) -> Self {
        TargetLaiDef {
            value: r.value,
            row_width: r.row_width,
            plant_spacing: r.plant_spacing,
        }
    }
}

impl<'de> Deserialize<'de> for TargetLaiDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        number_or_map(d)
    }
}
number_or_map_json_schema!(TargetLaiDef);

/// `lsystem`: a plant drawn by the turtle from a grammar file (syntax: `lsystems/README.md`).
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct LsystemDef {
    /// The grammar file.
    pub grammar: PathBuf,
    /// Values for the grammar's `param`s, by name (each must be declared).
    #[serde(default)]
    pub params: NamedMap<f64>,
    /// Length of `F`/`f` without an argument (m, > 0). Default 1.
    pub step: Option<f64>,
    /// Angle of the turn symbols without an argument (degrees). Default 90.
    pub angle: Option<f64>,
    /// Initial stem diameter (m, ≥ 0) until the grammar's `!(w)`. Default 0.
    pub width: Option<f64>,
    /// `{stem: MATERIAL, leaf: MATERIAL}`.
    pub materials: PlantMaterialsDef,
    /// Number of differently seeded expansions (1 to 1000). Default 1.
    pub variants: Option<u64>,
    /// How variants are spread over the placements. Default `round_robin`.
    #[serde(default)]
    pub assign: AssignDef,
}

/// `leaf_cloud`: leaves filling a crown volume, or explicit leaves from a file.
///
/// Give exactly one of `lai`, `count` or `file`. With `lai` or `count`, `shape` and `leaf` are
/// required; with `file` they are not used (the file gives every leaf).
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct LeafCloudDef {
    /// The crown volume, centred at `offset`: `{box: {size: [x, y, z]}}`, `{sphere: {radius}}`,
    /// `{ellipsoid: {radii: [a, b, c]}}`, `{cylinder: {radius, height}}` or
    /// `{cone: {radius, height}}` (apex up).
    pub shape: Option<ShapeDef>,
    /// `[x, y, z]`: the crown centre relative to the object origin, which sits on the ground at
    /// the placement (m). Default `[0, 0, 0]`.
    #[serde(default)]
    pub offset: [f64; 3],
    /// Leaf shape, size and angle distribution.
    pub leaf: Option<LeafDef>,
    /// Leaf area index of the crown: one-sided leaf area divided by the crown's largest horizontal
    /// cross-section (m²/m², > 0).
    pub lai: Option<f64>,
    /// Number of leaves (≥ 1), instead of `lai`.
    pub count: Option<u64>,
    /// Explicit disc leaves, one per line `radius xc yc zc nx ny nz` relative to the crown centre
    /// (plain or gzip when the name ends in `.gz`), instead of `lai` or `count`.
    pub file: Option<PathBuf>,
    /// Material of every leaf (a name from `materials`).
    pub material: String,
}

/// `shape`: the crown volume (m), centred on its own origin; a mapping with exactly one key.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(try_from = "ShapeRepr")]
pub enum ShapeDef {
    /// `{box: {size: [x, y, z]}}`: an axis-aligned box of these full edge lengths.
    Box {
        /// Full edge lengths x, y, z (m, > 0).
        size: [f64; 3],
    },
    /// `{sphere: {radius: r}}`.
    Sphere {
        /// Radius (m, > 0).
        radius: f64,
    },
    /// `{ellipsoid: {radii: [a, b, c]}}`: an axis-aligned ellipsoid of these semi-axes.
    Ellipsoid {
        /// Semi-axes x, y, z (m, > 0).
        radii: [f64; 3],
    },
    /// `{cylinder: {radius: r, height: h}}`: vertical, centred on its mid-height.
    Cylinder {
        /// Radius (m, > 0).
        radius: f64,
        /// Height (m, > 0).
        height: f64,
    },
    /// `{cone: {radius: r, height: h}}`: vertical, apex up, centred on its mid-height.
    Cone {
        /// Base radius (m, > 0).
        radius: f64,
        /// Height (m, > 0).
        height: f64,
    },
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct BoxRepr {
    size: [f64; 3],
}
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct SphereRepr {
    radius: f64,
}
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct EllipsoidRepr {
    radii: [f64; 3],
}
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct RadiusHeightRepr {
    radius: f64,
    height: f64,
}

/// The file form of [`ShapeDef`]: a mapping whose one key names the shape.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct ShapeRepr {
    #[serde(rename = "box")]
    box_: Option<BoxRepr>,
    sphere: Option<SphereRepr>,
    ellipsoid: Option<EllipsoidRepr>,
    cylinder: Option<RadiusHeightRepr>,
    cone: Option<RadiusHeightRepr>,
}

/// "give exactly one of ..." when the one-key mapping `field` has `n` keys. The leading
/// `@field: ` tells the loader which child of the reported path the message is about (serde
/// reports conversion errors at the parent).
fn one_of(field: &str, n: usize, keys: &str) -> String {
    format!("@{field}: give exactly one of {keys} ({n} given)")
}

impl TryFrom<ShapeRepr> for ShapeDef {
    type Error = String;
    fn try_from(r: ShapeRepr) -> Result<Self, String> {
        let n = r.box_.is_some() as usize
            + r.sphere.is_some() as usize
            + r.ellipsoid.is_some() as usize
            + r.cylinder.is_some() as usize
            + r.cone.is_some() as usize;
        if n != 1 {
            return Err(one_of(
                "shape",
                n,
                "`box`, `sphere`, `ellipsoid`, `cylinder` or `cone`",
            ));
        }
        Ok(if let Some(b) = r.box_ {
            ShapeDef::Box { size: b.size }
        } else if let Some(b) = r.sphere {
            ShapeDef::Sphere { radius: b.radius }
        } else if let Some(b) = r.ellipsoid {
            ShapeDef::Ellipsoid { radii: b.radii }
        } else if let Some(b) = r.cylinder {
            ShapeDef::Cylinder {
                radius: b.radius,
                height: b.height,
            }
        } else {
            let b = r.cone.expect("one shape is given");
            ShapeDef::Cone {
                radius: b.radius,
                height: b.height,
            }
        })
    }
}

/// `leaf`: `{shape: disc, radius: R}` or `{shape: square, size: S}`, plus `lad`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct LeafDef {
    /// `disc` or `square`.
    pub shape: LeafShapeKind,
    /// Disc radius (m, > 0); only with `shape: disc`.
    pub radius: Option<f64>,
    /// Square side (m, > 0); only with `shape: square`.
    pub size: Option<f64>,
    /// Leaf angle distribution. Default `spherical`.
    #[serde(default)]
    pub lad: LadDef,
}

/// `leaf.shape`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LeafShapeKind {
    /// A disc of `radius` (a triangle fan of the same area).
    Disc,
    /// A square of side `size` (two triangles).
    Square,
}

/// `lad`: the distribution of leaf normals.
///
/// `spherical` (uniform on the sphere, G = 0.5), `planophile`, `erectophile`, `uniform` (de Wit's
/// distributions), `horizontal`, `vertical`, or `{mean_inclination: DEG}` (Campbell's
/// ellipsoidal distribution with that mean leaf inclination, 0 < DEG < 90).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum LadDef {
    /// Normals uniform on the sphere.
    #[default]
    Spherical,
    /// de Wit planophile, g(θ) = (2/π)(1 + cos 2θ).
    Planophile,
    /// de Wit erectophile, g(θ) = (2/π)(1 − cos 2θ).
    Erectophile,
    /// de Wit uniform, g(θ) = 2/π.
    Uniform,
    /// All leaves horizontal.
    Horizontal,
    /// All leaves vertical.
    Vertical,
    /// Ellipsoidal distribution with this mean inclination (degrees).
    MeanInclination(f64),
}

const LAD_NAMES: &[&str] = &[
    "spherical",
    "planophile",
    "erectophile",
    "uniform",
    "horizontal",
    "vertical",
    "mean_inclination",
];

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct MeanInclinationRepr {
    mean_inclination: f64,
}

impl<'de> Deserialize<'de> for LadDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = LadDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a leaf angle distribution name or {mean_inclination: DEG}")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                Ok(match v {
                    "spherical" => LadDef::Spherical,
                    "planophile" => LadDef::Planophile,
                    "erectophile" => LadDef::Erectophile,
                    "uniform" => LadDef::Uniform,
                    "horizontal" => LadDef::Horizontal,
                    "vertical" => LadDef::Vertical,
                    _ => return Err(E::unknown_variant(v, LAD_NAMES)),
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                let r =
                    MeanInclinationRepr::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(LadDef::MeanInclination(r.mean_inclination))
            }
        }
        d.deserialize_any(V)
    }
}

impl JsonSchema for LadDef {
    fn schema_name() -> Cow<'static, str> {
        "LadDef".into()
    }
    /// One of the names, or `{mean_inclination: DEG}`.
    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        let names = &LAD_NAMES[..LAD_NAMES.len() - 1];
        json_schema!({
            "description": "a leaf angle distribution name or {mean_inclination: DEG}",
            "anyOf": [
                {"type": "string", "enum": names},
                g.subschema_for::<MeanInclinationRepr>(),
            ],
        })
    }
}

/// `placement`: where the object's origin goes; one of
/// `{random: {count: N, min_distance: D}}`, `{at: [[x, y, z], ...]}`, `{file: trees.csv}`
/// (with `format`, `corner`, `species` beside it) or `{rows: {...}}`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(try_from = "PlacementRepr")]
pub enum PlacementDef {
    /// `{random: {count: N, min_distance: D, random_rotation: bool}}`: N origins uniform in the
    /// tile (seeded), at least D metres apart (periodic distance under a periodic boundary), on
    /// the ground.
    Random {
        /// Number of objects (≥ 1).
        count: usize,
        /// Minimum distance between origins (m, ≥ 0). Default 0.
        min_distance: f64,
        /// Whether each object gets a uniform random rotation about z. Default false.
        random_rotation: bool,
    },
    /// `{at: [[x, y, z], ...]}`: explicit origins; `[x, y]` puts the origin on the ground.
    At(Vec<Vec<f64>>),
    /// `{file: trees.csv, format: csv|less|dart, corner: [x, y], species: NAME}`: a tree list.
    File {
        /// The file.
        path: PathBuf,
        /// Its format. Default `csv`.
        format: ListFormat,
        /// LESS/DART only: the scene corner its x and y are measured from. Default: the tile's
        /// lower-left corner.
        corner: Option<[f64; 2]>,
        /// Keep only rows of these species (`species: NAME` or a list). Default: every row.
        species: Option<Vec<String>>,
    },
    /// `{rows: {...}}`: crop rows.
    Rows(RowsDef),
}

/// `placement.format`: the tree-list format of `file`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ListFormat {
    /// A CSV with a header naming `x,y[,z][,rotation][,scale][,height][,crown_diameter]
    /// [,species]`.
    #[default]
    Csv,
    /// LESS `instances.txt`: `name x y z [rotation]` per line.
    Less,
    /// DART object field: `index x y [z sx sy sz rotations]` per line.
    Dart,
}

/// `rows`: plants on a lattice of parallel rows, clipped to a region, seeded jitter.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct RowsDef {
    /// Distance between rows (m, > 0).
    pub row_width: f64,
    /// Distance between plants in a row (m, > 0).
    pub plant_spacing: f64,
    /// Direction of the rows, degrees clockwise from north (0: rows run along y). Default 0.
    #[serde(default)]
    pub azimuth: f64,
    /// `{extent: [[x0, x1], [y0, y1]]}` or `{polygon: [[x, y], ...]}`. Default: the tile.
    pub region: Option<RegionDef>,
    /// `[x, y]`, one lattice point (a plant position). Default: half a spacing and half a row
    /// width inside the region's lower-left corner.
    pub origin: Option<[f64; 2]>,
    /// Uniform random offset of each plant along and across its row, up to ± this (m, ≥ 0).
    /// Default 0.
    #[serde(default)]
    pub jitter: f64,
    /// Whether each plant gets a uniform random rotation about z. Default false.
    #[serde(default)]
    pub random_rotation: bool,
}

/// `rows.region`: a mapping with exactly one key.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(try_from = "RegionRepr")]
pub enum RegionDef {
    /// `{extent: [[x0, x1], [y0, y1]]}`, half-open.
    Extent([[f64; 2]; 2]),
    /// `{polygon: [[x, y], ...]}`, a simple polygon (even–odd rule), at least 3 vertices.
    Polygon(Vec<[f64; 2]>),
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct RegionRepr {
    extent: Option<[[f64; 2]; 2]>,
    polygon: Option<Vec<[f64; 2]>>,
}

impl TryFrom<RegionRepr> for RegionDef {
    type Error = String;
    fn try_from(r: RegionRepr) -> Result<Self, String> {
        match (r.extent, r.polygon) {
            (Some(e), None) => Ok(RegionDef::Extent(e)),
            (None, Some(p)) => Ok(RegionDef::Polygon(p)),
            (e, p) => Err(one_of(
                "region",
                e.is_some() as usize + p.is_some() as usize,
                "`extent` or `polygon`",
            )),
        }
    }
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct RandomRepr {
    count: usize,
    #[serde(default)]
    min_distance: f64,
    #[serde(default)]
    random_rotation: bool,
}

/// One name or a list of names.
#[derive(Deserialize, JsonSchema)]
#[serde(untagged)]
enum Names {
    One(String),
    Many(Vec<String>),
}

/// The file form of [`PlacementDef`]: a mapping whose one key names the kind.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct PlacementRepr {
    random: Option<RandomRepr>,
    at: Option<Vec<Vec<f64>>>,
    file: Option<PathBuf>,
    rows: Option<RowsDef>,
    format: Option<ListFormat>,
    corner: Option<[f64; 2]>,
    species: Option<Names>,
}

impl TryFrom<PlacementRepr> for PlacementDef {
    type Error = String;
    fn try_from(r: PlacementRepr) -> Result<Self, String> {
        let n = r.random.is_some() as usize
            + r.at.is_some() as usize
            + r.file.is_some() as usize
            + r.rows.is_some() as usize;
        if n != 1 {
            return Err(one_of("placement", n, "`random`, `at`, `file` or `rows`"));
        }
        if r.file.is_none() {
            for (key, given) in [
                ("format", r.format.is_some()),
                ("corner", r.corner.is_some()),
                ("species", r.species.is_some()),
            ] {
                if given {
                    return Err(format!(
                        "@placement.{key}: `{key}` goes only with a `file` placement"
                    ));
                }
            }
        }
        Ok(if let Some(x) = r.random {
            PlacementDef::Random {
                count: x.count,
                min_distance: x.min_distance,
                random_rotation: x.random_rotation,
            }
        } else if let Some(a) = r.at {
            PlacementDef::At(a)
        } else if let Some(rows) = r.rows {
            PlacementDef::Rows(rows)
        } else {
            PlacementDef::File {
                path: r.file.expect("one kind is given"),
                format: r.format.unwrap_or_default(),
                corner: r.corner,
                species: r.species.map(|s| match s {
                    Names::One(n) => vec![n],
                    Names::Many(v) => v,
                }),
            }
        })
    }
}

/// One entry of `materials`.
///
/// `optics` gives, for every band the material is used in, `reflectance` ρ and `transmittance` τ
/// (default 0, opaque) with ρ, τ ≥ 0 and ρ + τ ≤ 1. In thermal bands the emissivity is
/// ε = 1 − ρ − τ (Kirchhoff); an opaque material may give `emissivity: ε` instead of
/// `reflectance`, and then ρ = 1 − ε, τ = 0. A material used with a thermal band needs
/// `temperature`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct MaterialDef {
    /// Optics by band name: `{BAND: {reflectance, transmittance}}` or `{BAND: {emissivity}}`;
    /// or for every band at once `reflectance`, `transmittance`, `emissivity` (a number or a
    /// spectrum) or `prospect` (docs/EXPERIMENTS.md, "Spectra").
    pub optics: crate::spectral::OpticsMapDef,
    /// `temperature: K` (sunlit and shaded alike) or `temperature: {sunlit: K, shaded: K}`; the
    /// sunlit one applies where the sun's shadow ray escapes (PHYSICS.md, "Thermal bands").
    pub temperature: Option<TemperatureDef>,
}

/// One band of a material's `optics`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct OpticsDef {
    /// Hemispherical reflectance ρ of either face, 0 ≤ ρ ≤ 1 (Lambertian, BRDF ρ/π).
    pub reflectance: Option<f64>,
    /// Hemispherical transmittance τ to the other face, 0 ≤ τ ≤ 1 − ρ. Default 0 (opaque).
    pub transmittance: Option<f64>,
    /// Emissivity ε of an opaque material, instead of `reflectance` (then ρ = 1 − ε, τ = 0).
    pub emissivity: Option<f64>,
}

/// `temperature`: one value for sunlit and shaded points, or both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TemperatureDef {
    /// Sunlit temperature (K, > 0).
    pub sunlit: f64,
    /// Shaded temperature (K, > 0).
    pub shaded: f64,
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
struct TemperaturePair {
    sunlit: f64,
    shaded: f64,
}

impl NumberOrMap for TemperatureDef {
    type Map = TemperaturePair;
    const EXPECTING: &'static str = "a temperature in kelvin or {sunlit: K, shaded: K}";
    fn from_number(v: f64) -> Self {
        TemperatureDef {
            sunlit: v,
            shaded: v,
        }
    }
    fn from_map(p: TemperaturePair) -> Self {
        TemperatureDef {
            sunlit: p.sunlit,
            shaded: p.shaded,
        }
    }
}

impl<'de> Deserialize<'de> for TemperatureDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        number_or_map(d)
    }
}
number_or_map_json_schema!(TemperatureDef);

/// One entry of `bands`: a reflective band `{range_um, direct_fraction}` (or `{srf,
/// direct_fraction}`) or a thermal band `{range_um, thermal: {sky_temperature}}` (or `{srf,
/// thermal}`).
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct BandDef {
    /// `[λ1, λ2]`, the band's wavelength range (µm, 0 < λ1 < λ2). A thermal band needs it or
    /// `srf` (the band-mean Planck radiance integrates over it); informative for reflective
    /// ones.
    pub range_um: Option<[f64; 2]>,
    /// Reflective bands: the sun's share f of the unit horizontal irradiance, 0 ≤ f ≤ 1; the sky
    /// gives 1 − f as isotropic radiance (PHYSICS.md, "Illumination"). Required.
    pub direct_fraction: Option<f64>,
    /// Makes the band thermal: emission by band-mean Planck radiance (weighted by `srf` where
    /// given), outputs in brightness temperature.
    pub thermal: Option<ThermalDef>,
    /// The band's spectral response, a CSV `wavelength_nm,response` (or `wavelength_um`),
    /// instead of `range_um` (which becomes the response's support).
    pub srf: Option<PathBuf>,
}

/// `thermal`: the sky of a thermal band, and reporting options.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct ThermalDef {
    /// Brightness temperature of the isotropic sky (K, > 0).
    pub sky_temperature: Option<f64>,
    /// Or the sky's band-mean radiance (W m⁻² sr⁻¹ µm⁻¹, > 0), instead of `sky_temperature`.
    pub sky_radiance: Option<f64>,
    /// Also report the band-centre brightness temperature the peer models use (Planck inverted
    /// at (λ1 + λ2)/2, or at the response-weighted centre of a tabulated response): EXR channel `BAND.bt_band_centre` and `summary.csv` rows of quantity
    /// `bt_band_centre`. Default false.
    #[serde(default)]
    pub band_centre: bool,
}

/// `illumination`.
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct IlluminationDef {
    /// The sun's direction.
    pub sun: SunDef,
    /// The solar spectral irradiance that weights reflective band averages of spectra
    /// (`{file: X.csv}` or inline, any scale). Default: ASTM G173-03 extraterrestrial.
    pub solar_spectrum: Option<crate::spectral::SpectrumDef>,
}

/// `illumination.sun`: `{zenith, azimuth}` in degrees.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct SunDef {
    /// Sun zenith angle, 0 ≤ θs < 90.
    pub zenith: f64,
    /// Sun azimuth, clockwise from north (0 north, 90 east). Default 0.
    #[serde(default)]
    pub azimuth: f64,
}

/// One entry of `sensors`: exactly one of `orthographic`, `principal_plane`, `zenith_sweep`,
/// `perspective`, `fisheye` or `brf`, and `spp` (a `brf` sensor may give `paths` instead).
///
/// `resolution`, `footprint` and `z_ref` (orthographic kinds only) may be given at this level or
/// inside the sensor's block (not both).
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct SensorDef {
    /// An orthographic image from one direction.
    pub orthographic: Option<OrthographicDef>,
    /// A sweep of orthographic images along the principal plane.
    pub principal_plane: Option<PrincipalPlaneDef>,
    /// A sweep of orthographic images at view zeniths along one view azimuth.
    pub zenith_sweep: Option<ZenithSweepDef>,
    /// A pinhole frame camera (airborne or UAV imager).
    pub perspective: Option<PerspectiveDef>,
    /// A hemispherical (equidistant) camera looking up or down.
    pub fisheye: Option<FisheyeDef>,
    /// Image-mean BRF of the tile in many directions at once, without images.
    pub brf: Option<BrfDef>,
    /// Ground size of a pixel (m, > 0); the footprint must be a whole number of pixels.
    pub resolution: Option<f64>,
    /// `[[x0, x1], [y0, y1]]`, the imaged area on the reference plane. Default: the tile.
    pub footprint: Option<[[f64; 2]; 2]>,
    /// Height of the reference plane (m). Default: the ground's mean height (0).
    pub z_ref: Option<f64>,
    /// Samples per pixel (≥ 1); with `stderr_target`, see there. A `brf` sensor: samples per
    /// start cell. The CLI's `--spp` overrides it for every sensor.
    pub spp: Option<u32>,
    /// `brf` sensors only, instead of `spp`: about this many samples in all, i.e.
    /// spp = ⌈paths / cells²⌉.
    pub paths: Option<u64>,
    /// Keep sampling in rounds until the image-mean (or every pixel's) standard error is below a
    /// target: `{brf: 0.002, bt: 0.1, per_pixel: false, max_spp: 1024}`, or a number (the BRF
    /// target, with `spp` as the cap).
    pub stderr_target: Option<StderrTargetDef>,
}

/// `perspective`: a pinhole frame camera, `{position, look | look_at, up?, fov, pixels}` or
/// `{target, distance, zenith, azimuth?, up?, fov, pixels}`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct PerspectiveDef {
    /// `[x, y, z]`: the centre of projection (m), above the ground.
    pub position: Option<[f64; 3]>,
    /// `[dx, dy, dz]`: the look direction (need not be unit). With `position`, give this or
    /// `look_at`.
    pub look: Option<[f64; 3]>,
    /// `[x, y, z]`: a point the optical axis goes through, instead of `look`.
    pub look_at: Option<[f64; 3]>,
    /// `[x, y, z]`: the point looked at, in the form without `position`.
    pub target: Option<[f64; 3]>,
    /// Distance from `target` to the camera (m, > 0).
    pub distance: Option<f64>,
    /// Zenith of the direction from `target` toward the camera, 0 ≤ θ < 180.
    pub zenith: Option<f64>,
    /// Azimuth of the direction from `target` toward the camera, clockwise from north. Default 0.
    pub azimuth: Option<f64>,
    /// `[x, y, z]`: the image's up direction (projected onto the image plane). Default `[0, 1,
    /// 0]` (north), so that a nadir image has north up like an orthographic one; it must not be
    /// parallel to the look direction.
    pub up: Option<[f64; 3]>,
    /// Horizontal full field of view (degrees), 0 < fov < 180.
    pub fov: f64,
    /// `[width, height]`: columns and rows (≥ 1 each).
    pub pixels: [u32; 2],
}

/// Which way a fisheye looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LookDirection {
    /// Toward the zenith (+z): hemispherical canopy photographs, gap fraction.
    Up,
    /// Toward the nadir (−z).
    Down,
}

/// `fisheye`: `{position, direction: up | down, fov?, pixels, rings?}`, the equidistant
/// projection.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
#[schemars(transform = fisheye_aliases)]
pub struct FisheyeDef {
    /// `[x, y, z]`: the centre of projection (m), above the ground.
    pub position: [f64; 3],
    /// `up` or `down` (also accepted as `looking`).
    #[serde(alias = "looking")]
    pub direction: LookDirection,
    /// Full field of view (degrees), 0 < fov ≤ 180. Default 180 (the hemisphere).
    #[serde(default = "default_fisheye_fov")]
    pub fov: f64,
    /// Side of the square image (pixels, ≥ 1); the image circle is inscribed in it (also
    /// accepted as `size`).
    #[serde(alias = "size")]
    pub pixels: u32,
    /// Rings of equal angular width for `SENSOR.gap.csv` (≥ 1). Default: one per 10° of zenith,
    /// ⌈fov / 20⌉ (9 for the hemisphere).
    pub rings: Option<u32>,
}

fn fisheye_aliases(schema: &mut Schema) {
    accept_alias(schema, "looking", "direction");
    accept_alias(schema, "size", "pixels");
}

fn default_fisheye_fov() -> f64 {
    180.0
}

/// `brf`: `{cells?, directions | principal_plane | hemisphere}`: the image-mean BRF of the whole
/// tile in every direction at once (periodic tiles only).
#[derive(Clone, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
#[schemars(transform = brf_aliases)]
pub struct BrfDef {
    /// Start cells per tile side (≥ 1); each cell gets `spp` samples.
    /// Default 128.
    pub cells: Option<u32>,
    /// `[[zenith, azimuth], ...]`: view directions (toward the sensor), 0 ≤ zenith < 90 (also
    /// accepted as `views`).
    #[serde(alias = "views")]
    pub directions: Option<Vec<[f64; 2]>>,
    /// `{zeniths: [start, stop, step]}`: signed zeniths along the solar principal plane, as the
    /// orthographic `principal_plane` sensor.
    pub principal_plane: Option<BrfPlaneDef>,
    /// A grid over the hemisphere.
    pub hemisphere: Option<HemisphereDef>,
}

fn brf_aliases(schema: &mut Schema) {
    accept_alias(schema, "views", "directions");
}

/// `brf.principal_plane`: `{zeniths: [start, stop, step]}`, signed view zeniths (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct BrfPlaneDef {
    /// `[start, stop, step]`: start ≤ stop, step > 0, every |zenith| < 90.
    pub zeniths: [f64; 3],
}

/// `brf.hemisphere`: `{step}` or `{zenith_step, azimuth_step, max_zenith?}`: zeniths 0,
/// zenith_step, ... up to max_zenith, each (but 0) at azimuths 0, azimuth_step, ... < 360.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct HemisphereDef {
    /// Both steps at once (degrees, > 0).
    pub step: Option<f64>,
    /// Zenith step (degrees, > 0).
    pub zenith_step: Option<f64>,
    /// Azimuth step (degrees, > 0).
    pub azimuth_step: Option<f64>,
    /// Largest zenith, < 90. Default: the largest multiple of the zenith step below 90.
    pub max_zenith: Option<f64>,
}

/// `stderr_target`: a number (the BRF target; `spp` is then the cap) or
/// `{brf?, bt?, per_pixel?, max_spp?}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StderrTargetDef {
    /// `stderr_target: 0.001`: the image-mean BRF standard error; `spp` is the most samples.
    Brf(f64),
    /// The full form.
    Full(StderrTargetFull),
}

/// The mapping form of `stderr_target`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct StderrTargetFull {
    /// Target standard error of BRF in reflective bands (> 0).
    pub brf: Option<f64>,
    /// Target standard error of brightness temperature in thermal bands (K, > 0).
    pub bt: Option<f64>,
    /// Every valid pixel's standard error, not only the image mean's. Default false.
    #[serde(default)]
    pub per_pixel: bool,
    /// Most samples per pixel (≥ spp). Default 64 × spp, at most 65536.
    pub max_spp: Option<u32>,
}

impl NumberOrMap for StderrTargetDef {
    type Map = StderrTargetFull;
    const EXPECTING: &'static str = "a BRF standard error or {brf, bt, per_pixel, max_spp}";
    fn from_number(v: f64) -> Self {
        StderrTargetDef::Brf(v)
    }
    fn from_map(t: StderrTargetFull) -> Self {
        StderrTargetDef::Full(t)
    }
}

impl<'de> Deserialize<'de> for StderrTargetDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        number_or_map(d)
    }
}
number_or_map_json_schema!(StderrTargetDef);

/// `orthographic`: `{zenith, azimuth, resolution, footprint?, z_ref?}`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct OrthographicDef {
    /// View zenith, 0 ≤ θv < 90. Default 0 (nadir).
    #[serde(default)]
    pub zenith: f64,
    /// View azimuth (direction toward the sensor), clockwise from north. Default 0.
    #[serde(default)]
    pub azimuth: f64,
    /// Ground size of a pixel (m, > 0).
    pub resolution: Option<f64>,
    /// `[[x0, x1], [y0, y1]]`, the imaged area. Default: the tile.
    pub footprint: Option<[[f64; 2]; 2]>,
    /// Height of the reference plane (m). Default: the ground's mean height.
    pub z_ref: Option<f64>,
}

/// `principal_plane`: `{zeniths: [start, stop, step]}`, signed view zeniths in degrees.
///
/// Positive zeniths lie on the sun's side (backscatter, the hotspot at +θs), negative ones on
/// the other; each view is an orthographic image with its own files `SENSOR_vz+30.exr`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct PrincipalPlaneDef {
    /// `[start, stop, step]`: start ≤ stop, step > 0, every |zenith| < 90; stop is included
    /// when it falls on the grid.
    pub zeniths: [f64; 3],
    /// Ground size of a pixel (m, > 0).
    pub resolution: Option<f64>,
    /// `[[x0, x1], [y0, y1]]`, the imaged area. Default: the tile.
    pub footprint: Option<[[f64; 2]; 2]>,
    /// Height of the reference plane (m). Default: the ground's mean height.
    pub z_ref: Option<f64>,
}

/// `zenith_sweep`: `{zeniths: [start, stop, step], azimuth: A}`, view zeniths in degrees along
/// one view azimuth (e.g. a field goniometer's arc, or a multi-angle series at a fixed azimuth).
///
/// Each view is an orthographic image with its own files `SENSOR_vz+30.exr`; thermal bands get
/// directional-anisotropy rows like a principal-plane sweep.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct ZenithSweepDef {
    /// `[start, stop, step]`: 0 ≤ start ≤ stop < 90, step > 0; stop is included when it falls on
    /// the grid.
    pub zeniths: [f64; 3],
    /// View azimuth (direction toward the sensor), clockwise from north. Default 0.
    #[serde(default)]
    pub azimuth: f64,
    /// Ground size of a pixel (m, > 0).
    pub resolution: Option<f64>,
    /// `[[x0, x1], [y0, y1]]`, the imaged area. Default: the tile.
    pub footprint: Option<[[f64; 2]; 2]>,
    /// Height of the reference plane (m). Default: the ground's mean height.
    pub z_ref: Option<f64>,
}

/// `render`: path-depth settings (PHYSICS.md, "Estimator", step 3).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub struct RenderDef {
    /// Russian roulette begins after this many path vertices (≥ 1). Default 3.
    #[serde(default = "default_min_depth")]
    pub min_depth: u32,
    /// Hard maximum of path vertices (≥ min_depth); paths are truncated there, which biases the
    /// result by the energy of longer paths (negligible at the default). Default 256.
    #[serde(default = "default_max_depth")]
    pub max_depth: u32,
}

fn default_min_depth() -> u32 {
    3
}
fn default_max_depth() -> u32 {
    256
}

impl Default for RenderDef {
    fn default() -> Self {
        RenderDef {
            min_depth: default_min_depth(),
            max_depth: default_max_depth(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse<T: for<'de> Deserialize<'de>>(yaml: &str) -> Result<T, String> {
        serde_yaml_ng::from_str(yaml).map_err(|e| e.to_string())
    }

    #[test]
    fn number_or_map_keys_take_both_forms_and_name_them_in_errors() {
        let t: TemperatureDef = parse("300").unwrap();
        assert_eq!((t.sunlit, t.shaded), (300.0, 300.0));
        let t: TemperatureDef = parse("{sunlit: 310.5, shaded: 300}").unwrap();
        assert_eq!((t.sunlit, t.shaded), (310.5, 300.0));
        let e = parse::<TemperatureDef>("warm").unwrap_err();
        assert!(
            e.contains("a temperature in kelvin or {sunlit: K, shaded: K}"),
            "{e}"
        );
        assert!(parse::<TemperatureDef>("{sunlit: 1, shaded: 2, hot: 3}").is_err());

        let l: TargetLaiDef = parse("2.6").unwrap();
        assert_eq!((l.value, l.row_width, l.plant_spacing), (2.6, None, None));
        let l: TargetLaiDef = parse("{value: 3, row_width: 0.5}").unwrap();
        assert_eq!(
            (l.value, l.row_width, l.plant_spacing),
            (3.0, Some(0.5), None)
        );
        let e = parse::<TargetLaiDef>("[1, 2]").unwrap_err();
        assert!(
            e.contains("an LAI or {value, row_width, plant_spacing}"),
            "{e}"
        );

        assert_eq!(
            parse::<StderrTargetDef>("0.001").unwrap(),
            StderrTargetDef::Brf(0.001)
        );
        match parse::<StderrTargetDef>("{bt: 0.05, max_spp: 64}").unwrap() {
            StderrTargetDef::Full(f) => {
                assert_eq!(
                    (f.brf, f.bt, f.per_pixel, f.max_spp),
                    (None, Some(0.05), false, Some(64))
                )
            }
            other => panic!("{other:?}"),
        }
        let e = parse::<StderrTargetDef>("small").unwrap_err();
        assert!(e.contains("a BRF standard error or"), "{e}");
    }
}
