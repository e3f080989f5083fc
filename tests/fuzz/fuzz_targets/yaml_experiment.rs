//! The experiment loader: YAML syntax, types, the span index and every semantic check.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        // Relative paths resolve into a folder that does not exist: no file is read.
        let _ = sylva_exp::from_str(text, std::path::Path::new("/nonexistent/fuzz.yaml"));
    }
});
