//! What to render: bands, sun, sensors, sampling and depth settings.

use sylva_optics::spectrum::{Response, Spectrum};
use sylva_optics::thermal::PlanckTable;

/// What kind of band this is.
#[derive(Clone, Debug, PartialEq)]
pub enum BandKind {
    /// A reflective band with the sun's share `direct_fraction` of the unit horizontal irradiance.
    Reflective {
        /// Direct fraction f in [0, 1].
        direct_fraction: f64,
    },
    /// A thermal band: emission by band-mean Planck radiance, sky at `sky_temperature_k`.
    Thermal {
        /// Brightness temperature of the isotropic sky (K).
        sky_temperature_k: f64,
    },
}

/// One spectral band of the pass.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// Name used in materials and outputs (`red`, `nir`, `tir`).
    pub name: String,
    /// Wavelength range [λ1, λ2] (µm); a thermal band needs it or `srf`. With `srf`, the
    /// response's support.
    pub range_um: Option<[f64; 2]>,
    /// The band's tabulated spectral response (a sensor's band or an `srf:` file), if it has
    /// one; without it a band with a range is a box over it.
    pub srf: Option<Spectrum>,
    /// Reflective or thermal.
    pub kind: BandKind,
}

impl Band {
    /// The band's spectral response: its table, else the box over `range_um`; `None` without
    /// either.
    pub fn response(&self) -> Option<Response> {
        match (&self.srf, self.range_um) {
            (Some(s), _) => Some(Response::Table(s.clone())),
            (None, Some(range_um)) => Some(Response::Box { range_um }),
            (None, None) => None,
        }
    }

    /// The Planck table of a thermal band, weighted by its response ([`crate::planck_table`]);
    /// `None` for a reflective band or a thermal one without a response.
    pub fn planck_table(&self) -> Option<PlanckTable> {
        match self.kind {
            BandKind::Thermal { .. } => self.response().map(|r| crate::planck_table(&r)),
            BandKind::Reflective { .. } => None,
        }
    }
}

/// The sun's position (degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Zenith angle, 0 ≤ θs < 90.
    pub zenith_deg: f64,
    /// Azimuth, clockwise from north.
    pub azimuth_deg: f64,
}

/// One view direction of a sensor (degrees), e.g. one angle of a principal-plane sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Suffix of output files (`vz+30`), empty for a single-view sensor.
    pub label: String,
    /// View zenith 0 ≤ θv < 90.
    pub zenith_deg: f64,
    /// View azimuth.
    pub azimuth_deg: f64,
    /// The signed zenith of a principal-plane sweep (positive on the sun's side), if any.
    pub signed_zenith_deg: Option<f64>,
}

impl View {
    /// The single straight-down view of a one-view sensor (no label, zenith and azimuth 0).
    pub fn nadir() -> View {
        View {
            label: String::new(),
            zenith_deg: 0.0,
            azimuth_deg: 0.0,
            signed_zenith_deg: None,
        }
    }
}

/// The geometry of a sensor.
#[derive(Clone, Debug, PartialEq)]
pub enum SensorKind {
    /// Orthographic images of footprint cells on the reference plane (PHYSICS.md, "Sensors").
    Orthographic {
        /// Ground size of a pixel (m).
        resolution_m: f64,
        /// Footprint [[x0, x1], [y0, y1]]; `None` means the tile.
        footprint: Option<[[f64; 2]; 2]>,
        /// Reference-plane height; `None` means the ground's mean height (0 without ground).
        z_ref: Option<f64>,
    },
    /// A pinhole frame camera (airborne or UAV imager): radiance along rays from `position`.
    /// Pixels whose rays see the sky are no-data. One view; its angles only label outputs.
    Perspective {
        /// Centre of projection (m).
        position: [f64; 3],
        /// Look direction (need not be unit).
        look: [f64; 3],
        /// The image's up direction (need not be unit or orthogonal to `look`).
        up: [f64; 3],
        /// Horizontal full field of view (degrees), 0 < fov < 180.
        fov_deg: f64,
        /// Columns.
        width: u32,
        /// Rows.
        height: u32,
    },
    /// A hemispherical camera with the equidistant projection, looking up (gap fraction, LAI)
    /// or down. Samples whose rays escape to the sky add the sky radiance and count as gaps.
    Fisheye {
        /// Centre of projection (m).
        position: [f64; 3],
        /// Looking up (+z) rather than down.
        looking_up: bool,
        /// Full field of view (degrees), 0 < fov ≤ 180.
        fov_deg: f64,
        /// Image side in pixels (the image circle is inscribed in the square).
        size: u32,
        /// Zenith rings of equal angular width for the gap-fraction table.
        rings: u32,
    },
    /// Image-mean radiance of the whole tile in every view direction at once (BRF, or
    /// brightness temperature in thermal bands), from shared samples: each starts on a `cells`
    /// × `cells` grid over the tile's top along one direction, and its hit serves every
    /// direction that sees it (docs/PHYSICS_CHOICES.md, "Directional BRF"). Periodic boundary
    /// only.
    Brf {
        /// Start cells per tile side; each cell gets `spp` samples.
        cells: u32,
    },
}

impl SensorKind {
    /// The kind's name in `run.json` and the Python package.
    pub fn name(&self) -> &'static str {
        match self {
            SensorKind::Orthographic { .. } => "orthographic",
            SensorKind::Perspective { .. } => "perspective",
            SensorKind::Fisheye { .. } => "fisheye",
            SensorKind::Brf { .. } => "brf",
        }
    }
}

/// Sampling in rounds until the standard error is small enough (issue 9, "Target error").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StderrTarget {
    /// Target standard error of BRF (= π · radiance) in reflective bands; `None`: not checked.
    pub brf: Option<f64>,
    /// Target standard error of brightness temperature (K) in thermal bands; `None`: not
    /// checked.
    pub bt_k: Option<f64>,
    /// Require every valid pixel's standard error below the target, not only the image mean's.
    pub per_pixel: bool,
    /// Most samples per pixel; sampling stops there even when the target is not met.
    pub max_spp: u32,
}

/// A named sensor with one or more views.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Name used in output files.
    pub name: String,
    /// Geometry.
    pub kind: SensorKind,
    /// Views (one image each; the directions of a `Brf` sensor).
    pub views: Vec<View>,
    /// Samples per pixel (with a target: of the first round).
    pub spp: u32,
    /// Keep sampling until this standard error is reached.
    pub stderr_target: Option<StderrTarget>,
}

/// What lies outside an open tile, as a primary ray sees it (docs/EXPERIMENTS.md, `surround`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Surround {
    /// Nothing: a pixel whose primary ray meets no surface is no-data (NaN).
    #[default]
    NoData,
    /// A black surround (RAMI's "missed rays are dark"): a primary ray that meets no surface
    /// counts radiance 0 in every band, so the pixel stays valid.
    Black,
}

/// Everything a renderer needs besides the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSpec {
    /// Bands of the pass, all carried by one path (at most [`sylva_optics::MAX_BANDS`]).
    pub bands: Vec<Band>,
    /// The sun.
    pub sun: Sun,
    /// Sensors.
    pub sensors: Vec<Sensor>,
    /// Depth at which Russian roulette begins.
    pub min_depth: u32,
    /// Hard maximum number of path vertices.
    pub max_depth: u32,
    /// The experiment seed.
    pub seed: u64,
    /// What a primary ray that meets no surface sees.
    pub surround: Surround,
}

impl RenderSpec {
    /// What a backend specialises its code for to render this spec (with more bands than one
    /// pass carries: its first pass).
    pub fn shape(&self) -> crate::PassShape {
        let brf = self
            .sensors
            .iter()
            .any(|s| matches!(s.kind, SensorKind::Brf { .. }));
        crate::PassShape::new(self.bands.len(), brf)
    }
}
