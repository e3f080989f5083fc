//! The glTF/glb model reader (`sylva_gen::model::load_gltf`).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_gen::model::{load_gltf, NameSource};

fuzz_target!(|data: &[u8]| {
    let ext = if data.starts_with(b"glTF") { "glb" } else { "gltf" };
    let path = sylva_fuzz::scratch_file("gltf", ext, data);
    let map = sylva_fuzz::materials();
    let _ = load_gltf(&path, &map, NameSource::Material, true);
});
