//! Interrupted runs: `sylva run` killed with SIGKILL at seeded-random moments leaves its output
//! folder as one whole run or absent, never a part of one (issue 18: the run is written into a
//! hidden staging folder beside it and swapped in, `sylva_atomic::RunFolder`); the staging
//! folder a kill leaves is removed by the next run, which then succeeds and writes the same
//! bytes as an uninterrupted run.
//!
//! Half of the kills fall at uniform moments over a whole run (mostly while rendering); the
//! other half a seeded random delay after the first output file appears in the staging folder,
//! so that they land while files are being written. Kills alternate between a fresh output
//! folder (absent or whole afterwards) and a folder reused across kills (which holds an earlier
//! whole run, so it must still hold one, whole, after every kill).

mod util;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use sylva_exp::atomic::{TEMP_PREFIX, TEMP_SUFFIX};

/// How many times the run is killed (issue 7: at least 20).
const KILLS: usize = 24;
/// Seed of the kill moments.
const SEED: u64 = 0x5EED_0007;

/// A small experiment: several views and bands so that writing takes a while and leaves many
/// files (3 sweep views + 1 nadir, each an EXR and a PNG, plus a thermal picture per view).
const EXPERIMENT: &str = "\
name: interrupt
seed: 5
scene:
  extent: [[0, 12], [0, 12]]
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {sphere: {radius: 1.2}}
        offset: [0, 0, 2.5]
        leaf: {shape: disc, radius: 0.06, lad: spherical}
        lai: 2
        material: leaf
      placement: {random: {count: 6, min_distance: 2.5}}
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}, tir: {emissivity: 0.95}}
    temperature: {sunlit: 315, shaded: 300}
  leaf:
    optics: {red: {reflectance: 0.06, transmittance: 0.03}, nir: {reflectance: 0.45, transmittance: 0.45},
             tir: {reflectance: 0.02, transmittance: 0.01}}
    temperature: 301
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 260}}
illumination:
  sun: {zenith: 35, azimuth: 120}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.1}
    spp: 6
  pp:
    principal_plane: {zeniths: [-40, 40, 40]}
    resolution: 0.2
    spp: 6
output: out
";

/// splitmix64: the seeded stream of kill moments.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn start(exp: &Path, out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(["run", "--backend", "cpu", "-q", "--threads", "2"])
        .arg(exp)
        .arg("--output")
        .arg(out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sylva starts")
}

fn finish(mut child: Child, what: &str) {
    use std::io::Read;
    let status = child.wait().expect("wait");
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    assert!(status.success(), "{what}: sylva run failed: {err}");
}

fn is_temporary(name: &str) -> bool {
    name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX)
}

fn names(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir) {
        Ok(rd) => {
            let mut v: Vec<String> = rd
                .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
        Err(_) => Vec::new(),
    }
}

/// Whether a staging folder beside `out` (`.NAME.sylva-new-*`) holds a file yet.
fn staging_has_files(out: &Path) -> bool {
    let prefix = format!(
        ".{}.sylva-new-",
        out.file_name().expect("name").to_string_lossy()
    );
    names(out.parent().expect("parent"))
        .iter()
        .filter(|n| n.starts_with(&prefix))
        .any(|n| !names(&out.parent().expect("parent").join(n)).is_empty())
}

/// Checks that `dir` is absent or one whole run: every output decodes, `run.json` is there with
/// every file it implies, and nothing else (no temporary, no foreign file). Returns the names.
fn check_folder(dir: &Path, when: &str) -> Vec<String> {
    let mut done = Vec::new();
    for name in names(dir) {
        let path = dir.join(&name);
        let fail = |why: String| -> ! { panic!("{when}: {}: {why}", path.display()) };
        if is_temporary(&name) {
            fail("a temporary inside the output folder: the run was not swapped in whole".into());
        }
        if name.ends_with(".exr") {
            if let Err(e) = exr::prelude::read_all_data_from_file(&path) {
                fail(format!("an incomplete EXR: {e}"));
            }
        } else if name.ends_with(".tif") {
            let bytes = std::fs::read(&path).expect("read");
            let decoded = tiff::decoder::Decoder::new(std::io::Cursor::new(bytes))
                .and_then(|mut d| d.read_image());
            if let Err(e) = decoded {
                fail(format!("an incomplete GeoTIFF: {e}"));
            }
        } else if name.ends_with(".png") {
            let bytes = std::fs::read(&path).expect("read");
            let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
                .read_info()
                .unwrap_or_else(|e| fail(format!("an incomplete PNG: {e}")));
            let mut buf = vec![0; reader.output_buffer_size()];
            if let Err(e) = reader.next_frame(&mut buf) {
                fail(format!("an incomplete PNG: {e}"));
            }
        } else if name == "summary.csv" {
            let text = std::fs::read_to_string(&path).expect("read");
            let mut lines = text.lines();
            assert_eq!(
                lines.next(),
                Some(sylva_exp::summary::SUMMARY_COLUMNS.join(",").as_str()),
                "{when}: summary.csv header"
            );
            let mut rows = 0;
            for l in lines {
                let f: Vec<&str> = l.split(',').collect();
                if f.len() != 7 || f[5].parse::<f64>().is_err() || f[6].parse::<f64>().is_err() {
                    fail(format!("a malformed row `{l}`"));
                }
                rows += 1;
            }
            if rows == 0 || !text.ends_with('\n') {
                fail("an incomplete summary.csv".into());
            }
        } else if name == "run.json" {
            let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).expect("read"))
                .unwrap_or_else(|e| fail(format!("an incomplete run.json: {e}")));
            for f in [
                "summary.csv",
                "nadir.exr",
                "nadir.png",
                "nadir.tif",
                "pp_vz+00.exr",
                "pp_vz-40.exr",
                "pp_vz+40.exr",
                "pp_vz+00.tif",
                "pp_vz-40.tif",
                "pp_vz+40.tif",
            ] {
                assert!(
                    dir.join(f).is_file(),
                    "{when}: run.json is there but {f} is not: {v}"
                );
            }
        } else {
            fail("an unexpected file (not an output of the run)".into());
        }
        done.push(name);
    }
    if !done.is_empty() {
        assert!(
            done.iter().any(|n| n == "run.json"),
            "{when}: outputs without run.json: a part of a run {done:?}"
        );
    }
    done
}

fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    names(dir)
        .into_iter()
        .filter(|n| n != "run.json" && !is_temporary(n))
        .map(|n| {
            let b = std::fs::read(dir.join(&n)).expect("read");
            (n, b)
        })
        .collect()
}

#[test]
fn killed_runs_leave_only_complete_files_and_a_rerun_succeeds() {
    let t0 = Instant::now();
    let tmp = tempfile::tempdir().expect("tempdir");
    let exp = tmp.path().join("interrupt.yaml");
    std::fs::write(&exp, EXPERIMENT).expect("write experiment");

    // The uninterrupted run: its duration spreads the kills, its files are the reference.
    let reference = tmp.path().join("reference");
    let t = Instant::now();
    finish(start(&exp, &reference), "reference run");
    let full = t.elapsed();
    let reference_files = contents(&reference);
    assert!(
        reference_files.len() >= 10,
        "the reference run wrote {:?}",
        reference_files.keys()
    );
    assert!(check_folder(&reference, "reference").contains(&"run.json".to_string()));

    let reused: PathBuf = tmp.path().join("reused");
    finish(start(&exp, &reused), "the reused folder's first run");
    let mut rng = Rng(SEED);
    let mut stats = BTreeMap::<&str, usize>::new();
    for k in 0..KILLS {
        let fresh = k % 2 == 0;
        let out = if fresh {
            tmp.path().join(format!("fresh{k}"))
        } else {
            reused.clone()
        };
        let when_writing = (k / 2) % 2 == 1;
        let mut child = start(&exp, &out);
        let started = Instant::now();
        let (label, deadline) = if when_writing {
            // Wait for the first file to appear in the staging folder, then up to 25 ms more
            // (writing all files takes tens of ms).
            let limit = full * 3 + Duration::from_secs(5);
            while !staging_has_files(&out)
                && started.elapsed() < limit
                && child.try_wait().expect("wait").is_none()
            {
                std::thread::sleep(Duration::from_micros(500));
            }
            (
                "while writing",
                started.elapsed() + Duration::from_secs_f64(0.025 * rng.unit()),
            )
        } else {
            ("anywhere", full.mul_f64(rng.unit()))
        };
        while started.elapsed() < deadline {
            std::thread::sleep(Duration::from_micros(200));
        }
        let finished_first = child.try_wait().expect("wait").is_some();
        let _ = child.kill(); // SIGKILL on Unix
        let _ = child.wait();
        let when = format!(
            "kill {k} ({label}, at {:.3} s, {})",
            deadline.as_secs_f64(),
            out.display()
        );
        let done = check_folder(&out, &when);
        if !fresh {
            assert!(
                !done.is_empty(),
                "{when}: the reused folder lost its earlier run"
            );
        }
        *stats
            .entry(if finished_first {
                "finished before the kill"
            } else if done.is_empty() {
                "left no output"
            } else {
                "left a whole run"
            })
            .or_default() += 1;
        if staging_has_files(&out) {
            *stats.entry("left a staging folder").or_default() += 1;
        }
        // A whole run is the reference's, byte for byte.
        if !done.is_empty() {
            assert_eq!(
                contents(&out),
                reference_files,
                "{when}: the folder's files differ from the uninterrupted run's"
            );
        }
    }
    eprintln!(
        "{KILLS} kills over a {:.2} s run: {stats:?}",
        full.as_secs_f64()
    );

    // The rerun into the reused folder completes, removes the staging folders that kills left
    // beside it and writes the reference's bytes.
    finish(start(&exp, &reused), "rerun");
    let left: Vec<String> = names(tmp.path())
        .into_iter()
        .filter(|n| n.starts_with(".reused.sylva-new-") || n.starts_with(".reused.sylva-old-"))
        .collect();
    assert!(left.is_empty(), "the rerun left staging folders: {left:?}");
    check_folder(&reused, "rerun");
    assert_eq!(
        contents(&reused),
        reference_files,
        "the rerun's files differ from the uninterrupted run's"
    );
    eprintln!("interrupt test took {:.1} s", t0.elapsed().as_secs_f64());
}

#[test]
fn the_next_run_deletes_a_stale_temporary_and_never_replaces_a_folder_of_other_files() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let exp = tmp.path().join("interrupt.yaml");
    // One tiny sensor: this test is about the folder, not the image.
    let small = EXPERIMENT
        .replace("resolution: 0.1}", "resolution: 1}")
        .replace("    resolution: 0.2\n", "    resolution: 2\n");
    std::fs::write(&exp, small).expect("write");
    // A folder that holds only a temporary of an interrupted write: a run's, replaced whole.
    let out = tmp.path().join("out");
    std::fs::create_dir_all(&out).expect("mkdir");
    let stale = out.join(format!("{TEMP_PREFIX}killed{TEMP_SUFFIX}"));
    std::fs::write(&stale, b"half an EXR").expect("write");
    finish(start(&exp, &out), "run");
    assert!(!stale.exists(), "the stale temporary survived the next run");
    assert!(out.join("run.json").is_file());
    // A folder of the user's own files is refused before any work, and left as it was.
    let mine = tmp.path().join("mine");
    std::fs::create_dir_all(&mine).expect("mkdir");
    let user = mine.join("notes.tmp");
    std::fs::write(&user, b"the user's own file").expect("write");
    let child = start(&exp, &mine);
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "a run replaced a folder of other files"
    );
    assert!(
        err.contains("not a Sylva run") && err.contains("notes.tmp"),
        "{err}"
    );
    assert_eq!(names(&mine), ["notes.tmp"]);
}

#[test]
fn a_folder_holds_one_run_one_writer_at_a_time_and_a_path_is_checked_before_any_work() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let small = EXPERIMENT
        .replace("resolution: 0.1}", "resolution: 1}")
        .replace("    resolution: 0.2\n", "    resolution: 2\n");
    let exp = tmp.path().join("interrupt.yaml");
    std::fs::write(&exp, &small).expect("write");
    let out = tmp.path().join("out");
    finish(start(&exp, &out), "first run");
    assert!(out.join("pp_vz+40.exr").is_file());
    // The same folder without the sweep sensor: its files leave with the old run.
    let nadir_only = small[..small.find("  pp:").expect("the sweep sensor")].to_string()
        + &small[small.find("output:").unwrap_or(small.len())..];
    let exp2 = tmp.path().join("nadir-only.yaml");
    std::fs::write(&exp2, nadir_only).expect("write");
    finish(start(&exp2, &out), "second run");
    let left: Vec<String> = names(&out)
        .into_iter()
        .filter(|n| n.starts_with("pp_"))
        .collect();
    assert!(left.is_empty(), "a removed sensor's files stayed: {left:?}");
    assert!(out.join("nadir.exr").is_file() && out.join("run.json").is_file());

    // While another writer holds the folder, a run is refused at once and changes nothing.
    let before = contents(&out);
    let lock = sylva_exp::lock_output(&out).expect("lock");
    let refused = start(&exp, &out).wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "two writers in one folder");
    assert!(
        err.contains("another Sylva run") && err.contains("pid "),
        "{err}"
    );
    drop(lock);
    assert_eq!(contents(&out), before);

    // An output path that is a file, or lies under one, is refused before the scene is built.
    let file = tmp.path().join("a-file");
    std::fs::write(&file, b"x").expect("write");
    for (path, what) in [
        (file.clone(), "exists as a file"),
        (file.join("sub"), "is a file"),
    ] {
        let r = start(&exp, &path).wait_with_output().expect("wait");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            !r.status.success() && err.contains(what),
            "{}: {err}",
            path.display()
        );
        assert!(
            !err.contains("rendering"),
            "refused only after the render: {err}"
        );
    }
}
