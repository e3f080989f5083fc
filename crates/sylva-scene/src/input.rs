//! The one rule for reading an input file: a regular file, read up to a documented size.
//!
//! Every reader of user files (the experiment YAML, OBJ and glTF models, tree lists, DEMs,
//! grammars, leaf files, scene files) reads through [`read_capped`] or [`read_text_capped`] with
//! one of the caps below, so that a directory, a device (`/dev/zero`), a FIFO or a file far
//! larger than any real input is refused with a clear message before memory is taken for it.
//! The caps are generous for real inputs and keep the worst case within a 16 GiB machine
//! (docs/ROBUSTNESS.md, "Resource budgets").

use std::io::Read;
use std::path::Path;

/// One mebibyte.
const MIB: u64 = 1 << 20;

/// The experiment YAML (and a sweep's YAML): 16 MiB, a thousand times a large experiment.
pub const MAX_YAML_BYTES: u64 = 16 * MIB;
/// An L-system grammar: 4 MiB.
pub const MAX_GRAMMAR_BYTES: u64 = 4 * MIB;
/// A tree list (CSV, LESS, DART): 1 GiB, about 3·10⁷ rows of `x,y,scale`, above the default
/// instance budget.
pub const MAX_TREE_LIST_BYTES: u64 = 1024 * MIB;
/// A text DEM (`.asc`, `.xyz`): 1 GiB, the default DEM cell budget at about 40 bytes a cell.
pub const MAX_DEM_TEXT_BYTES: u64 = 1024 * MIB;
/// A GeoTIFF DEM: 1 GiB (the default DEM cell budget as uncompressed f64 is 200 MB).
pub const MAX_DEM_TIFF_BYTES: u64 = 1024 * MIB;
/// An OBJ model (with its `.mtl`): 1 GiB, about 2·10⁷ triangles of text.
pub const MAX_OBJ_BYTES: u64 = 1024 * MIB;
/// A glTF model: its `.gltf` JSON or `.glb`, and each external buffer: 1 GiB.
pub const MAX_GLTF_BYTES: u64 = 1024 * MIB;
/// A leaf file (after gzip decompression, when it is compressed): 2 GiB, about 5·10⁷ leaves
/// of text, the per-cloud leaf budget.
pub const MAX_LEAF_FILE_BYTES: u64 = 2048 * MIB;
/// A Sylva scene file (`.glb`): 4 GiB.
pub const MAX_SCENE_BYTES: u64 = 4096 * MIB;

/// Checks that `path` names a regular file (following links) of at most `cap` bytes, and
/// returns its length.
///
/// # Errors
/// An [`std::io::Error`] whose message says what the path is instead: missing (the system's
/// message), `is a directory, not a file`, `is not a regular file (a device, FIFO or socket)`,
/// or `is N MiB, larger than the N MiB an input of this kind may be`.
pub fn check_file(path: &Path, cap: u64) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if meta.is_dir() {
        return Err(std::io::Error::other("is a directory, not a file"));
    }
    if !meta.is_file() {
        return Err(std::io::Error::other(
            "is not a regular file (a device, FIFO or socket); give a file",
        ));
    }
    if meta.len() > cap {
        return Err(too_large(meta.len(), cap));
    }
    Ok(meta.len())
}

fn too_large(len: u64, cap: u64) -> std::io::Error {
    std::io::Error::other(format!(
        "is {} MiB, larger than the {} MiB an input of this kind may be (docs/ROBUSTNESS.md, \
         \"Resource budgets\")",
        len.div_ceil(MIB),
        cap / MIB
    ))
}

/// Reads the regular file `path` whole, refusing (as [`check_file`]) a directory, a device or
/// a file of more than `cap` bytes, also one that grows past `cap` while it is read.
///
/// # Errors
/// As [`check_file`], and the system's read errors.
pub fn read_capped(path: &Path, cap: u64) -> std::io::Result<Vec<u8>> {
    let len = check_file(path, cap)?;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.take(cap.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(too_large(bytes.len() as u64, cap));
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text.
///
/// # Errors
/// As [`read_capped`], and text that is not UTF-8 ([`std::io::ErrorKind::InvalidData`], with
/// the line of the first bad byte).
pub fn read_text_capped(path: &Path, cap: u64) -> std::io::Result<String> {
    let bytes = read_capped(path, cap)?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("line {line}: not UTF-8 text ({})", e.utf8_error()),
        )
    })
}

/// Opens the regular file `path` for streaming, refusing (as [`check_file`]) a directory, a
/// device or a file of more than `cap` bytes; reads stop at `cap` + 1 bytes.
///
/// # Errors
/// As [`check_file`].
pub fn open_capped(path: &Path, cap: u64) -> std::io::Result<std::io::Take<std::fs::File>> {
    check_file(path, cap)?;
    Ok(std::fs::File::open(path)?.take(cap.saturating_add(1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directories_devices_and_large_files_are_named() {
        let dir = tempfile::tempdir().expect("tempdir");
        let e = read_capped(dir.path(), 10).unwrap_err().to_string();
        assert_eq!(e, "is a directory, not a file");
        let e = read_capped(Path::new("/dev/zero"), 10)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("is not a regular file"), "{e}");
        let f = dir.path().join("a.txt");
        std::fs::write(&f, vec![b'x'; 3 * MIB as usize]).expect("write");
        let e = read_capped(&f, 2 * MIB).unwrap_err().to_string();
        assert!(e.starts_with("is 3 MiB, larger than the 2 MiB"), "{e}");
        assert_eq!(read_capped(&f, 3 * MIB).expect("fits").len(), 3 << 20);
        std::fs::write(&f, b"ok\n\xff").expect("write");
        let e = read_text_capped(&f, 10).unwrap_err().to_string();
        assert!(e.starts_with("line 2: not UTF-8"), "{e}");
        let missing = read_capped(&dir.path().join("none"), 10).unwrap_err();
        assert_eq!(missing.kind(), std::io::ErrorKind::NotFound);
    }
}
