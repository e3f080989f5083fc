//! `shaders/include/layout.glsl` against `sylva_optics::gpu`: every field of every shared struct
//! sits at the same byte offset under GLSL's scalar block layout as in Rust, and each struct has
//! the same size. The GLSL offsets are computed from the field types, not read from comments
//! (the comments are checked too).

use std::mem::{offset_of, size_of};
use sylva_optics::gpu::{GpuCamera, GpuLaunch, GpuMaterial, GpuPass, GpuTriangle};

const LAYOUT: &str = include_str!("../../../shaders/include/layout.glsl");

/// (field, offset, commented offset) of GLSL struct `name`, and its size, in scalar layout.
fn glsl_struct(name: &str) -> (Vec<(String, usize, usize)>, usize) {
    let start = LAYOUT
        .find(&format!("struct {name} {{"))
        .unwrap_or_else(|| panic!("layout.glsl has no struct {name}"));
    let body = &LAYOUT[start..];
    let body = &body[body.find('{').expect("brace") + 1..body.find("};").expect("end")];
    let mut fields = Vec::new();
    let mut offset = 0usize;
    for line in body.lines() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let (decl, comment) = line
            .split_once("//")
            .expect("every field states its offset");
        let decl = decl.trim().trim_end_matches(';');
        let (ty, rest) = decl.split_once(' ').expect("type and name");
        let (field, count) = match rest.split_once('[') {
            Some((f, n)) => {
                assert_eq!(n, "MAX_BANDS]", "{name}.{f}");
                (f.to_string(), sylva_optics::MAX_BANDS)
            }
            None => (rest.to_string(), 1),
        };
        let size = match ty {
            "float" | "uint" => 4,
            "vec2" | "uvec2" => 8,
            "vec3" => 12,
            other => panic!("{name}.{field}: type {other} not handled"),
        } * count;
        let stated: usize = comment
            .split_whitespace()
            .next()
            .and_then(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("{name}.{field}: comment `{comment}` states no offset"));
        fields.push((field, offset, stated));
        offset += size;
    }
    (fields, offset)
}

fn check(name: &str, rust_size: usize, rust: &[(&str, usize)]) {
    let (fields, size) = glsl_struct(name);
    assert_eq!(
        size, rust_size,
        "{name}: GLSL size {size}, Rust {rust_size}"
    );
    for (field, offset, stated) in &fields {
        assert_eq!(
            offset, stated,
            "{name}.{field}: comment says {stated}, layout gives {offset}"
        );
    }
    // Rust fields in order; GLSL may split a Rust padding array into scalars (`_pad0`, ...).
    let glsl: Vec<(&str, usize)> = fields.iter().map(|(f, o, _)| (f.as_str(), *o)).collect();
    for &(field, off) in rust {
        let hit = glsl
            .iter()
            .find(|(f, _)| *f == field || f.starts_with(field));
        let (_, o) = hit.unwrap_or_else(|| panic!("{name}: GLSL lacks field {field}"));
        assert_eq!(*o, off, "{name}.{field}: GLSL offset {o}, Rust {off}");
    }
}

#[test]
fn layout_glsl_matches_sylva_optics_gpu() {
    check(
        "GpuPass",
        size_of::<GpuPass>(),
        &[
            ("sun_irradiance", offset_of!(GpuPass, sun_irradiance)),
            ("sky_radiance", offset_of!(GpuPass, sky_radiance)),
            ("to_sun", offset_of!(GpuPass, to_sun)),
            ("n_bands", offset_of!(GpuPass, n_bands)),
            ("prism_x", offset_of!(GpuPass, prism_x)),
            ("prism_y", offset_of!(GpuPass, prism_y)),
            ("prism_z", offset_of!(GpuPass, prism_z)),
            ("periodic", offset_of!(GpuPass, periodic)),
            ("seed_key", offset_of!(GpuPass, seed_key)),
            ("min_depth", offset_of!(GpuPass, min_depth)),
            ("max_depth", offset_of!(GpuPass, max_depth)),
            ("n_materials", offset_of!(GpuPass, n_materials)),
            ("surround_black", offset_of!(GpuPass, surround_black)),
        ],
    );
    check(
        "GpuLaunch",
        size_of::<GpuLaunch>(),
        &[
            ("grid_x", offset_of!(GpuLaunch, grid_x)),
            ("grid_y", offset_of!(GpuLaunch, grid_y)),
            ("z_ref", offset_of!(GpuLaunch, z_ref)),
            ("width", offset_of!(GpuLaunch, width)),
            ("height", offset_of!(GpuLaunch, height)),
            ("stream", offset_of!(GpuLaunch, stream)),
            ("row0", offset_of!(GpuLaunch, row0)),
            ("sample0", offset_of!(GpuLaunch, sample0)),
            ("samples", offset_of!(GpuLaunch, samples)),
            ("view", offset_of!(GpuLaunch, view)),
        ],
    );
    check(
        "GpuCamera",
        size_of::<GpuCamera>(),
        &[
            ("position", offset_of!(GpuCamera, position)),
            ("kind", offset_of!(GpuCamera, kind)),
            ("forward", offset_of!(GpuCamera, forward)),
            ("tan_half_x", offset_of!(GpuCamera, tan_half_x)),
            ("right", offset_of!(GpuCamera, right)),
            ("tan_half_y", offset_of!(GpuCamera, tan_half_y)),
            ("up", offset_of!(GpuCamera, up)),
            ("half_fov", offset_of!(GpuCamera, half_fov)),
            ("looking_up", offset_of!(GpuCamera, looking_up)),
            ("dir0", offset_of!(GpuCamera, dir0)),
            ("n_dirs", offset_of!(GpuCamera, n_dirs)),
            ("_pad", offset_of!(GpuCamera, _pad)),
        ],
    );
    // The camera kinds are the same numbers on both sides.
    for (name, value) in [
        ("CAMERA_ORTHO", sylva_optics::gpu::CAMERA_ORTHO),
        ("CAMERA_PINHOLE", sylva_optics::gpu::CAMERA_PINHOLE),
        ("CAMERA_FISHEYE", sylva_optics::gpu::CAMERA_FISHEYE),
        ("CAMERA_BRF", sylva_optics::gpu::CAMERA_BRF),
    ] {
        assert!(
            LAYOUT.contains(&format!("#define {name} {value}u")),
            "layout.glsl defines {name} as {value}u"
        );
    }
    check(
        "GpuMaterial",
        size_of::<GpuMaterial>(),
        &[
            ("reflectance", offset_of!(GpuMaterial, reflectance)),
            ("transmittance", offset_of!(GpuMaterial, transmittance)),
            ("emission_sunlit", offset_of!(GpuMaterial, emission_sunlit)),
            ("emission_shaded", offset_of!(GpuMaterial, emission_shaded)),
            ("thin", offset_of!(GpuMaterial, thin)),
            ("_pad", offset_of!(GpuMaterial, _pad)),
        ],
    );
    check(
        "GpuTriangle",
        size_of::<GpuTriangle>(),
        &[
            ("normal", offset_of!(GpuTriangle, normal)),
            ("material", offset_of!(GpuTriangle, material)),
        ],
    );
    // The push constants fit the minimum every device guarantees.
    assert!(size_of::<GpuLaunch>() <= 128);
}
