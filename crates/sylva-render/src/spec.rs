//! What to render: bands, sun, sensors, sampling and depth settings.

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
    /// Wavelength range [λ1, λ2] (µm); required for thermal bands.
    pub range_um: Option<[f64; 2]>,
    /// Reflective or thermal.
    pub kind: BandKind,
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
}

/// A named sensor with one or more views.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Name used in output files.
    pub name: String,
    /// Geometry.
    pub kind: SensorKind,
    /// Views (one image each).
    pub views: Vec<View>,
    /// Samples per pixel.
    pub spp: u32,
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
}
