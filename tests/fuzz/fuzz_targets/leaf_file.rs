//! The explicit leaf-file reader (plain text; gzip when the input starts with the gzip magic).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let ext = if data.starts_with(&[0x1f, 0x8b]) { "def.gz" } else { "def" };
    let path = sylva_fuzz::scratch_file("leaf_file", ext, data);
    let _ = sylva_gen::leaf_cloud::from_leaf_file(&path, [0.0, 0.0, 1.0], 0);
});
