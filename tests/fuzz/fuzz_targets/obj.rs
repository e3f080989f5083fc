//! The OBJ reader (tobj, then Sylva's material mapping).
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_gen::model::{load_obj, NameSource};

fuzz_target!(|data: &[u8]| {
    let path = sylva_fuzz::scratch_file("obj", "obj", data);
    let map = sylva_fuzz::materials();
    let _ = load_obj(&path, &map, NameSource::Group);
});
