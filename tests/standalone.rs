//! The repository stands alone: no tracked file names a path outside it, and a fresh clone with
//! nothing beside it passes a test that reads the validation data in `tests/data/`.

mod util;

use std::path::Path;
use std::process::Command;
use util::root;

/// A path outside the repository that tracked files once named; spelt in two parts so that this
/// file does not name it.
fn outside_path() -> String {
    ["..", "/shared"].concat()
}

/// Whether git can see the repository's tracked files; without git (a source tarball) the test
/// skips with a message, except in CI, where it fails.
fn git_checkout() -> bool {
    let ok = Command::new("git")
        .args(["rev-parse", "--is-inside-work-tree"])
        .current_dir(root())
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but {} is not a git checkout with git on PATH",
            root().display()
        );
        eprintln!("skipped: not a git checkout, or no git on PATH");
    }
    ok
}

#[test]
fn no_tracked_file_names_a_path_outside_the_repository() {
    if !git_checkout() {
        return;
    }
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root())
        .output()
        .expect("git ls-files runs");
    assert!(out.status.success());
    let needle = outside_path();
    let mut offenders = Vec::new();
    let mut checked = 0;
    for name in out.stdout.split(|b| *b == 0).filter(|n| !n.is_empty()) {
        let name = String::from_utf8_lossy(name).into_owned();
        let Ok(bytes) = std::fs::read(root().join(&name)) else {
            continue; // deleted in the work tree, not yet committed
        };
        checked += 1;
        if bytes.windows(needle.len()).any(|w| w == needle.as_bytes()) {
            offenders.push(name);
        }
    }
    assert!(checked > 100, "only {checked} tracked files were read");
    assert!(
        offenders.is_empty(),
        "tracked files name `{needle}`, which a user's clone does not have: {offenders:?}"
    );
}

#[test]
#[ignore = "slow: clones the repository and builds one crate there (about a minute)"]
fn a_clone_with_nothing_beside_it_passes_a_test_of_the_validation_data() {
    if !git_checkout() {
        return;
    }
    let dir = tempfile::tempdir().expect("temporary folder");
    let clone = dir.path().join("sylva");
    let status = Command::new("git")
        .args(["clone", "--quiet", "--no-hardlinks"])
        .arg(root())
        .arg(&clone)
        .status()
        .expect("git clone runs");
    assert!(status.success(), "git clone failed");
    // Nothing beside the clone: its parent holds only the clone itself.
    let beside: Vec<_> = std::fs::read_dir(dir.path())
        .expect("read the temporary folder")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(beside, vec![std::ffi::OsString::from("sylva")]);
    assert!(!clone.join(outside_path()).exists());
    assert!(
        clone
            .join("tests/data/analytic/planck_band_7p5_14um.csv")
            .is_file(),
        "the clone lacks tests/data (is it committed?)"
    );

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "test",
            "--offline",
            "--locked",
            "-p",
            "sylva-optics",
            "--lib",
            "--",
            "--exact",
            "thermal::tests::band_radiance_matches_the_planck_table",
        ])
        .current_dir(&clone)
        .env("CARGO_TARGET_DIR", dir.path().join("target"))
        .env("CARGO_TERM_COLOR", "never")
        .output()
        .expect("cargo runs in the clone");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "the test failed in the clone:\n{text}"
    );
    assert!(
        text.contains("test result: ok. 1 passed"),
        "the clone ran no test:\n{text}"
    );
    assert!(Path::new(&clone).join("Cargo.lock").is_file());
}
