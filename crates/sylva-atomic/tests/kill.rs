//! kill -9 while a run folder is written over an older one: afterwards the folder holds either
//! the old run or the new one, whole, and the next writer gets the lock. This binary re-runs
//! itself as the writer child (`SYLVA_FOLDER_WRITER=DIR`), which rewrites DIR run after run,
//! each run a generation of files that all carry the generation's number.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;
use sylva_atomic::{write_atomic, RunFolder};

const CHILD_ENV: &str = "SYLVA_FOLDER_WRITER";
/// Files per run; the first run of the child has `FILES_FIRST`, later ones `FILES`, so a mix of
/// generations or a partial run shows in the file count too.
const FILES: usize = 12;

fn write_run(dest: &Path, generation: u64) {
    let mut folder = RunFolder::lock(dest).expect("lock");
    let dir = folder.staging().expect("staging").to_path_buf();
    let body = format!("{generation}\n").repeat(20_000);
    for k in 0..FILES + (generation % 3) as usize {
        write_atomic(&dir.join(format!("f{k:02}.exr")), body.as_bytes()).expect("write");
    }
    write_atomic(&dir.join("run.json"), format!("{generation}").as_bytes()).expect("run.json");
    folder.commit().expect("commit");
}

#[test]
fn writer_child() {
    let Ok(dest) = std::env::var(CHILD_ENV) else {
        return;
    };
    for generation in 1.. {
        write_run(Path::new(&dest), generation);
    }
}

/// The generation that `dest` holds, after checking that it is one whole run.
fn whole_run(dest: &Path) -> u64 {
    let generation: u64 = std::fs::read_to_string(dest.join("run.json"))
        .expect("run.json")
        .parse()
        .expect("a generation");
    let names: Vec<String> = std::fs::read_dir(dest)
        .expect("list")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let expected = FILES + (generation % 3) as usize + 1;
    assert_eq!(names.len(), expected, "generation {generation}: {names:?}");
    for n in names.iter().filter(|n| n.ends_with(".exr")) {
        let text = std::fs::read_to_string(dest.join(n)).expect("read");
        assert_eq!(text, format!("{generation}\n").repeat(20_000), "{n}");
    }
    generation
}

#[test]
fn a_killed_writer_leaves_the_old_run_or_the_new_one_whole() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dest = tmp.path().join("out");
    write_run(&dest, 0);
    let exe = std::env::current_exe().expect("test binary");
    let mut last = 0;
    let mut newer = 0;
    for round in 0..25u64 {
        let mut child = Command::new(&exe)
            .args(["--exact", "writer_child", "--nocapture"])
            .env(CHILD_ENV, &dest)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn writer");
        std::thread::sleep(Duration::from_millis(20 + (round * 37) % 150));
        child.kill().expect("kill -9");
        child.wait().expect("reaped");
        let generation = whole_run(&dest);
        if generation != last {
            newer += 1;
        }
        last = generation;
        // The lock died with the writer: a new writer gets it at once.
        drop(RunFolder::lock(&dest).expect("the lock is free after kill -9"));
        let leftovers: Vec<String> = std::fs::read_dir(tmp.path())
            .expect("list")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("sylva-new") || n.contains("sylva-old"))
            .collect();
        assert!(
            leftovers.is_empty(),
            "the next writer cleans up: {leftovers:?}"
        );
    }
    assert!(
        newer > 0,
        "no round completed a run: the test would prove nothing"
    );
}
