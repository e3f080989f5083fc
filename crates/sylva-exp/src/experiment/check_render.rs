//! Checks of the render spec that only the built scene shows (a camera below a DEM ground),
//! reported at the sensor's line.

use crate::error::{Diagnostic, Diagnostics, Error, Result};
use sylva_render::SensorKind;

use super::Experiment;

impl Experiment {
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
