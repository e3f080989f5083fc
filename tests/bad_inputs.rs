//! The bad-input corpus (`tests/bad_inputs/CASE/`): every case must be refused with a clear
//! error, never a panic, a crash, a hang or silence.
//!
//! Each case is a folder holding the input files and `expected.txt`:
//!
//! ```text
//! # what the case is (comment lines start with #)
//! command: validate              # or: generate | run [ARGS] | render [ARGS] | reader KIND FILE
//! names: FILE                    # optional: the file the error must name (default below)
//! line: FILE                     # optional: the error must give FILE:LINE
//! some text the error must contain
//! more text it must contain
//! ```
//!
//! CLI commands run the `sylva` binary in the case folder on `experiment.yaml` (`run` and
//! `render` with `--backend cpu -q --output TMP`, `generate` with `-o TMP/scene.glb`); their
//! error must name `experiment.yaml` unless `names:` says otherwise. `reader KIND FILE` calls a
//! `sylva_gen` reader (`obj`, `gltf`, `lsystem`) directly, without the experiment layer: this
//! test binary re-runs itself as a child (`reader_child`), so a crash or stack overflow there
//! fails the case instead of the whole test; its error must name
//! FILE. Every case must exit non-zero within [`CASE_TIMEOUT`], print every expected line, and
//! print neither `panicked`, `internal error` nor `overflowed its stack`.
//!
//! `BAD_INPUTS_ONLY=substr` runs only the matching cases; `BAD_INPUTS_SHOW=1` prints every
//! case's output.

mod util;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Longest time one case may take before it counts as a hang.
const CASE_TIMEOUT: Duration = Duration::from_secs(20);
/// The corpus must hold at least this many cases (issue 7).
const MIN_CASES: usize = 40;
/// The environment variable that makes this binary a reader child.
const CHILD_ENV: &str = "SYLVA_BAD_INPUT_READER";

fn corpus_dir() -> PathBuf {
    util::root().join("tests/bad_inputs")
}

/// One parsed `expected.txt`.
#[derive(Debug)]
struct Case {
    name: String,
    dir: PathBuf,
    command: Vec<String>,
    names: String,
    line: Option<String>,
    expected: Vec<String>,
}

fn parse_case(dir: &Path) -> Result<Case, String> {
    let name = dir
        .file_name()
        .expect("a case folder")
        .to_string_lossy()
        .into_owned();
    let file = dir.join("expected.txt");
    let text = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
    let mut command = vec!["validate".to_string()];
    let mut names = None;
    let mut line = None;
    let mut expected = Vec::new();
    for l in text.lines() {
        let l = l.trim_end();
        if l.trim().is_empty() || l.starts_with('#') {
            continue;
        }
        if let Some(c) = l.strip_prefix("command:") {
            command = c.split_whitespace().map(str::to_string).collect();
        } else if let Some(n) = l.strip_prefix("names:") {
            names = Some(n.trim().to_string());
        } else if let Some(n) = l.strip_prefix("line:") {
            line = Some(n.trim().to_string());
        } else {
            expected.push(l.to_string());
        }
    }
    if command.is_empty() {
        return Err(format!("{}: empty command", file.display()));
    }
    if expected.is_empty() {
        return Err(format!("{}: no expected text", file.display()));
    }
    let default_name = if command[0] == "reader" {
        command
            .get(2)
            .cloned()
            .ok_or_else(|| format!("{}: `reader KIND FILE`", file.display()))?
    } else {
        "experiment.yaml".to_string()
    };
    Ok(Case {
        name,
        dir: dir.to_path_buf(),
        command,
        names: names.unwrap_or(default_name),
        line,
        expected,
    })
}

fn all_cases() -> Vec<Case> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("tests/bad_inputs exists")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    dirs.iter()
        .map(|d| parse_case(d).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

/// What a case printed and how it ended.
struct Outcome {
    /// Exit code; `None` when killed by a signal (a crash) or by the timeout.
    code: Option<i32>,
    timed_out: bool,
    text: String,
    seconds: f64,
}

/// Runs `cmd` with its output in files (no pipe can fill up), killing it after the timeout.
fn run_with_timeout(mut cmd: Command, scratch: &Path) -> Outcome {
    let out_path = scratch.join("stdout.txt");
    let err_path = scratch.join("stderr.txt");
    let out = std::fs::File::create(&out_path).expect("stdout file");
    let err = std::fs::File::create(&err_path).expect("stderr file");
    cmd.stdin(Stdio::null()).stdout(out).stderr(err);
    let t = Instant::now();
    let mut child = cmd.spawn().expect("the command starts");
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if t.elapsed() > CASE_TIMEOUT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait after kill");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
    Outcome {
        code: if timed_out { None } else { status.code() },
        timed_out,
        text: format!(
            "{stderr}{}{stdout}",
            if stdout.is_empty() {
                ""
            } else {
                "\n--- stdout ---\n"
            }
        ),
        seconds: t.elapsed().as_secs_f64(),
    }
}

fn run_case(case: &Case) -> Outcome {
    let scratch = tempfile::tempdir().expect("tempdir");
    let out_dir = scratch.path().join("out");
    let cmd = if case.command[0] == "reader" {
        let mut c = Command::new(std::env::current_exe().expect("the test binary"));
        c.args([
            "reader_child",
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
            "-q",
        ]);
        c.env(
            CHILD_ENV,
            format!(
                "{}\t{}",
                case.command[1],
                case.dir.join(&case.command[2]).display()
            ),
        );
        c
    } else {
        let mut c = Command::new(env!("CARGO_BIN_EXE_sylva"));
        c.arg(&case.command[0]).arg("experiment.yaml");
        match case.command[0].as_str() {
            "generate" => {
                c.arg("-o").arg(out_dir.join("scene.glb"));
            }
            "run" | "render" => {
                c.args(["--backend", "cpu", "-q", "--output"]).arg(&out_dir);
            }
            _ => {}
        }
        c.args(&case.command[1..]);
        c.env_remove("RUST_BACKTRACE");
        c
    };
    let mut cmd = cmd;
    cmd.current_dir(&case.dir);
    run_with_timeout(cmd, scratch.path())
}

/// Whether `text` holds `name:` directly followed by a digit (a line number).
fn has_line(text: &str, name: &str) -> bool {
    let pat = format!("{name}:");
    text.match_indices(&pat)
        .any(|(i, _)| text[i + pat.len()..].starts_with(|c: char| c.is_ascii_digit()))
}

/// Everything wrong with a case's outcome (empty when it passes).
fn judge(case: &Case, o: &Outcome) -> Vec<String> {
    let mut why = Vec::new();
    if o.timed_out {
        why.push(format!(
            "did not finish within {} s (a hang or a runaway allocation)",
            CASE_TIMEOUT.as_secs()
        ));
    } else {
        match o.code {
            Some(0) => why.push("exited 0: the bad input was accepted".into()),
            Some(_) => {}
            None => why.push("killed by a signal (abort, stack overflow or out of memory)".into()),
        }
    }
    for bad in [
        "panicked",
        "internal error",
        "overflowed its stack",
        "memory allocation of",
    ] {
        if o.text.contains(bad) {
            why.push(format!("printed `{bad}`"));
        }
    }
    if !o.text.contains(&case.names) {
        why.push(format!("the error does not name `{}`", case.names));
    }
    if let Some(f) = &case.line {
        if !has_line(&o.text, f) {
            why.push(format!("the error gives no line of `{f}` (`{f}:LINE`)"));
        }
    }
    for e in &case.expected {
        if !o.text.contains(e.as_str()) {
            why.push(format!("missing expected text `{e}`"));
        }
    }
    why
}

#[test]
fn every_bad_input_is_a_clear_error() {
    let only = std::env::var("BAD_INPUTS_ONLY").ok();
    let show = std::env::var_os("BAD_INPUTS_SHOW").is_some();
    let cases: Vec<Case> = all_cases()
        .into_iter()
        .filter(|c| only.as_deref().is_none_or(|o| c.name.contains(o)))
        .collect();
    if only.is_none() {
        assert!(
            cases.len() >= MIN_CASES,
            "only {} cases in tests/bad_inputs (need {MIN_CASES})",
            cases.len()
        );
    }
    let failures = Mutex::new(Vec::new());
    let next = Mutex::new(0usize);
    let t = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = {
                    let mut n = next.lock().expect("lock");
                    *n += 1;
                    *n - 1
                };
                let Some(case) = cases.get(i) else { break };
                let o = run_case(case);
                let why = judge(case, &o);
                let text: String = o.text.chars().take(1500).collect();
                if show || !why.is_empty() {
                    eprintln!(
                        "[{}] {} ({:.2} s, exit {:?})\n{}\n",
                        if why.is_empty() { "ok" } else { "FAIL" },
                        case.name,
                        o.seconds,
                        o.code,
                        text.trim_end()
                    );
                }
                if !why.is_empty() {
                    failures.lock().expect("lock").push(format!(
                        "{}: {}",
                        case.name,
                        why.join("; ")
                    ));
                }
            });
        }
    });
    let mut failures = failures.into_inner().expect("lock");
    failures.sort();
    // Cases listed in KNOWN_BUGS.txt show bugs recorded on issue 7 and not yet fixed: they must
    // still fail (so a fix is noticed and the case leaves the list), and they are reported.
    let known = known_bugs();
    let (still_known, unexpected): (Vec<String>, Vec<String>) =
        failures.into_iter().partition(|f| {
            known
                .iter()
                .any(|k| f.split(':').next() == Some(k.as_str()))
        });
    let fixed: Vec<&String> = known
        .iter()
        .filter(|k| cases.iter().any(|c| &c.name == *k))
        .filter(|k| {
            !still_known
                .iter()
                .any(|f| f.split(':').next() == Some(k.as_str()))
        })
        .collect();
    for f in &still_known {
        eprintln!("known bug (tests/bad_inputs/KNOWN_BUGS.txt), still failing: {f}");
    }
    eprintln!(
        "{} cases in {:.1} s: {} unexpected failures, {} known bugs",
        cases.len(),
        t.elapsed().as_secs_f64(),
        unexpected.len(),
        still_known.len()
    );
    assert!(
        unexpected.is_empty(),
        "{} of {} bad-input cases failed:\n  {}",
        unexpected.len(),
        cases.len(),
        unexpected.join("\n  ")
    );
    assert!(
        fixed.is_empty() || only.is_some(),
        "these known-bug cases now pass: remove them from tests/bad_inputs/KNOWN_BUGS.txt: {fixed:?}"
    );
}

/// Case names of tests/bad_inputs/KNOWN_BUGS.txt (one per line, `#` starts a comment).
fn known_bugs() -> Vec<String> {
    let text = std::fs::read_to_string(corpus_dir().join("KNOWN_BUGS.txt")).unwrap_or_default();
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim().to_string())
        .filter(|l| !l.is_empty())
        .collect()
}

#[test]
fn the_corpus_covers_every_category() {
    let cases = all_cases();
    for prefix in [
        "yaml-",
        "obj-",
        "gltf-",
        "glb-",
        "dem-asc-",
        "dem-xyz-",
        "dem-tiff-",
        "csv-",
        "lsys-",
        "size-",
        "range-",
        "budget-",
        "hang-",
        "empty-",
        "msg-",
    ] {
        let n = cases.iter().filter(|c| c.name.starts_with(prefix)).count();
        assert!(n >= 2, "only {n} cases named {prefix}*");
    }
    // A case without a line requirement must at least name its file; every YAML case gives a line.
    for c in cases.iter().filter(|c| c.name.starts_with("yaml-")) {
        assert!(
            c.line.is_some(),
            "{}: a YAML case must require a line number",
            c.name
        );
    }
}

#[test]
fn the_judge_rejects_what_it_must() {
    let case = Case {
        name: "x".into(),
        dir: PathBuf::new(),
        command: vec!["validate".into()],
        names: "experiment.yaml".into(),
        line: Some("experiment.yaml".into()),
        expected: vec!["exceeds 1".into()],
    };
    let good = Outcome {
        code: Some(1),
        timed_out: false,
        text: "error: experiment.yaml:3:7: a: exceeds 1".into(),
        seconds: 0.0,
    };
    assert!(judge(&case, &good).is_empty());
    for (code, text) in [
        (Some(0), "experiment.yaml:3:7: exceeds 1"),
        (Some(1), "experiment.yaml: exceeds 1"),
        (Some(1), "experiment.yaml:3:7: something else"),
        (Some(101), "internal error: experiment.yaml:3:7: exceeds 1"),
        (None, "experiment.yaml:3:7: exceeds 1"),
        (Some(1), "other.yaml:3:7: exceeds 1"),
    ] {
        let o = Outcome {
            code,
            timed_out: false,
            text: text.into(),
            seconds: 0.0,
        };
        assert!(!judge(&case, &o).is_empty(), "accepted {code:?} {text}");
    }
}

/// The reader child: runs the `sylva_gen` reader named by [`CHILD_ENV`] on its file and exits
/// 1 with the error, or 0 when the reader accepted the file. Does nothing in a normal run.
#[test]
#[ignore = "helper: the corpus test runs it in a child process"]
fn reader_child() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let (kind, file) = spec.split_once('\t').expect("KIND\\tFILE");
    let (kind, file) = (kind.to_string(), PathBuf::from(file));
    // The CLI's main thread has 8 MiB of stack; give the reader the same.
    let result = std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || read_with(&kind, &file))
        .expect("thread")
        .join();
    match result {
        Ok(Ok(summary)) => {
            println!("accepted: {summary}");
            std::process::exit(0);
        }
        Ok(Err(e)) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
        Err(_) => {
            eprintln!("the reader panicked");
            std::process::exit(101);
        }
    }
}

/// Runs one reader the experiment file cannot reach yet.
fn read_with(kind: &str, file: &Path) -> Result<String, sylva_gen::Error> {
    use sylva_gen::lsystem::{Grammar, Limits, TurtleOptions};
    use sylva_gen::model::{load_gltf, load_obj, MaterialMap, NameSource};
    let map: MaterialMap = [("leaf".to_string(), 0u32)].into_iter().collect();
    let mesh = match kind {
        "obj" => load_obj(file, &map, NameSource::Group)?,
        "gltf" => load_gltf(file, &map, NameSource::Material, true)?,
        "lsystem" => {
            let g = Grammar::from_file(file)?;
            g.build(&[], 1, &Limits::default(), &TurtleOptions::default())?
                .mesh
        }
        other => panic!("unknown reader kind `{other}`"),
    };
    Ok(format!(
        "{} vertices, {} triangles",
        mesh.positions.len(),
        mesh.triangles.len()
    ))
}
