//! Sharding, merging and resuming: shards 0/3, 1/3, 2/3 merged equal the unsharded sweep byte
//! for byte; merge detects missing, unfinished, duplicated and foreign shards; a finished shard
//! is skipped on rerun and a killed one reruns alone.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use sylva_sweep::{merge, read_parquet, Error, Table};

fn flat_sweep() -> String {
    format!(
        "{FLAT}sweep:
  parameters:
    rho: {{path: materials.soil.optics.red.reflectance, values: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]}}
    sun: {{path: illumination.sun.zenith, values: [10, 50]}}
"
    )
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn merge_error<P: AsRef<Path>>(inputs: &[P]) -> Vec<String> {
    match merge(inputs, None) {
        Err(Error::Merge(v)) => v,
        Err(e) => panic!("expected a merge error, got {e}"),
        Ok(_) => panic!("expected a merge error"),
    }
}

#[test]
fn merged_shards_equal_the_unsharded_sweep_byte_for_byte() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = sweep(dir.path(), "flat.yaml", &flat_sweep());
    assert_eq!(s.len(), 14);
    let whole = dir.path().join("whole");
    let all = run(&s, &whole, None);
    assert_eq!(all.files.len(), 3);
    assert!(all.files[2].ends_with("sweep.done.json"));

    let shards = dir.path().join("shards");
    let mut points = Vec::new();
    for i in 0..3 {
        let r = run(&s, &shards, Some(&format!("{i}/3")));
        assert!(!r.skipped);
        points.push(r.points.clone());
        for ext in ["csv", "parquet", "done.json"] {
            assert!(shards.join(format!("shard-{i}-of-3.{ext}")).is_file());
        }
    }
    // Contiguous blocks of ⌊14/3⌋ or so.
    assert_eq!(points, [0..4, 4..9, 9..14]);
    let m = merge(&[&shards], None).expect("merges");
    assert_eq!(m.shards, 3);
    assert_eq!(m.out_dir, shards.canonicalize().expect("exists"));
    assert_eq!(m.table, all.table);
    assert_eq!(
        read(&shards.join("sweep.csv")),
        read(&whole.join("sweep.csv"))
    );
    assert_eq!(
        read(&shards.join("sweep.parquet")),
        read(&whole.join("sweep.parquet"))
    );
    // The Parquet table holds exactly the CSV's rows.
    let (pq, meta) = read_parquet(&whole.join("sweep.parquet")).expect("reads");
    let csv = Table::from_csv(
        &String::from_utf8(read(&whole.join("sweep.csv"))).expect("utf-8"),
        Path::new("sweep.csv"),
    )
    .expect("parses");
    assert_eq!(pq, csv);
    assert_eq!(pq, all.table);
    assert!(meta
        .iter()
        .any(|(k, v)| k == "sylva.sweep_hash" && *v == all.sweep_hash));
    // Listing the shard files instead of the folder works too, into another folder.
    let files: Vec<PathBuf> = (0..3)
        .map(|i| shards.join(format!("shard-{i}-of-3.csv")))
        .collect();
    let elsewhere = dir.path().join("merged");
    let m2 = merge(&files, Some(&elsewhere)).expect("merges");
    assert_eq!(m2.table, all.table);
    assert_eq!(
        read(&elsewhere.join("sweep.csv")),
        read(&whole.join("sweep.csv"))
    );
}

#[test]
fn merge_detects_missing_unfinished_duplicated_and_foreign_shards() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = sweep(dir.path(), "flat.yaml", &flat_sweep());
    let a = dir.path().join("a");
    run(&s, &a, Some("0/3"));
    run(&s, &a, Some("2/3"));

    // Shard 1 never ran: its points are named, with the command that runs it.
    let e = merge_error(&[&a]);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].contains("shard 1/3 is missing (points 4–8): run it with `--shard 1/3`"),
        "{e:?}"
    );

    // Shard 1 killed after writing its table but before its done file.
    run(&s, &a, Some("1/3"));
    std::fs::remove_file(a.join("shard-1-of-3.done.json")).expect("remove");
    let e = merge_error(&[&a]);
    assert!(
        e.iter().any(|m| m.contains("shard-1-of-3: no done file")
            && m.contains("rerun it with `--shard 1/3`")),
        "{e:?}"
    );

    // Shard 1 finished in a second folder as well: its points appear twice.
    run(&s, &a, Some("1/3"));
    let b = dir.path().join("b");
    run(&s, &b, Some("1/3"));
    let e = merge_error(&[&a, &b]);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].starts_with("points 4–8 appear 2 times, in "), "{e:?}");
    assert!(e[0].contains("shard-1-of-3"), "{e:?}");

    // A shard of another sweep (other values) or another shard count does not merge.
    let other = sweep(
        dir.path(),
        "other.yaml",
        &flat_sweep().replace("0.7]", "0.75]"),
    );
    let c = dir.path().join("c");
    run(&other, &c, Some("1/3"));
    let mixed = vec![
        a.join("shard-0-of-3.csv"),
        c.join("shard-1-of-3.csv"),
        a.join("shard-2-of-3.csv"),
    ];
    let e = merge_error(&mixed);
    assert!(
        e.iter().any(|m| m.contains("disagree on the sweep hash")),
        "{e:?}"
    );
    let d = dir.path().join("d");
    run(&s, &d, Some("1/2"));
    let e = merge_error(&[a.join("shard-0-of-3.csv"), d.join("shard-1-of-2.csv")]);
    assert!(
        e.iter()
            .any(|m| m.contains("disagree on the number of shards")),
        "{e:?}"
    );
    // With shard 1 of the same sweep the first folder merges.
    merge(&[a], None).expect("complete now");
}

#[test]
fn a_finished_shard_is_skipped_and_a_killed_one_reruns_alone() {
    let dir = tempfile::tempdir().expect("temp dir");
    let s = sweep(dir.path(), "flat.yaml", &flat_sweep());
    let out = dir.path().join("out");
    let first0 = run(&s, &out, Some("0/2"));
    let first1 = run(&s, &out, Some("1/2"));
    assert!(!first0.skipped && !first1.skipped);
    // Shard 1 is killed on its rerun: its done file is gone (the tables may stay).
    std::fs::remove_file(out.join("shard-1-of-2.done.json")).expect("remove");
    let csv0 = read(&out.join("shard-0-of-2.csv"));
    let done0 = read(&out.join("shard-0-of-2.done.json"));

    let again0 = run(&s, &out, Some("0/2"));
    assert!(again0.skipped);
    assert_eq!(again0.renders, 0);
    assert!(again0.files.is_empty());
    assert_eq!(again0.table, first0.table);
    assert_eq!(read(&out.join("shard-0-of-2.done.json")), done0);
    assert_eq!(read(&out.join("shard-0-of-2.csv")), csv0);

    let again1 = run(&s, &out, Some("1/2"));
    assert!(!again1.skipped);
    assert_eq!(again1.renders, 7);
    assert_eq!(again1.table, first1.table);
    assert!(out.join("shard-1-of-2.done.json").is_file());
    merge(&[&out], None).expect("complete");

    // A changed sweep (another spp override) is not "finished": the shard reruns.
    let mut r = sylva_cpu::CpuRenderer::new(Some(1));
    let rerun = sylva_sweep::run_sweep(
        &s,
        &mut r,
        &sylva_sweep::SweepOptions {
            output: Some(out.clone()),
            shard: Some("0/2".parse().expect("shard")),
            spp: Some(2),
            ..sylva_sweep::SweepOptions::default()
        },
    )
    .expect("runs");
    assert!(!rerun.skipped);
    assert_ne!(rerun.sweep_hash, first0.sweep_hash);
    // ... and the folder's shards no longer agree.
    let e = merge_error(&[&out]);
    assert!(e.iter().any(|m| m.contains("sweep hash")), "{e:?}");
    // resume: false reruns a finished shard.
    let forced = sylva_sweep::run_sweep(
        &s,
        &mut r,
        &sylva_sweep::SweepOptions {
            output: Some(out),
            shard: Some("1/2".parse().expect("shard")),
            resume: false,
            ..sylva_sweep::SweepOptions::default()
        },
    )
    .expect("runs");
    assert!(!forced.skipped);
    assert_eq!(forced.table, first1.table);
}
