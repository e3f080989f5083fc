//! A spec resolved against a scene into the numbers both backends use.

use crate::Sensor;
use crate::{BandKind, Error, RenderSpec, Result, SensorField, SensorKind, StderrTarget};
use glam::Vec3;
use sylva_optics::boundary::Prism;
use sylva_optics::sensor::{Fisheye, OrthoGrid, Pinhole};
use sylva_optics::surface::Optics;
use sylva_optics::thermal::PlanckTable;
use sylva_optics::{frame, illumination, rng, Bands, MAX_BANDS};
use sylva_scene::{Boundary, Scene};

/// Largest image a view may have (pixels); larger requests are spec errors.
pub const MAX_VIEW_PIXELS: u64 = 100_000_000;

/// A material's numbers for the pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassMaterial {
    /// ρ, τ per band of the pass.
    pub optics: Bands<Optics>,
    /// ε_b · L_b(T_sunlit) per band (0 in reflective bands); L_b is the band's
    /// response-weighted Planck radiance ([`crate::Band::planck_table`]).
    pub emission_sunlit: Bands<f32>,
    /// ε_b · L_b(T_shaded) per band (0 in reflective bands).
    pub emission_shaded: Bands<f32>,
    /// Transmits in some band: lit, and sunlit, from either face.
    pub thin: bool,
}

/// How a view's samples start (the sensor geometry resolved for the pass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PassCamera {
    /// Orthographic: through cells of `PassView::grid` along −`to_sensor`.
    Ortho,
    /// A pinhole camera; `PassView::grid` gives only the image size.
    Pinhole(Pinhole),
    /// A fisheye camera; `PassView::grid` gives only the image size. Escaping samples are gaps.
    Fisheye(Fisheye),
    /// One direction of a directional-BRF sensor: primary rays start on the cells of
    /// `PassView::grid` (the tile at the prism's top) along one of the sensor's directions,
    /// and each hit is shared with every direction that sees it. The views of one such sensor
    /// are consecutive in [`Pass::views`] and share their samples.
    Brf,
}

/// One image to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassView {
    /// Index of the sensor in the spec.
    pub sensor: usize,
    /// Index of the view in the sensor.
    pub view: usize,
    /// Random stream id of the view: sensor << 16 | view (for a `Brf` sensor: sensor << 16,
    /// the same for all its directions, which share their samples).
    pub stream: u32,
    /// Footprint grid (orthographic), image size (cameras) or start cells (`Brf`).
    pub grid: OrthoGrid,
    /// Unit direction toward the sensor (orthographic and `Brf`; the optical axis reversed for
    /// cameras).
    pub to_sensor: Vec3,
    /// Samples per pixel (with a target: of the first round).
    pub spp: u32,
    /// The sensor geometry.
    pub camera: PassCamera,
    /// Keep sampling in rounds until this error is met.
    pub target: Option<StderrTarget>,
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
    /// Direct fraction f_b of the horizontal irradiance per band (0 in thermal bands).
    pub direct_fraction: Bands<f32>,
    /// Wavelength range per band of the pass, where given.
    pub range_um: Vec<Option<[f64; 2]>>,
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
    /// A primary ray that meets no surface counts radiance 0 instead of making its pixel
    /// no-data ([`crate::Surround::Black`]).
    pub surround_black: bool,
    /// 32-bit key of the experiment seed.
    pub seed_key: u32,
    /// Russian roulette starts after this depth.
    pub min_depth: u32,
    /// Hard maximum of path vertices.
    pub max_depth: u32,
    /// Every image of every sensor, in spec order.
    pub views: Vec<PassView>,
    /// The spec resolved (sensor names and views for the renderers' outputs).
    pub spec: RenderSpec,
}

/// What a backend specialises its code for: a pass's band count and whether it traces a
/// directional-BRF sensor. The Vulkan renderer compiles one pipeline per shape; a pass without
/// a directional-BRF sensor gets one without that code, which the driver compiles several
/// times faster.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PassShape {
    /// Bands of the pass, 1 to [`MAX_BANDS`].
    pub bands: usize,
    /// Whether the pass has a directional-BRF sensor ([`PassCamera::Brf`]).
    pub brf: bool,
}

impl PassShape {
    /// The shape of a pass over `bands` bands (more than one pass carries: the first pass's,
    /// [`MAX_BANDS`]), with or without a directional-BRF sensor.
    pub fn new(bands: usize, brf: bool) -> PassShape {
        PassShape {
            bands: bands.clamp(1, MAX_BANDS),
            brf,
        }
    }
}

/// A [`Error::Sensor`] about `field` of sensor `sensor`.
fn sensor_err(sensor: &str, field: SensorField, message: impl Into<String>) -> Error {
    Error::Sensor {
        sensor: sensor.to_string(),
        field,
        message: message.into(),
    }
}

impl Pass {
    /// What a backend specialises its code for to render this pass.
    pub fn shape(&self) -> PassShape {
        self.spec.shape()
    }

    /// Resolves `spec` for `scene`. The pass is for this scene only: a renderer is handed both.
    ///
    /// # Errors
    /// Too many bands, a material without optics for a band, a thermal band without a range or
    /// a material without temperatures, a footprint that is not a whole number of pixels, an
    /// image over [`MAX_VIEW_PIXELS`], zero spp, or angles out of range.
    pub fn new(scene: &Scene, spec: &RenderSpec) -> Result<Pass> {
        let bounds = scene.validated_bounds()?;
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
        let mut direct_fraction = [0.0f32; MAX_BANDS];
        let mut sky_radiance = [0.0f32; MAX_BANDS];
        // The response-weighted Planck table of each thermal band: its sky and emission.
        let mut planck: Vec<Option<PlanckTable>> = vec![None; n];
        for (b, band) in spec.bands.iter().enumerate() {
            match band.kind {
                BandKind::Reflective { direct_fraction: f } => {
                    direct_fraction[b] = f as f32;
                    sun_irradiance[b] = illumination::sun_irradiance_normal(f as f32, to_sun.z);
                    sky_radiance[b] = illumination::sky_radiance(f as f32);
                }
                BandKind::Thermal { sky_temperature_k } => {
                    let table = band.planck_table().ok_or_else(|| {
                        Error::Spec(format!(
                            "thermal band `{}` needs range_um or a tabulated response",
                            band.name
                        ))
                    })?;
                    thermal[b] = true;
                    sky_radiance[b] = table.radiance(sky_temperature_k) as f32;
                    planck[b] = Some(table);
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
                if let Some(table) = &planck[b] {
                    let t = m.temperature.ok_or_else(|| {
                        Error::Spec(format!(
                            "material `{}` needs a temperature for thermal band `{}`",
                            m.name, band.name
                        ))
                    })?;
                    let e = o.emissivity() as f64;
                    pm.emission_sunlit[b] = (e * table.radiance(t.sunlit_k)) as f32;
                    pm.emission_shaded[b] = (e * table.radiance(t.shaded_k)) as f32;
                }
            }
            materials.push(pm);
        }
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
                return Err(sensor_err(
                    &sensor.name,
                    SensorField::Spp,
                    "spp must be at least 1",
                ));
            }
            match &sensor.kind {
                SensorKind::Orthographic {
                    resolution_m,
                    footprint,
                    z_ref,
                } => {
                    // The footprint and z_ref are world coordinates; the grid is local.
                    let [ox, oy, oz] = scene.origin;
                    let fp = match footprint {
                        Some([x, y]) => [[x[0] - ox, x[1] - ox], [y[0] - oy, y[1] - oy]],
                        None => [scene.tile.x, scene.tile.y],
                    };
                    let world = footprint.unwrap_or(fp);
                    let width = whole_cells(&sensor.name, world[0], *resolution_m, "x")?;
                    let height = whole_cells(&sensor.name, world[1], *resolution_m, "y")?;
                    check_pixels(&sensor.name, width, height)?;
                    let z_ref = z_ref.map_or(z_ground, |z| z - oz);
                    for (x, y) in [(fp[0][0], fp[1][0]), (fp[0][1], fp[1][1])] {
                        sylva_scene::local::check_local("the footprint", [x, y, z_ref])
                            .map_err(|m| sensor_err(&sensor.name, SensorField::Footprint, m))?;
                    }
                    let grid = OrthoGrid {
                        x: [fp[0][0] as f32, fp[0][1] as f32],
                        y: [fp[1][0] as f32, fp[1][1] as f32],
                        width,
                        height,
                        z_ref: z_ref as f32,
                    };
                    for (vi, view) in sensor.views.iter().enumerate() {
                        let to_sensor = view_direction(&sensor.name, view)?;
                        views.push(PassView {
                            sensor: si,
                            view: vi,
                            stream: ((si as u32) << 16) | vi as u32,
                            grid,
                            to_sensor,
                            spp: sensor.spp,
                            camera: PassCamera::Ortho,
                            target: sensor.stderr_target,
                        });
                    }
                }
                SensorKind::Perspective {
                    position,
                    look,
                    up,
                    fov_deg,
                    width,
                    height,
                } => {
                    let name = &sensor.name;
                    if !(*fov_deg > 0.0 && *fov_deg < 180.0) {
                        return Err(sensor_err(name, SensorField::FieldOfView, format!(
                            "field of view {fov_deg}° must be in (0, 180) for a perspective camera (use a fisheye for a hemisphere)"
                        )));
                    }
                    if *width == 0 || *height == 0 {
                        return Err(sensor_err(
                            name,
                            SensorField::Pixels,
                            format!(
                                "the image needs at least 1 × 1 pixels, not {width} × {height}"
                            ),
                        ));
                    }
                    check_pixels(name, *width, *height)?;
                    let pos = camera_position(scene, name, position)?;
                    let look_v = finite_vec(name, SensorField::Look, "look", look)?;
                    let up_v = finite_vec(name, SensorField::Up, "up", up)?;
                    let cam = Pinhole::new(pos, look_v, up_v, *fov_deg as f32, *width, *height)
                        .ok_or_else(|| {
                            sensor_err(
                                name,
                                SensorField::Look,
                                format!(
                                    "look {look:?} must be non-zero and not parallel to up {up:?}"
                                ),
                            )
                        })?;
                    views.push(camera_view(
                        si,
                        sensor,
                        *width,
                        *height,
                        -cam.forward,
                        PassCamera::Pinhole(cam),
                    ));
                }
                SensorKind::Fisheye {
                    position,
                    looking_up,
                    fov_deg,
                    size,
                    rings,
                } => {
                    let name = &sensor.name;
                    if !(*fov_deg > 0.0 && *fov_deg <= 180.0) {
                        return Err(sensor_err(
                            name,
                            SensorField::FieldOfView,
                            format!("fisheye field of view {fov_deg}° must be in (0, 180]"),
                        ));
                    }
                    if *size == 0 || *rings == 0 {
                        let field = if *size == 0 {
                            SensorField::Pixels
                        } else {
                            SensorField::Rings
                        };
                        return Err(sensor_err(
                            name,
                            field,
                            format!(
                            "a fisheye needs size ≥ 1 and rings ≥ 1, not size {size}, rings {rings}"
                        ),
                        ));
                    }
                    check_pixels(name, *size, *size)?;
                    let pos = camera_position(scene, name, position)?;
                    let fish = Fisheye::with_fov(pos, *looking_up, *fov_deg, *size);
                    let axis = if *looking_up { -Vec3::Z } else { Vec3::Z };
                    views.push(camera_view(
                        si,
                        sensor,
                        *size,
                        *size,
                        axis,
                        PassCamera::Fisheye(fish),
                    ));
                }
                SensorKind::Brf { cells } => {
                    let name = &sensor.name;
                    if scene.tile.boundary != Boundary::Periodic {
                        return Err(sensor_err(name, SensorField::Boundary,
                            "the brf sensor needs the periodic boundary (the BRF of an open plot has no edge-free definition); use orthographic views"
                        ));
                    }
                    if *cells == 0 {
                        return Err(sensor_err(
                            name,
                            SensorField::Cells,
                            "cells must be at least 1",
                        ));
                    }
                    check_pixels(name, *cells, *cells)?;
                    let grid = OrthoGrid {
                        x: prism.x,
                        y: prism.y,
                        width: *cells,
                        height: *cells,
                        z_ref: prism.z[1],
                    };
                    for (vi, view) in sensor.views.iter().enumerate() {
                        let to_sensor = view_direction(name, view)?;
                        views.push(PassView {
                            sensor: si,
                            view: vi,
                            stream: (si as u32) << 16,
                            grid,
                            to_sensor,
                            spp: sensor.spp,
                            camera: PassCamera::Brf,
                            target: sensor.stderr_target,
                        });
                    }
                }
            }
            if let Some(t) = &sensor.stderr_target {
                check_target(&sensor.name, t, sensor.spp)?;
            }
        }
        Ok(Pass {
            n_bands: n,
            thermal,
            to_sun,
            direct_fraction,
            range_um: spec.bands.iter().map(|b| b.range_um).collect(),
            sun_irradiance,
            sky_radiance,
            materials,
            prism,
            periodic: scene.tile.boundary == Boundary::Periodic,
            surround_black: spec.surround == crate::Surround::Black,
            seed_key: rng::seed_key(spec.seed),
            min_depth: spec.min_depth,
            max_depth: spec.max_depth,
            views,
            spec: spec.clone(),
        })
    }
}

/// Cells of `resolution_m` across `range`, which must be a whole number of them.
fn whole_cells(sensor: &str, range: [f64; 2], resolution_m: f64, what: &str) -> Result<u32> {
    let (lo, hi) = (range[0], range[1]);
    let cells = (hi - lo) / resolution_m;
    let r = cells.round();
    if resolution_m.is_nan()
        || resolution_m <= 0.0
        || !cells.is_finite()
        || r < 1.0
        || (cells - r).abs() > 1e-6 * r.max(1.0)
    {
        return Err(sensor_err(
            sensor,
            SensorField::Footprint,
            format!("footprint {what} {lo}..{hi} is not a whole number of {resolution_m} m pixels"),
        ));
    }
    Ok(r as u32)
}

/// Rejects images over [`MAX_VIEW_PIXELS`].
fn check_pixels(sensor: &str, width: u32, height: u32) -> Result<()> {
    if width as u64 * height as u64 > MAX_VIEW_PIXELS {
        return Err(sensor_err(
            sensor,
            SensorField::Pixels,
            format!("{width} × {height} pixels exceeds the limit of {MAX_VIEW_PIXELS}"),
        ));
    }
    Ok(())
}

/// The unit direction toward the sensor of `view`, whose zenith must be in [0, 90).
fn view_direction(sensor: &str, view: &crate::View) -> Result<Vec3> {
    if !(0.0..90.0).contains(&view.zenith_deg) {
        return Err(sensor_err(
            sensor,
            SensorField::ViewZenith,
            format!("view zenith {} must be in [0, 90)", view.zenith_deg),
        ));
    }
    Ok(frame::dir_deg(view.zenith_deg, view.azimuth_deg))
}

/// A finite 3-vector (`what` of the sensor, its `field`).
fn finite_vec(sensor: &str, field: SensorField, what: &str, v: &[f64; 3]) -> Result<Vec3> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(sensor_err(
            sensor,
            field,
            format!("{what} {v:?} must be finite"),
        ));
    }
    Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
}

/// A camera position, given in world coordinates: finite, within reach of the local origin
/// ([`sylva_scene::local::check_local`]) and above the ground (where there is one); returned
/// local.
fn camera_position(scene: &Scene, sensor: &str, p: &[f64; 3]) -> Result<Vec3> {
    finite_vec(sensor, SensorField::Position, "position", p)?;
    let local = scene.to_local(*p);
    sylva_scene::local::check_local(&format!("the camera position {p:?}"), local)
        .map_err(|m| sensor_err(sensor, SensorField::Position, m))?;
    if let Some(h) = scene.ground_height_at(local[0], local[1]) {
        if local[2] <= h {
            return Err(sensor_err(
                sensor,
                SensorField::Position,
                format!(
                    "the camera at height {} is below the ground ({:.3} m at x = {}, y = {})",
                    p[2],
                    h + scene.origin[2],
                    p[0],
                    p[1]
                ),
            ));
        }
    }
    Ok(Vec3::new(local[0] as f32, local[1] as f32, local[2] as f32))
}

/// The single view of a camera sensor.
fn camera_view(
    si: usize,
    sensor: &Sensor,
    width: u32,
    height: u32,
    to_sensor: Vec3,
    camera: PassCamera,
) -> PassView {
    PassView {
        sensor: si,
        view: 0,
        stream: (si as u32) << 16,
        grid: OrthoGrid {
            x: [0.0, width as f32],
            y: [0.0, height as f32],
            width,
            height,
            z_ref: 0.0,
        },
        to_sensor,
        spp: sensor.spp,
        camera,
        target: sensor.stderr_target,
    }
}

/// A target needs a value, positive and finite, and a cap of at least the first round.
fn check_target(sensor: &str, t: &StderrTarget, spp: u32) -> Result<()> {
    if t.brf.is_none() && t.bt_k.is_none() {
        return Err(sensor_err(
            sensor,
            SensorField::StderrTarget,
            "stderr_target needs `brf` or `bt` (or both)",
        ));
    }
    for v in [t.brf, t.bt_k].into_iter().flatten() {
        if !(v > 0.0 && v.is_finite()) {
            return Err(sensor_err(
                sensor,
                SensorField::StderrTarget,
                format!("stderr_target {v} must be positive and finite"),
            ));
        }
    }
    if t.max_spp < spp {
        return Err(sensor_err(
            sensor,
            SensorField::StderrTarget,
            format!(
                "stderr_target max_spp {} is below the first round's spp {spp}",
                t.max_spp
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Band, Sun, View};
    use sylva_scene::Tile;

    fn spec(kind: SensorKind, spp: u32, zenith_deg: f64) -> RenderSpec {
        RenderSpec {
            bands: vec![Band {
                name: "red".into(),
                range_um: None,
                srf: None,
                kind: BandKind::Reflective {
                    direct_fraction: 1.0,
                },
            }],
            sun: Sun {
                zenith_deg: 30.0,
                azimuth_deg: 0.0,
            },
            sensors: vec![Sensor {
                name: "s".into(),
                kind,
                views: vec![View {
                    label: String::new(),
                    zenith_deg,
                    azimuth_deg: 0.0,
                    signed_zenith_deg: None,
                }],
                spp,
                stderr_target: None,
            }],
            min_depth: 3,
            max_depth: 10,
            seed: 1,
            surround: crate::Surround::NoData,
        }
    }

    #[test]
    fn sensor_errors_name_the_sensor_and_the_field() {
        let scene = Scene::new(Tile {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            boundary: Boundary::Open,
        });
        let ortho = SensorKind::Orthographic {
            resolution_m: 1.0,
            footprint: None,
            z_ref: None,
        };
        let camera = |fov_deg| SensorKind::Perspective {
            position: [5.0, 5.0, 10.0],
            look: [0.0, 0.0, -1.0],
            up: [0.0, 1.0, 0.0],
            fov_deg,
            width: 4,
            height: 4,
        };
        let cases = [
            (spec(ortho.clone(), 0, 0.0), SensorField::Spp),
            (spec(ortho.clone(), 1, 95.0), SensorField::ViewZenith),
            (spec(camera(200.0), 1, 0.0), SensorField::FieldOfView),
            (
                spec(SensorKind::Brf { cells: 4 }, 1, 0.0),
                SensorField::Boundary,
            ),
        ];
        for (spec, want) in cases {
            match Pass::new(&scene, &spec) {
                Err(e @ Error::Sensor { .. }) => {
                    let text = e.to_string();
                    let Error::Sensor {
                        sensor,
                        field,
                        message,
                    } = e
                    else {
                        unreachable!()
                    };
                    assert_eq!((sensor.as_str(), field), ("s", want), "{text}");
                    assert_eq!(text, format!("sensor `s`: {message}"));
                }
                other => panic!("{want:?}: expected a sensor error, got {other:?}"),
            }
        }
        let pass = Pass::new(&scene, &spec(camera(60.0), 1, 0.0)).expect("a good camera");
        assert_eq!(pass.spec.sensors[0].name, "s", "the pass keeps its spec");
    }

    #[test]
    fn a_pass_shape_counts_its_bands_and_sees_a_directional_brf_sensor() {
        let ortho = SensorKind::Orthographic {
            resolution_m: 1.0,
            footprint: None,
            z_ref: None,
        };
        let mut images = spec(ortho, 1, 0.0);
        assert_eq!(images.shape(), PassShape::new(1, false));
        let mut both = images.clone();
        both.sensors
            .push(spec(SensorKind::Brf { cells: 4 }, 1, 0.0).sensors[0].clone());
        assert_eq!(
            both.shape(),
            PassShape {
                bands: 1,
                brf: true
            }
        );
        // More bands than one pass carries: the first pass's shape.
        images.bands = vec![images.bands[0].clone(); MAX_BANDS + 3];
        assert_eq!(images.shape().bands, MAX_BANDS);
        assert_eq!(PassShape::new(0, false).bands, 1);
        let periodic = Scene::new(Tile {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            boundary: Boundary::Periodic,
        });
        let pass = Pass::new(&periodic, &both).expect("a periodic scene takes a brf sensor");
        assert_eq!(
            pass.shape(),
            PassShape {
                bands: 1,
                brf: true
            }
        );
        assert!(pass.views.iter().any(|v| v.camera == PassCamera::Brf));
    }
}
