//! Shared helpers of the fuzz targets: the readers that take a path get the fuzz input through
//! one scratch file per process and target.

use std::path::PathBuf;

/// Writes `data` to this process's scratch file for `target` (extension `ext`, which some
/// readers dispatch on) and returns its path.
pub fn scratch_file(target: &str, ext: &str, data: &[u8]) -> PathBuf {
    let dir = std::env::var_os("SYLVA_FUZZ_TMP")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let path = dir.join(format!("sylva-fuzz-{target}-{}.{ext}", std::process::id()));
    std::fs::write(&path, data).expect("the scratch file is writable");
    path
}

/// The material map the model targets use: the names `leaf` and `bark`.
pub fn materials() -> sylva_gen::model::MaterialMap {
    [("leaf".to_string(), 0u32), ("bark".to_string(), 1u32)].into_iter().collect()
}
