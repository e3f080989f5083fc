//! Resolving the render spec against the built scene: the [`Pass`] the renderer is handed, and
//! the problems that only the scene shows (a camera below a DEM ground) reported at the key of
//! the sensor field that the renderer's structured error names.

use super::Experiment;
use crate::error::{Diagnostic, Diagnostics, Error, Result};
use sylva_render::{Pass, SensorField, SensorKind};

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
            Ok(passes) => Ok(passes),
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
