//! A spec resolved against a scene into the numbers both backends use.

use crate::{BandKind, Error, RenderSpec, Result, SensorKind};
use glam::Vec3;
use sylva_optics::boundary::Prism;
use sylva_optics::sensor::OrthoGrid;
use sylva_optics::surface::Optics;
use sylva_optics::thermal::band_radiance;
use sylva_optics::{frame, illumination, rng, Bands, MAX_BANDS};
use sylva_scene::{Boundary, Scene};

/// Largest image a view may have (pixels); larger requests are spec errors.
pub const MAX_VIEW_PIXELS: u64 = 100_000_000;

/// A material's numbers for the pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassMaterial {
    /// ρ, τ per band of the pass.
    pub optics: Bands<Optics>,
    /// ε_b · L_b(T_sunlit) per band (0 in reflective bands).
    pub emission_sunlit: Bands<f32>,
    /// ε_b · L_b(T_shaded) per band (0 in reflective bands).
    pub emission_shaded: Bands<f32>,
    /// Transmits in some band: lit, and sunlit, from either face.
    pub thin: bool,
}

/// One image to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassView {
    /// Index of the sensor in the spec.
    pub sensor: usize,
    /// Index of the view in the sensor.
    pub view: usize,
    /// Random stream id of the view: sensor << 16 | view.
    pub stream: u32,
    /// Footprint grid.
    pub grid: OrthoGrid,
    /// Unit direction toward the sensor.
    pub to_sensor: Vec3,
    /// Samples per pixel.
    pub spp: u32,
}

/// A [`RenderSpec`] resolved against a [`Scene`].
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    /// Bands in the pass.
    pub n_bands: usize,
    /// Whether each band is thermal.
    pub thermal: Bands<bool>,
    /// Unit direction toward the sun.
    pub to_sun: Vec3,
    /// E_sun,b = f_b / cos θs, irradiance normal to the beam (0 in thermal bands).
    pub sun_irradiance: Bands<f32>,
    /// Radiance added by a path escaping upward: (1 − f_b)/π, or L_b(T_sky) in thermal bands.
    pub sky_radiance: Bands<f32>,
    /// Per material, in scene order.
    pub materials: Vec<PassMaterial>,
    /// The tile's prism.
    pub prism: Prism,
    /// Periodic boundary.
    pub periodic: bool,
    /// 32-bit key of the experiment seed.
    pub seed_key: u32,
    /// Russian roulette starts after this depth.
    pub min_depth: u32,
    /// Hard maximum of path vertices.
    pub max_depth: u32,
    /// Every image of every sensor, in spec order.
    pub views: Vec<PassView>,
}

impl Pass {
    /// Resolves `spec` for `scene`.
    ///
    /// # Errors
    /// Too many bands, a material without optics for a band, a thermal band without a range or
    /// a material without temperatures, a footprint that is not a whole number of pixels, an
    /// image over [`MAX_VIEW_PIXELS`], zero spp, or angles out of range.
    pub fn new(scene: &Scene, spec: &RenderSpec) -> Result<Pass> {
        scene.validate()?;
        let n = spec.bands.len();
        if n == 0 || n > MAX_BANDS {
            return Err(Error::Spec(format!(
                "a pass carries 1 to {MAX_BANDS} bands, not {n}"
            )));
        }
        let sun = spec.sun;
        if !(0.0..90.0).contains(&sun.zenith_deg) {
            return Err(Error::Spec(format!(
                "sun zenith {} must be in [0, 90)",
                sun.zenith_deg
            )));
        }
        let to_sun = frame::dir_deg(sun.zenith_deg, sun.azimuth_deg);
        let mut thermal = [false; MAX_BANDS];
        let mut sun_irradiance = [0.0f32; MAX_BANDS];
        let mut sky_radiance = [0.0f32; MAX_BANDS];
        for (b, band) in spec.bands.iter().enumerate() {
            match band.kind {
                BandKind::Reflective { direct_fraction: f } => {
                    sun_irradiance[b] = illumination::sun_irradiance_normal(f as f32, to_sun.z);
                    sky_radiance[b] = illumination::sky_radiance(f as f32);
                }
                BandKind::Thermal { sky_temperature_k } => {
                    let range = band.range_um.ok_or_else(|| {
                        Error::Spec(format!("thermal band `{}` needs range_um", band.name))
                    })?;
                    thermal[b] = true;
                    sky_radiance[b] = band_radiance(range, sky_temperature_k) as f32;
                }
            }
        }
        let mut materials = Vec::with_capacity(scene.materials.len());
        for m in &scene.materials {
            let mut pm = PassMaterial {
                optics: [Optics::default(); MAX_BANDS],
                emission_sunlit: [0.0; MAX_BANDS],
                emission_shaded: [0.0; MAX_BANDS],
                thin: m.is_thin(),
            };
            for (b, band) in spec.bands.iter().enumerate() {
                let o = *m.optics.get(&band.name).ok_or_else(|| {
                    Error::Spec(format!(
                        "material `{}` has no optics for band `{}`",
                        m.name, band.name
                    ))
                })?;
                pm.optics[b] = o;
                if thermal[b] {
                    let t = m.temperature.ok_or_else(|| {
                        Error::Spec(format!(
                            "material `{}` needs a temperature for thermal band `{}`",
                            m.name, band.name
                        ))
                    })?;
                    let range = band.range_um.expect("checked above");
                    let e = o.emissivity() as f64;
                    pm.emission_sunlit[b] = (e * band_radiance(range, t.sunlit_k)) as f32;
                    pm.emission_shaded[b] = (e * band_radiance(range, t.shaded_k)) as f32;
                }
            }
            materials.push(pm);
        }
        let bounds = scene.bounds();
        let (zlo, zhi) = if bounds.is_empty() {
            (0.0, 0.0)
        } else {
            (bounds.min.z, bounds.max.z)
        };
        let prism = Prism {
            x: [scene.tile.x[0] as f32, scene.tile.x[1] as f32],
            y: [scene.tile.y[0] as f32, scene.tile.y[1] as f32],
            z: [zlo - 1.0, zhi + 1e-3 * (1.0 + zhi.abs())],
        };
        let z_ground = scene.ground_mean_height().unwrap_or(0.0);
        let mut views = Vec::new();
        for (si, sensor) in spec.sensors.iter().enumerate() {
            if sensor.spp == 0 {
                return Err(Error::Spec(format!(
                    "sensor `{}`: spp must be at least 1",
                    sensor.name
                )));
            }
            let SensorKind::Orthographic {
                resolution_m,
                footprint,
                z_ref,
            } = &sensor.kind;
            let fp = footprint.unwrap_or([scene.tile.x, scene.tile.y]);
            let size = |lo: f64, hi: f64, what: &str| -> Result<u32> {
                let cells = (hi - lo) / resolution_m;
                let r = cells.round();
                if resolution_m.is_nan()
                    || *resolution_m <= 0.0
                    || !cells.is_finite()
                    || r < 1.0
                    || (cells - r).abs() > 1e-6 * r.max(1.0)
                {
                    return Err(Error::Spec(format!(
                        "sensor `{}`: footprint {what} {lo}..{hi} is not a whole number of {resolution_m} m pixels",
                        sensor.name
                    )));
                }
                Ok(r as u32)
            };
            let width = size(fp[0][0], fp[0][1], "x")?;
            let height = size(fp[1][0], fp[1][1], "y")?;
            if width as u64 * height as u64 > MAX_VIEW_PIXELS {
                return Err(Error::Spec(format!(
                    "sensor `{}`: {width} × {height} pixels exceeds the limit of {MAX_VIEW_PIXELS}",
                    sensor.name
                )));
            }
            let grid = OrthoGrid {
                x: [fp[0][0] as f32, fp[0][1] as f32],
                y: [fp[1][0] as f32, fp[1][1] as f32],
                width,
                height,
                z_ref: z_ref.unwrap_or(z_ground) as f32,
            };
            for (vi, view) in sensor.views.iter().enumerate() {
                if !(0.0..90.0).contains(&view.zenith_deg) {
                    return Err(Error::Spec(format!(
                        "sensor `{}`: view zenith {} must be in [0, 90)",
                        sensor.name, view.zenith_deg
                    )));
                }
                views.push(PassView {
                    sensor: si,
                    view: vi,
                    stream: ((si as u32) << 16) | vi as u32,
                    grid,
                    to_sensor: frame::dir_deg(view.zenith_deg, view.azimuth_deg),
                    spp: sensor.spp,
                });
            }
        }
        Ok(Pass {
            n_bands: n,
            thermal,
            to_sun,
            sun_irradiance,
            sky_radiance,
            materials,
            prism,
            periodic: scene.tile.boundary == Boundary::Periodic,
            seed_key: rng::seed_key(spec.seed),
            min_depth: spec.min_depth,
            max_depth: spec.max_depth,
            views,
        })
    }
}
