//! The scene-file reader (`sylva_scene::glb::from_bytes`).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = sylva_scene::glb::from_bytes(data);
});
