//! Materials: per-band optics and the temperatures of thermal bands.

use std::collections::BTreeMap;
use sylva_optics::surface::Optics;

/// Sunlit and shaded temperatures of a material (K), for thermal bands (PHYSICS.md, "Thermal
/// bands").
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Temperature {
    /// Temperature of sunlit points (K).
    pub sunlit_k: f64,
    /// Temperature of shaded points (K).
    pub shaded_k: f64,
}

/// A named material: reflectance and transmittance per band name, and optional temperatures.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Material {
    /// The name used in experiments and in the scene file.
    pub name: String,
    /// Optics per band name (ρ, τ ≥ 0, ρ + τ ≤ 1, checked by [`Material::validate`]).
    pub optics: BTreeMap<String, Optics>,
    /// Temperatures for thermal bands; `None` when the material has none.
    pub temperature: Option<Temperature>,
}

impl Material {
    /// Whether the material transmits in any band: thin materials are lit from either face.
    pub fn is_thin(&self) -> bool {
        self.optics.values().any(|o| o.transmittance > 0.0)
    }

    /// Checks ρ, τ ≥ 0, ρ + τ ≤ 1 and finiteness in every band; the message names the band.
    pub fn validate(&self) -> std::result::Result<(), String> {
        for (band, o) in &self.optics {
            let (r, t) = (o.reflectance, o.transmittance);
            if !r.is_finite() || !t.is_finite() {
                return Err(format!(
                    "material `{}` band `{band}`: optics must be finite",
                    self.name
                ));
            }
            if r < 0.0 || t < 0.0 {
                return Err(format!(
                    "material `{}` band `{band}`: negative reflectance or transmittance",
                    self.name
                ));
            }
            if r + t > 1.0 + 1e-6 {
                return Err(format!(
                    "material `{}` band `{band}`: reflectance + transmittance = {} exceeds 1",
                    self.name,
                    r + t
                ));
            }
        }
        Ok(())
    }
}
