//! Illumination of reflective bands (PHYSICS.md, "Illumination").
//!
//! Horizontal irradiance above the scene is 1 in every band: the sun gives the direct fraction `f`
//! of it as a collimated beam, the sky the rest as isotropic radiance over the upper hemisphere.

/// Irradiance of the solar beam on a plane normal to it: E_sun = f / cos θs.
pub fn sun_irradiance_normal(direct_fraction: f32, cos_sun_zenith: f32) -> f32 {
    direct_fraction / cos_sun_zenith
}

/// Isotropic sky radiance L_sky = (1 − f) / π.
pub fn sky_radiance(direct_fraction: f32) -> f32 {
    (1.0 - direct_fraction) * std::f32::consts::FRAC_1_PI
}

/// BRF of a mean radiance under unit horizontal irradiance: BRF = π L / E with E = 1.
pub fn brf_from_radiance(radiance: f64) -> f64 {
    std::f64::consts::PI * radiance
}
