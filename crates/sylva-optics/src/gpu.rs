//! `#[repr(C)]` structs shared with the shaders, mirrored field for field by
//! `shaders/include/layout.glsl` (scalar block layout: every field at its natural 4-byte
//! alignment, no implicit padding; explicit `_pad` fields keep sizes multiples of 16 bytes).
//!
//! Tests in this module pin `size_of` and every `offset_of!`; the GLSL side states the same
//! offsets in comments, so a change to one side without the other fails here first.

use crate::MAX_BANDS;
use bytemuck::{Pod, Zeroable};

/// Per-pass constants (one storage buffer): illumination, boundary, seeds and depths.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPass {
    /// E_sun,b: solar irradiance normal to the beam per band (0 in thermal bands).
    pub sun_irradiance: [f32; MAX_BANDS],
    /// Radiance added by a path escaping upward per band.
    pub sky_radiance: [f32; MAX_BANDS],
    /// Unit direction toward the sun.
    pub to_sun: [f32; 3],
    /// Bands in the pass (1 to MAX_BANDS).
    pub n_bands: u32,
    /// The prism's west and east faces.
    pub prism_x: [f32; 2],
    /// The prism's south and north faces.
    pub prism_y: [f32; 2],
    /// The prism's bottom and top.
    pub prism_z: [f32; 2],
    /// 1 for the periodic boundary, 0 for open.
    pub periodic: u32,
    /// 32-bit key of the experiment seed (`rng::seed_key`).
    pub seed_key: u32,
    /// Russian roulette starts after this depth.
    pub min_depth: u32,
    /// Hard maximum of path vertices.
    pub max_depth: u32,
    /// Materials in the material buffer.
    pub n_materials: u32,
    /// 1: a primary ray that meets no surface counts radiance 0 (a black surround), 0: its
    /// pixel is no-data.
    pub surround_black: u32,
}

/// Per-launch constants (push constants): the views' grid and the block of rows and samples.
///
/// A launch covers `width` × rows × views invocations: launch depth z is view `view + z`,
/// whose random stream is `stream + z`, direction `directions[view + z]` and sums block z
/// (the views of one launch are consecutive views of one image sensor, on one grid).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuLaunch {
    /// Footprint west and east edges (m).
    pub grid_x: [f32; 2],
    /// Footprint south and north edges (m).
    pub grid_y: [f32; 2],
    /// Height of the reference plane (m).
    pub z_ref: f32,
    /// Image columns.
    pub width: u32,
    /// Image rows.
    pub height: u32,
    /// Random stream id of the launch's first view (sensor << 16 | view).
    pub stream: u32,
    /// First image row of this launch (launch row y is image row `row0 + y`).
    pub row0: u32,
    /// First sample index of this launch.
    pub sample0: u32,
    /// Samples per pixel in this launch.
    pub samples: u32,
    /// Index of the launch's first view's [`GpuCamera`] in the camera buffer.
    pub view: u32,
}

/// [`GpuCamera::kind`] of an orthographic view.
pub const CAMERA_ORTHO: u32 = 0;
/// [`GpuCamera::kind`] of a pinhole (perspective) camera.
pub const CAMERA_PINHOLE: u32 = 1;
/// [`GpuCamera::kind`] of a fisheye camera.
pub const CAMERA_FISHEYE: u32 = 2;
/// [`GpuCamera::kind`] of a directional-BRF sensor (all its directions in one launch).
pub const CAMERA_BRF: u32 = 3;

/// How a view's samples start (one storage-buffer entry per view of the pass; the launch's
/// [`GpuLaunch::view`] picks it). The fields of `sylva_optics::sensor::Pinhole` and `Fisheye`;
/// an orthographic view uses none of them, a directional-BRF sensor only `dir0` and `n_dirs`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuCamera {
    /// Centre of projection (m), pinhole and fisheye.
    pub position: [f32; 3],
    /// [`CAMERA_ORTHO`], [`CAMERA_PINHOLE`], [`CAMERA_FISHEYE`] or [`CAMERA_BRF`].
    pub kind: u32,
    /// Pinhole: unit look direction.
    pub forward: [f32; 3],
    /// Pinhole: tan(horizontal field of view / 2).
    pub tan_half_x: f32,
    /// Pinhole: unit image-plane x axis.
    pub right: [f32; 3],
    /// Pinhole: tan(vertical field of view / 2).
    pub tan_half_y: f32,
    /// Pinhole: unit image-plane y axis.
    pub up: [f32; 3],
    /// Fisheye: half the field of view (radians).
    pub half_fov: f32,
    /// Fisheye: 1 looking up (+z), 0 looking down.
    pub looking_up: u32,
    /// Directional BRF: index of the first direction in the direction buffer.
    pub dir0: u32,
    /// Directional BRF: number of directions (the sensor's views).
    pub n_dirs: u32,
    /// Padding to a multiple of 16 bytes.
    pub _pad: u32,
}

/// A material's numbers for the pass (`sylva_render::PassMaterial`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// ρ per band.
    pub reflectance: [f32; MAX_BANDS],
    /// τ per band.
    pub transmittance: [f32; MAX_BANDS],
    /// ε_b · L_b(T_sunlit) per band.
    pub emission_sunlit: [f32; MAX_BANDS],
    /// ε_b · L_b(T_shaded) per band.
    pub emission_shaded: [f32; MAX_BANDS],
    /// 1 when the material transmits in some band (lit from either face).
    pub thin: u32,
    /// Padding to a multiple of 16 bytes.
    pub _pad: [u32; 3],
}

/// One triangle of a unique mesh: its object-frame geometric normal and its material.
///
/// The triangles of all unique meshes are concatenated; an instance's custom index is the
/// offset of its mesh's first triangle, so triangle `custom_index + primitive_id` is the hit.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    /// Unit geometric normal (b − a) × (c − a), normalised, in the mesh frame.
    pub normal: [f32; 3],
    /// Index into the material buffer.
    pub material: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn pass_layout_matches_layout_glsl() {
        assert_eq!(size_of::<GpuPass>(), 128);
        assert_eq!(offset_of!(GpuPass, sun_irradiance), 0);
        assert_eq!(offset_of!(GpuPass, sky_radiance), 32);
        assert_eq!(offset_of!(GpuPass, to_sun), 64);
        assert_eq!(offset_of!(GpuPass, n_bands), 76);
        assert_eq!(offset_of!(GpuPass, prism_x), 80);
        assert_eq!(offset_of!(GpuPass, prism_y), 88);
        assert_eq!(offset_of!(GpuPass, prism_z), 96);
        assert_eq!(offset_of!(GpuPass, periodic), 104);
        assert_eq!(offset_of!(GpuPass, seed_key), 108);
        assert_eq!(offset_of!(GpuPass, min_depth), 112);
        assert_eq!(offset_of!(GpuPass, max_depth), 116);
        assert_eq!(offset_of!(GpuPass, n_materials), 120);
        assert_eq!(offset_of!(GpuPass, surround_black), 124);
    }

    #[test]
    fn launch_layout_matches_layout_glsl() {
        assert_eq!(size_of::<GpuLaunch>(), 48);
        assert_eq!(offset_of!(GpuLaunch, grid_x), 0);
        assert_eq!(offset_of!(GpuLaunch, grid_y), 8);
        assert_eq!(offset_of!(GpuLaunch, z_ref), 16);
        assert_eq!(offset_of!(GpuLaunch, width), 20);
        assert_eq!(offset_of!(GpuLaunch, height), 24);
        assert_eq!(offset_of!(GpuLaunch, stream), 28);
        assert_eq!(offset_of!(GpuLaunch, row0), 32);
        assert_eq!(offset_of!(GpuLaunch, sample0), 36);
        assert_eq!(offset_of!(GpuLaunch, samples), 40);
        assert_eq!(offset_of!(GpuLaunch, view), 44);
    }

    #[test]
    fn camera_layout_matches_layout_glsl() {
        assert_eq!(size_of::<GpuCamera>(), 80);
        assert_eq!(offset_of!(GpuCamera, position), 0);
        assert_eq!(offset_of!(GpuCamera, kind), 12);
        assert_eq!(offset_of!(GpuCamera, forward), 16);
        assert_eq!(offset_of!(GpuCamera, tan_half_x), 28);
        assert_eq!(offset_of!(GpuCamera, right), 32);
        assert_eq!(offset_of!(GpuCamera, tan_half_y), 44);
        assert_eq!(offset_of!(GpuCamera, up), 48);
        assert_eq!(offset_of!(GpuCamera, half_fov), 60);
        assert_eq!(offset_of!(GpuCamera, looking_up), 64);
        assert_eq!(offset_of!(GpuCamera, dir0), 68);
        assert_eq!(offset_of!(GpuCamera, n_dirs), 72);
        assert_eq!(offset_of!(GpuCamera, _pad), 76);
    }

    #[test]
    fn material_layout_matches_layout_glsl() {
        assert_eq!(size_of::<GpuMaterial>(), 144);
        assert_eq!(offset_of!(GpuMaterial, reflectance), 0);
        assert_eq!(offset_of!(GpuMaterial, transmittance), 32);
        assert_eq!(offset_of!(GpuMaterial, emission_sunlit), 64);
        assert_eq!(offset_of!(GpuMaterial, emission_shaded), 96);
        assert_eq!(offset_of!(GpuMaterial, thin), 128);
        assert_eq!(offset_of!(GpuMaterial, _pad), 132);
    }

    #[test]
    fn triangle_layout_matches_layout_glsl() {
        assert_eq!(size_of::<GpuTriangle>(), 16);
        assert_eq!(offset_of!(GpuTriangle, normal), 0);
        assert_eq!(offset_of!(GpuTriangle, material), 12);
    }
}
