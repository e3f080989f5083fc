//! End-to-end tests of what a new user meets in the first hour (issue 19): the modes of output
//! files under the umask, progress lines when standard error is not a terminal, standard errors
//! at one sample per pixel, and a scene file rendered with an experiment it did not come from.

mod util;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use util::*;

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Every plain file under `dir`, recursively.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.expect("entry").path();
        if p.is_dir() {
            out.extend(files(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// Runs `script` with `sh` under `umask`, from the repository root, with `$SYLVA` the binary.
fn sh_with_umask(umask: &str, script: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("umask {umask} && {script}"))
        .env("SYLVA", env!("CARGO_BIN_EXE_sylva"))
        .current_dir(root())
        .output()
        .expect("sh runs")
}

/// Every kind of output file (EXR, PNG, CSV, JSON, GLB, the sweep's CSV, Parquet and done file,
/// OBJ and MTL) gets 0666 less the umask: 0644 under 022, 0600 under 077, never the temporary
/// file's 0600 whatever the umask.
#[cfg(unix)]
#[test]
fn output_files_get_the_mode_the_umask_gives() {
    use std::os::unix::fs::PermissionsExt;
    for (umask, want) in [("022", 0o644), ("077", 0o600)] {
        let dir = tempfile::tempdir().expect("tempdir");
        let d = dir.path();
        let script = format!(
            "\"$SYLVA\" run scenes/validation/lambertian-plane.yaml --backend cpu --spp 2 -q \
               --output {run} && \
             \"$SYLVA\" generate scenes/validation/lambertian-plane.yaml -o {glb} && \
             \"$SYLVA\" sweep scenes/sweeps/lambertian-grid.yaml --backend cpu --spp 1 -q \
               --output {sweep} && \
             \"$SYLVA\" tree -o {obj} --lai 0.5",
            run = s(&d.join("run")),
            glb = s(&d.join("scene/scene.glb")),
            sweep = s(&d.join("sweep")),
            obj = s(&d.join("t.obj")),
        );
        let out = sh_with_umask(umask, &script);
        ok(&out);
        let all = files(d);
        for ext in ["exr", "png", "csv", "json", "glb", "parquet", "obj", "mtl"] {
            assert!(
                all.iter().any(|p| p.extension().is_some_and(|e| e == ext)),
                "no .{ext} file written: {all:?}"
            );
        }
        for p in &all {
            let mode = std::fs::metadata(p).expect("stat").permissions().mode() & 0o777;
            assert_eq!(
                mode,
                want,
                "{} has mode {mode:o} under umask {umask}",
                p.display()
            );
        }
    }
}

/// A progress line of a sweep as docs/SWEEPS.md shows it: `17/100 points, 3.40 points/s,
/// ETA 24 s`; returns (done, total).
fn sweep_line(line: &str) -> Option<(usize, usize)> {
    let (count, rest) = line.split_once(" points, ")?;
    let (done, total) = count.split_once('/')?;
    let (rate, eta) = rest.split_once(" points/s, ")?;
    let decimals = rate.split_once('.')?.1;
    (rate.parse::<f64>().is_ok() && decimals.len() == 2 && eta.starts_with("ETA ")).then_some(())?;
    Some((done.parse().ok()?, total.parse().ok()?))
}

#[test]
fn a_sweep_through_a_pipe_prints_progress_lines_and_none_with_progress_none() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |extra: &[&str], out: &str| {
        let o = dir.path().join(out);
        let mut args = vec![
            "sweep",
            "scenes/sweeps/lambertian-grid.yaml",
            "--backend",
            "cpu",
            "--spp",
            "1",
            "--output",
            s(&o),
        ];
        args.extend(extra);
        // `output()` pipes standard error: not a terminal, so `auto` means lines.
        let res = sylva(&args);
        ok(&res);
        stderr(&res)
    };
    let text = run(&[], "auto");
    let lines: Vec<(usize, usize)> = text.lines().filter_map(sweep_line).collect();
    // lambertian-grid has 4 × 3 × 2 = 24 points: the first and the last are always printed,
    // and every tenth at most adds one between (timing decides no more than that).
    assert!(lines.len() >= 2 && lines.len() <= 24, "{text}");
    assert_eq!(lines.first(), Some(&(1, 24)), "{text}");
    assert_eq!(lines.last(), Some(&(24, 24)), "{text}");
    assert!(lines.windows(2).all(|w| w[0].0 < w[1].0), "{text}");
    let forced = run(&["--progress", "lines", "--no-resume"], "lines");
    assert_eq!(
        forced.lines().filter_map(sweep_line).next_back(),
        Some((24, 24)),
        "{forced}"
    );
    for quiet in [&["--progress", "none"][..], &["-q"][..]] {
        let text = run(quiet, "none");
        assert!(
            !text
                .lines()
                .any(|l| sweep_line(l).is_some() || l.contains("ETA")),
            "{quiet:?} printed progress: {text}"
        );
    }
}

#[test]
fn a_render_through_a_pipe_prints_its_first_and_last_progress_lines() {
    let dir = tempfile::tempdir().expect("tempdir");
    let res = sylva(&[
        "run",
        "scenes/validation/lambertian-plane.yaml",
        "--backend",
        "cpu",
        "--spp",
        "2",
        "--output",
        s(&dir.path().join("o")),
    ]);
    ok(&res);
    let text = stderr(&res);
    // `render nadir: 40% (200/500 samples), 0 s, ETA 0 s` per stage: first and last at least.
    let nadir: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("render nadir: ") && l.contains(" samples), "))
        .collect();
    assert!(nadir.len() >= 2, "{text}");
    assert!(nadir.last().expect("a line").contains(": 100% ("), "{text}");
    assert!(nadir.iter().all(|l| l.contains("ETA ")), "{text}");
}

/// The `stderr` column of summary.csv, per row.
fn summary_stderr(dir: &Path) -> Vec<String> {
    let csv = std::fs::read_to_string(dir.join("summary.csv")).expect("summary.csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("sensor,view_zenith,view_azimuth,band,quantity,value,stderr")
    );
    lines
        .map(|l| l.rsplit(',').next().expect("a field").to_string())
        .collect()
}

/// One sample per pixel estimates no variance: every standard error is NaN in summary.csv and
/// `n/a` in the printed summary, never 0; two samples give numbers.
#[test]
fn one_sample_per_pixel_has_no_standard_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |spp: &str| {
        let o = dir.path().join(format!("spp{spp}"));
        let text = ok(&sylva(&[
            "run",
            "scenes/default.yaml",
            "--backend",
            "cpu",
            "--spp",
            spp,
            "-q",
            "--output",
            s(&o),
        ]));
        (o, text)
    };
    let (one, text) = run("1");
    let se = summary_stderr(&one);
    assert!(se.len() > 5, "{se:?}");
    assert!(se.iter().all(|e| e == "NaN"), "{se:?}");
    let printed: Vec<&str> = text.lines().filter(|l| l.contains(" ± ")).collect();
    assert_eq!(printed.len(), se.len(), "{text}");
    assert!(printed.iter().all(|l| l.ends_with("± n/a")), "{text}");
    let (two, text) = run("2");
    let se = summary_stderr(&two);
    assert!(
        se.iter()
            .all(|e| e.parse::<f64>().is_ok_and(|x| x.is_finite() && x > 0.0)),
        "{se:?}"
    );
    assert!(!text.contains("n/a"), "{text}");
}

/// `scenes/validation/periodic-tile.yaml` as experiment `name` with its object named `object`
/// and the leaf's NIR reflectance `nir`, written to `dir/FILE`.
fn tile_experiment(dir: &Path, file: &str, name: &str, object: &str, nir: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenes/validation/periodic-tile.yaml"))
        .expect("periodic-tile.yaml");
    let text = text
        .replace("name: periodic-tile", &format!("name: {name}"))
        .replace("- name: crowns", &format!("- name: {object}"))
        .replace(
            "nir: {reflectance: 0.45,",
            &format!("nir: {{reflectance: {nir},"),
        );
    assert!(text.contains(&format!("name: {object}")) && text.contains(nir));
    let p = dir.join(file);
    std::fs::write(&p, text).expect("write experiment");
    p
}

#[test]
fn a_scene_file_from_another_experiment_is_refused_and_an_edited_one_noted() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let a = tile_experiment(d, "a.yaml", "tile-a", "crowns", "0.45");
    let glb = d.join("a.glb");
    let generated = ok(&sylva(&["generate", s(&a), "-o", s(&glb)]));
    assert!(generated.contains("LAI"), "{generated}");
    let render = |exp: &Path, extra: &[&str]| {
        let mut args = vec![
            "render",
            s(exp),
            "--scene",
            s(&glb),
            "--backend",
            "cpu",
            "--spp",
            "2",
            "-q",
            "--output",
        ];
        let out = d.join("out");
        args.push(s(&out));
        args.extend(extra);
        sylva(&args)
    };

    // Its own experiment: no note at all.
    let same = render(&a, &[]);
    ok(&same);
    assert!(!stderr(&same).contains("warning"), "{}", stderr(&same));

    // Other object names: another experiment's scene, refused, naming both experiments.
    let b = tile_experiment(d, "b.yaml", "tile-b", "trees", "0.45");
    let refused = render(&b, &[]);
    let msg = stderr(&refused);
    assert!(!refused.status.success(), "{msg}");
    for want in [
        "b.yaml:",
        "scene.objects",
        "a.glb",
        "experiment `tile-a` (objects `crowns`)",
        "this experiment `tile-b` (objects `trees`)",
        "--force",
    ] {
        assert!(msg.contains(want), "lacks {want:?}: {msg}");
    }
    assert!(!msg.contains("panicked"), "{msg}");
    // --force renders it, with the note on standard error and in run.json.
    let forced = render(&b, &["--force"]);
    ok(&forced);
    assert!(
        stderr(&forced).contains("warning: --force: the scene file"),
        "{}",
        stderr(&forced)
    );
    let run_json = std::fs::read_to_string(d.join("out/run.json")).expect("run.json");
    assert!(
        run_json.contains("was generated from experiment `tile-a`"),
        "{run_json}"
    );

    // The same objects from an edited file (another NIR reflectance): rendered, with notes
    // that the geometry is as generated and that the scene's materials are used.
    let edited = tile_experiment(d, "a2.yaml", "tile-a", "crowns", "0.4");
    let noted = render(&edited, &[]);
    ok(&noted);
    let msg = stderr(&noted);
    assert!(msg.contains("another version of this experiment"), "{msg}");
    assert!(
        msg.contains("other materials than the experiment (`leaf`)"),
        "{msg}"
    );
}

#[test]
fn run_prints_the_generation_statistics_that_generate_prints() {
    let dir = tempfile::tempdir().expect("tempdir");
    let exp = tile_experiment(dir.path(), "t.yaml", "tile", "crowns", "0.45");
    let generated = ok(&sylva(&[
        "generate",
        s(&exp),
        "-o",
        s(&dir.path().join("t.glb")),
    ]));
    let ran = ok(&sylva(&[
        "run",
        s(&exp),
        "--backend",
        "cpu",
        "--spp",
        "1",
        "-q",
        "--output",
        s(&dir.path().join("o")),
    ]));
    // Every statistics line of `generate` (all but its timing line) appears in `run`'s output.
    let stats: Vec<&str> = generated
        .lines()
        .filter(|l| !l.starts_with("generated in "))
        .collect();
    assert!(stats.len() >= 3, "{generated}");
    assert!(stats.iter().any(|l| l.contains("LAI")), "{generated}");
    for line in stats {
        assert!(ran.contains(line), "`run` lacks {line:?}:\n{ran}");
    }
}
