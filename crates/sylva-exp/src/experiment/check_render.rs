//! Resolving the render spec against the built scene: the [`Pass`] the renderer is handed, and
//! the problems that only the scene shows (a camera below a DEM ground) reported at the key of
//! the sensor field that the renderer's structured error names.

use super::Experiment;
use crate::error::{Diagnostic, Diagnostics, Error, Result};
use sylva_render::{Pass, PassCamera, SensorField, SensorKind};

/// The keys (below the sensor's kind block, or the sensor itself) that may hold `field`, most
/// specific first.
fn field_keys(field: SensorField) -> &'static [&'static str] {
    match field {
        SensorField::Spp => &["spp"],
        SensorField::Footprint => &["footprint", "resolution"],
        SensorField::Pixels => &["pixels", "cells", "resolution", "footprint"],
        SensorField::Position => &["position", "target"],
        SensorField::Look => &["look", "look_at", "target"],
        SensorField::Up => &["up"],
        SensorField::FieldOfView => &["fov"],
        SensorField::Rings => &["rings"],
        SensorField::Cells => &["cells"],
        SensorField::Boundary => &[],
        SensorField::ViewZenith => &["zenith", "zeniths", "directions", "hemisphere"],
        SensorField::StderrTarget => &["stderr_target"],
    }
}

/// The largest fraction of cosine-weighted directions the periodic wrap budget may cut
/// ([`sylva_optics::boundary::Prism::cut_fraction`]): a bias of that order in the light
/// scattered between the ground and a canopy far above it.
pub const MAX_CUT_FRACTION: f64 = 1e-3;

impl Experiment {
    /// Resolves the render spec against the built `scene` ([`sylva_render::Pass::new`]), once:
    /// the passes (one per [`sylva_optics::MAX_BANDS`] bands, usually one) are what the renderer
    /// is then handed ([`sylva_render::render_bands`]). A problem of one sensor that only the
    /// scene shows (a camera below a DEM ground, say) is a diagnostic at the key of the field
    /// the error names (`sensors.NAME.KIND.position` for a camera's height), or at the
    /// sensor's kind block when the file does not give that key.
    ///
    /// # Errors
    /// [`Error::Invalid`] with that diagnostic; [`Error::Render`] for a spec error that names no
    /// sensor.
    pub fn check_render(
        &self,
        scene: &sylva_scene::Scene,
        spp_override: Option<u32>,
    ) -> Result<Vec<Pass>> {
        let spec = self.render_spec(spp_override);
        // One pass per chunk of bands ([`sylva_render::RenderSpec::band_chunks`]).
        match spec
            .band_chunks()
            .iter()
            .map(|chunk| Pass::new(scene, chunk))
            .collect::<std::result::Result<Vec<_>, _>>()
        {
            Ok(passes) => match passes.first().map(|p| self.wrap_budget(p)) {
                Some(d) if !d.is_empty() => Err(Error::Invalid(Diagnostics(d))),
                _ => Ok(passes),
            },
            Err(sylva_render::Error::Sensor {
                sensor,
                field,
                message,
            }) => {
                let path = self.sensor_field_key(&sensor, field);
                Err(Error::Invalid(Diagnostics(vec![Diagnostic::at_key(
                    &self.file,
                    &self.spans,
                    &path,
                    message,
                )])))
            }
            Err(e) => Err(Error::Render(e)),
        }
    }

    /// What the periodic wrap budget ([`sylva_optics::boundary::MAX_WRAPS`] side crossings per
    /// ray) cuts in `pass`'s prism: the sun's shadow rays, an orthographic view's primary rays,
    /// or more than [`MAX_CUT_FRACTION`] of the directions surfaces scatter into. A tall prism
    /// over a small tile (crowns lifted far above the ground) needs that many crossings; a cut
    /// ray is declared escaped or lost where it should have met a surface.
    fn wrap_budget(&self, pass: &Pass) -> Vec<Diagnostic> {
        use sylva_optics::boundary::MAX_WRAPS;
        let mut out = Vec::new();
        if !pass.periodic {
            return out;
        }
        let prism = &pass.prism;
        let tall = format!(
            "the scene's prism is {:.0} m tall over a {:.0} × {:.0} m periodic tile",
            prism.z[1] - prism.z[0],
            prism.x[1] - prism.x[0],
            prism.y[1] - prism.y[0]
        );
        let mut diag = |path: String, message: String| {
            let (line, column) = self.spans.locate(&path);
            out.push(Diagnostic {
                file: self.file.clone(),
                line,
                column,
                path,
                message,
            });
        };
        let fix = "widen the tile, or bring the scene's content closer together in height";
        let n = prism.crossings(pass.to_sun);
        if pass.to_sun.z > 0.0 && n > MAX_WRAPS as f64 {
            diag(
                "illumination.sun.zenith".into(),
                format!(
                    "{tall}: the sun's shadow rays cross its sides {n:.0} times, more than the \
                     {MAX_WRAPS} a ray may make (beyond them a ray counts as escaped, so nothing \
                     would be shaded): {fix}, or raise the sun"
                ),
            );
        }
        for v in &pass.views {
            let n = prism.crossings(v.to_sensor);
            if matches!(v.camera, PassCamera::Ortho) && n > MAX_WRAPS as f64 {
                let name = &pass.spec.sensors[v.sensor].name;
                diag(
                    self.sensor_field_key(name, SensorField::ViewZenith),
                    format!(
                        "{tall}: view {} of sensor `{name}` crosses its sides {n:.0} times, more \
                     than the {MAX_WRAPS} a ray may make: {fix}, or view closer to nadir",
                        v.view
                    ),
                );
                break;
            }
        }
        let f = prism.cut_fraction();
        if f > MAX_CUT_FRACTION {
            diag(
                "scene.extent".into(),
                format!(
                    "{tall}: rays scattered within {:.2}° of the horizontal cross its sides more \
                     than the {MAX_WRAPS} times a ray may make and are cut ({:.2} % of diffuse \
                     directions, more than {} %): {fix}",
                    90.0 - f.sqrt().acos().to_degrees(),
                    100.0 * f,
                    100.0 * MAX_CUT_FRACTION
                ),
            );
        }
        out
    }

    /// The key path of `field` of sensor `name` in the file: the first of the field's keys
    /// given in the sensor's kind block or at the sensor's level, else the kind block, else
    /// the sensor.
    fn sensor_field_key(&self, name: &str, field: SensorField) -> String {
        let base = format!("sensors.{name}");
        let kinds: &[&str] = match self
            .sensors
            .iter()
            .find(|s| s.name == name)
            .map(|s| &s.kind)
        {
            Some(SensorKind::Orthographic { .. }) => {
                &["orthographic", "principal_plane", "zenith_sweep"]
            }
            Some(SensorKind::Perspective { .. }) => &["perspective"],
            Some(SensorKind::Fisheye { .. }) => &["fisheye"],
            Some(SensorKind::Brf { .. }) => &["brf"],
            None => &[],
        };
        let block = kinds
            .iter()
            .map(|k| format!("{base}.{k}"))
            .find(|k| self.spans.contains(k));
        for key in field_keys(field) {
            for parent in block.iter().chain(std::iter::once(&base)) {
                let p = format!("{parent}.{key}");
                if self.spans.contains(&p) {
                    return p;
                }
            }
        }
        block.unwrap_or(base)
    }
}
