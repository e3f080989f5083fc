//! The validated experiment: [`load`] parses and checks a file, reporting every problem with its
//! file, line, column and key path; [`Experiment::build_scene`] and [`Experiment::render_spec`]
//! turn it into what the generators and renderers take.

use crate::schema::{AssignDef, ExperimentFile, ListFormat};
use crate::span::SpanIndex;
use std::collections::BTreeSet;
use std::path::PathBuf;
use sylva_gen::corn::CornParams;
use sylva_gen::leaf_cloud::LeafCloud;
use sylva_gen::lsystem::{Grammar, TurtleOptions};
use sylva_gen::model::{MaterialMap, NameSource};
use sylva_gen::placement::{Placed, Rows};
use sylva_gen::tree::TreeParams;
use sylva_render::{Band, RenderSpec, Sensor, Sun};
use sylva_scene::{Crs, Material, Tile};

/// Largest image of one view (pixels), the same limit as the renderers'.
pub const MAX_VIEW_PIXELS: u64 = 100_000_000;
/// Most views of one principal-plane sweep.
pub const MAX_SWEEP_VIEWS: usize = 1000;
/// Largest `render.max_depth`.
pub const MAX_DEPTH_LIMIT: u32 = 100_000;
/// Largest height difference between opposite edges of a periodic terrain (m).
pub const MAX_SEAM_STEP_M: f64 = 0.05;

mod build;
mod check_render;
mod leaf_clouds;
mod load;
mod materials;
mod objects;
mod placement;
mod reuse;
mod sensor;
mod sensors;
mod validate;

pub use load::{from_str, load};
pub use reuse::{GeometryKey, SceneCache};
pub(crate) use validate::Validator;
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
    /// What a primary ray that meets no surface sees (`scene.surround`).
    pub surround: sylva_render::Surround,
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
    /// The bands' responses and the sources of spectral optics (for `run.json`).
    pub spectral: crate::spectral::Spectral,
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
    /// How the EXR files are compressed (`output: {exr_compression: ...}`; default ZIPS).
    pub exr_compression: crate::exr_file::ExrCompression,
    /// Whether the quick-look PNGs are written (`output: {quicklooks: false}` turns them off).
    pub quicklooks: bool,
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
    /// What a backend specialises its code for to render this experiment (its first pass):
    /// known before the scene, so that a renderer can prepare while the scene is made.
    pub fn pass_shape(&self) -> sylva_render::PassShape {
        self.render_spec(None).shape()
    }

    /// Builds the thermal bands' Planck tables into the process's cache
    /// ([`sylva_render::planck_table`]), where [`Experiment::check_render`] then finds them:
    /// `sylva run` calls it on a thread of its own while the scene is made (a box band's table
    /// takes about 3 ms on one core, a 1 nm response table such as Landsat 8 TIRS B10 about 9 ms).
    pub fn prepare_planck_tables(&self) {
        for band in &self.bands {
            band.planck_table();
        }
    }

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
            surround: self.surround,
        }
    }

    /// The line and column of key `path` in the experiment file (or of its nearest ancestor).
    pub fn locate(&self, path: &str) -> (usize, usize) {
        self.spans.locate(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sylva_scene::Boundary;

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
