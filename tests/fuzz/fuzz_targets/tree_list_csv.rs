//! The CSV tree-list reader.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = sylva_fuzz::scratch_file("tree_list_csv", "csv", data);
    let _ = sylva_gen::placement::from_csv(&path);
});
