//! The Khronos glTF-Validator accepts Sylva's `.glb` (and its flattened export) with 0 errors.
//!
//! Runs `node scripts/validate-glb.mjs FILE` on a sample scene when Node and the validator
//! package (`npm install --prefix tools/gltf-validator gltf-validator`) are present; otherwise
//! it says so and passes, unless `SYLVA_REQUIRE_GLTF_VALIDATOR=1` (as CI sets), when it fails.
//! `SYLVA_KEEP_SAMPLE_GLB=PATH` keeps a copy of the sample file, to open it in a viewer.

mod common;

use std::path::PathBuf;
use std::process::Command;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Why the validator cannot run here, if it cannot.
fn missing() -> Option<String> {
    match Command::new("node").arg("--version").output() {
        Ok(o) if o.status.success() => {}
        _ => return Some("`node` is not on PATH".into()),
    }
    let package = repo_root().join("tools/gltf-validator/node_modules/gltf-validator");
    (!package.is_dir()).then(|| {
        format!(
            "{} is missing (npm install --prefix tools/gltf-validator gltf-validator)",
            package.display()
        )
    })
}

#[test]
fn khronos_validator_reports_no_errors() {
    if let Some(why) = missing() {
        if std::env::var("SYLVA_REQUIRE_GLTF_VALIDATOR").as_deref() == Ok("1") {
            panic!("SYLVA_REQUIRE_GLTF_VALIDATOR=1 but the glTF validator cannot run: {why}");
        }
        eprintln!("skipping the glTF-Validator check: {why}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sample.glb");
    sylva_scene::glb::write(&common::sample_scene(), &file).unwrap();
    let edge = dir.path().join("edge.glb");
    sylva_scene::glb::write(&common::edge_case_scene(), &edge).unwrap();
    let flat = dir.path().join("flat.glb");
    sylva_scene::glb::write_flattened(&common::sample_scene(), &flat).unwrap();
    if let Ok(keep) = std::env::var("SYLVA_KEEP_SAMPLE_GLB") {
        // For opening the sample in a viewer by hand.
        std::fs::copy(&file, keep).unwrap();
    }
    let out = Command::new("node")
        .arg(repo_root().join("scripts/validate-glb.mjs"))
        .arg(&file)
        .arg(&edge)
        .arg(&flat)
        .output()
        .expect("node runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{text}");
    assert!(out.status.success(), "the validator found errors:\n{text}");
    assert_eq!(text.matches(": 0 errors").count(), 3, "{text}");

    // The check can fail: a file with a wrong POSITION minimum is an error to the validator.
    let bytes = std::fs::read(&file).unwrap();
    let (mut json, bin) = common::split(&bytes);
    json["accessors"][0]["min"][0] = (-100.0).into();
    let bad = dir.path().join("bad.glb");
    std::fs::write(&bad, common::assemble(&json, &bin)).unwrap();
    let out = Command::new("node")
        .arg(repo_root().join("scripts/validate-glb.mjs"))
        .arg(&bad)
        .output()
        .expect("node runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("ACCESSOR_MIN_MISMATCH"), "{text}");
}
