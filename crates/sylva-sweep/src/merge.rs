//! Joining the tables of a sweep's shards into one (`sylva sweep-merge`).

use crate::error::{Error, Result};
use crate::run::{read_done, write_table_files, DoneFile};
use crate::table::Table;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// What [`merge`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct MergeReport {
    /// Where `sweep.csv`, `sweep.parquet` and `sweep.done.json` were written.
    pub out_dir: PathBuf,
    /// The merged table, rows by point.
    pub table: Table,
    /// Number of shards merged.
    pub shards: usize,
    /// The sweep hash all shards carry.
    pub sweep_hash: String,
    /// The files written (done file last).
    pub files: Vec<PathBuf>,
    /// Temporary files of killed runs removed from the output folder.
    pub removed_temporaries: usize,
}

/// A shard's files found among the inputs.
#[derive(Debug, Default)]
struct Found {
    index: usize,
    count: usize,
    stem_path: PathBuf,
    csv: Option<PathBuf>,
    done: Option<PathBuf>,
}

/// `shard-I-of-N` and the suffix of a shard file name (`.csv`, `.parquet`, `.done.json`).
fn parse_name(name: &str) -> Option<(usize, usize, &str)> {
    let rest = name.strip_prefix("shard-")?;
    let (i, rest) = rest.split_once("-of-")?;
    let n_end = rest
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(rest.len());
    let (n, suffix) = rest.split_at(n_end);
    let (i, n) = (i.parse().ok()?, n.parse().ok()?);
    matches!(suffix, ".csv" | ".parquet" | ".done.json").then_some((i, n, suffix))
}

/// Compact point lists: `0–2, 7, 9–12`.
fn ranges(points: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < points.len() {
        let mut j = i;
        while j + 1 < points.len() && points[j + 1] == points[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            points[i].to_string()
        } else {
            format!("{}–{}", points[i], points[j])
        });
        i = j + 1;
    }
    out.join(", ")
}

fn collect<P: AsRef<Path>>(inputs: &[P]) -> Result<(Vec<Found>, Vec<String>)> {
    let mut found: BTreeMap<PathBuf, Found> = BTreeMap::new();
    let mut problems = Vec::new();
    let mut add = |path: PathBuf, problems: &mut Vec<String>| {
        let name = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let Some((index, count, suffix)) = parse_name(&name) else {
            problems.push(format!(
                "{}: not a shard file (shard-I-of-N.csv, .parquet or .done.json)",
                path.display()
            ));
            return;
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
        let stem_path = dir.join(format!("shard-{index}-of-{count}"));
        let f = found.entry(stem_path.clone()).or_insert_with(|| Found {
            index,
            count,
            stem_path,
            ..Found::default()
        });
        match suffix {
            ".csv" => f.csv = Some(path),
            ".done.json" => f.done = Some(path),
            _ => {}
        }
    };
    for input in inputs {
        let input = input.as_ref();
        if input.is_dir() {
            let entries = std::fs::read_dir(input).map_err(|source| Error::Io {
                path: input.to_path_buf(),
                source,
            })?;
            let mut any = false;
            for e in entries.flatten() {
                let p = e.path();
                let name = e.file_name().to_string_lossy().into_owned();
                if p.is_file() && parse_name(&name).is_some() {
                    any = true;
                    add(p, &mut problems);
                }
            }
            if !any {
                problems.push(format!(
                    "{}: no shard files (shard-I-of-N.csv) in this folder",
                    input.display()
                ));
            }
        } else if input.is_file() {
            add(input.to_path_buf(), &mut problems);
        } else {
            problems.push(format!("{}: no such file or folder", input.display()));
        }
    }
    // A shard named by one of its files brings its other files along.
    let mut found: Vec<Found> = found.into_values().collect();
    for f in &mut found {
        let with = |suffix: &str| {
            let mut s = f.stem_path.clone().into_os_string();
            s.push(suffix);
            Some(PathBuf::from(s)).filter(|p| p.is_file())
        };
        if f.csv.is_none() {
            f.csv = with(".csv");
        }
        if f.done.is_none() {
            f.done = with(".done.json");
        }
    }
    Ok((found, problems))
}

/// Joins the shard tables found in `inputs` (folders, whose `shard-I-of-N.*` files are all
/// taken, or shard files) into one table, written as `sweep.csv`, `sweep.parquet` and
/// `sweep.done.json` in `output` (default: the folder of the first input).
///
/// Every shard must have its done file (a shard without one did not finish), and all must agree
/// on the shard count N, the sweep hash, the number of points and the parameters; every point
/// must appear in exactly one shard. The merged files are byte for byte those an unsharded run
/// of the same sweep writes.
///
/// # Errors
/// [`Error::Merge`] listing every problem: unfinished shards, missing shards and their points
/// (with the `--shard I/N` that reruns them), points in more than one file, disagreeing shard
/// counts or hashes; [`Error::Io`] / [`Error::Table`] for unreadable or malformed files.
pub fn merge<P: AsRef<Path>>(inputs: &[P], output: Option<&Path>) -> Result<MergeReport> {
    let (mut found, mut problems) = collect(inputs)?;
    if found.is_empty() && problems.is_empty() {
        problems.push("no shard files given".into());
    }
    found.sort_by(|a, b| (a.index, a.count, &a.stem_path).cmp(&(b.index, b.count, &b.stem_path)));

    // Every shard's done file and table.
    let mut shards: Vec<(&Found, DoneFile, Table)> = Vec::new();
    for f in &found {
        let what = f.stem_path.display();
        let rerun = format!("--shard {}/{}", f.index, f.count);
        let Some(done_path) = &f.done else {
            problems.push(format!(
                "{what}: no done file, so the shard did not finish (or was killed): rerun it with \
                 `{rerun}`"
            ));
            continue;
        };
        let done = read_done(done_path)?;
        if done.shard != Some(f.index) || done.shards != f.count {
            problems.push(format!(
                "{}: the done file is for shard {:?} of {}, not {}/{}",
                done_path.display(),
                done.shard,
                done.shards,
                f.index,
                f.count
            ));
            continue;
        }
        let text = match f.csv.as_ref().map(std::fs::read_to_string) {
            Some(Ok(t)) => t,
            _ => {
                problems.push(format!(
                    "{what}: done file but no readable CSV table {what}.csv: rerun it with \
                     `{rerun}`"
                ));
                continue;
            }
        };
        let csv = f.csv.clone().expect("read above");
        let table = Table::from_csv(&text, &csv)?;
        shards.push((f, done, table));
    }

    // Agreement on N, hash, points and parameters.
    let mut agree = |what: &str, key: &dyn Fn(&DoneFile) -> String| {
        let mut by: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for (f, d, _) in &shards {
            by.entry(key(d)).or_default().push(
                f.stem_path
                    .file_name()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            );
        }
        if by.len() > 1 {
            let list = by
                .iter()
                .map(|(k, v)| format!("{k} ({})", v.join(", ")))
                .collect::<Vec<_>>()
                .join("; ");
            problems.push(format!("the shard files disagree on {what}: {list}"));
            false
        } else {
            true
        }
    };
    let ok_n = agree("the number of shards", &|d| d.shards.to_string());
    let ok_hash = agree(
        "the sweep hash (they come from different sweep files or --spp)",
        &|d| d.sweep_hash.clone(),
    );
    let ok_total = agree("the number of points", &|d| d.points_total.to_string());
    let ok_params = agree("the parameters", &|d| d.parameters.join(","));

    // Each table holds the points its done file names.
    for (f, d, t) in &shards {
        let expected: Vec<usize> = d.points.iter().flat_map(|r| r[0]..r[1]).collect();
        let got: Vec<usize> = t
            .points()
            .into_iter()
            .map(|p| p as usize)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        if got != expected {
            problems.push(format!(
                "{}: the table holds points {} but its done file names {}",
                f.stem_path.display(),
                ranges(&got),
                ranges(&expected)
            ));
        }
        if t.parameters != d.parameters {
            problems.push(format!(
                "{}: the table's parameter columns {:?} differ from its done file's {:?}",
                f.stem_path.display(),
                t.parameters,
                d.parameters
            ));
        }
    }

    // Coverage: every point exactly once.
    if ok_n && ok_hash && ok_total && ok_params && !shards.is_empty() {
        let total = shards[0].1.points_total;
        let count = shards[0].1.shards;
        let mut holders: Vec<Vec<String>> = vec![Vec::new(); total];
        for (f, _, t) in &shards {
            for p in t.points().into_iter().collect::<BTreeSet<_>>() {
                if let Some(h) = holders.get_mut(p as usize) {
                    h.push(f.stem_path.display().to_string());
                } else {
                    problems.push(format!(
                        "{}: point {p} is past the sweep's {total} points",
                        f.stem_path.display()
                    ));
                }
            }
        }
        // Missing points, by the shard that should hold them.
        let mut missing: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (p, h) in holders.iter().enumerate() {
            if h.is_empty() {
                missing
                    .entry(crate::Shard::of_point(p, total, count))
                    .or_default()
                    .push(p);
            }
        }
        for (i, pts) in &missing {
            problems.push(format!(
                "shard {i}/{count} is missing (points {}): run it with `--shard {i}/{count}`",
                ranges(pts)
            ));
        }
        // Duplicated points, by the files holding them.
        let mut dup: BTreeMap<Vec<String>, Vec<usize>> = BTreeMap::new();
        for (p, h) in holders.iter().enumerate() {
            if h.len() > 1 {
                dup.entry(h.clone()).or_default().push(p);
            }
        }
        for (files, pts) in &dup {
            problems.push(format!(
                "points {} appear {} times, in {}",
                ranges(pts),
                files.len(),
                files.join(" and ")
            ));
        }
    }
    if !problems.is_empty() {
        return Err(Error::Merge(problems));
    }

    let first = &shards[0].1;
    let mut rows = Vec::new();
    for (_, _, t) in &shards {
        rows.extend(t.rows.iter().cloned());
    }
    rows.sort_by_key(|r| r.point);
    let table = Table {
        parameters: first.parameters.clone(),
        rows,
    };
    let out_dir = match output {
        Some(o) => o.to_path_buf(),
        None => found[0]
            .stem_path
            .parent()
            .unwrap_or(Path::new("."))
            .to_path_buf(),
    };
    std::fs::create_dir_all(&out_dir).map_err(|source| Error::Io {
        path: out_dir.clone(),
        source,
    })?;
    let done = DoneFile {
        sylva_version: env!("CARGO_PKG_VERSION").to_string(),
        experiment: first.experiment.clone(),
        sweep_hash: first.sweep_hash.clone(),
        shard: None,
        shards: 1,
        points_total: first.points_total,
        points: vec![[0, first.points_total]],
        parameters: first.parameters.clone(),
        rows: table.rows.len(),
        files: vec!["sweep.csv".into(), "sweep.parquet".into()],
        spp_override: first.spp_override,
        scene_builds: shards.iter().map(|s| s.1.scene_builds).sum(),
        accel_builds: shards.iter().map(|s| s.1.accel_builds).sum(),
        backend: "merge".into(),
        device: format!("{} shards", first.shards),
        seconds: shards.iter().map(|s| s.1.seconds).sum(),
        notes: shards.iter().flat_map(|s| s.1.notes.clone()).collect(),
    };
    let files = write_table_files(&out_dir, "sweep", &table, &done)?;
    let removed_temporaries = sylva_exp::atomic::remove_stale_temporaries(&out_dir)?;
    Ok(MergeReport {
        out_dir,
        table,
        shards: shards.len(),
        sweep_hash: done.sweep_hash,
        files,
        removed_temporaries,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_names_parse() {
        assert_eq!(parse_name("shard-3-of-16.csv"), Some((3, 16, ".csv")));
        assert_eq!(
            parse_name("shard-0-of-2.done.json"),
            Some((0, 2, ".done.json"))
        );
        assert_eq!(parse_name("shard-0-of-2.parquet"), Some((0, 2, ".parquet")));
        assert_eq!(parse_name("shard-0-of-2.txt"), None);
        assert_eq!(parse_name("sweep.csv"), None);
        assert_eq!(parse_name("shard-x-of-2.csv"), None);
    }

    #[test]
    fn point_lists_are_compact() {
        assert_eq!(ranges(&[0, 1, 2, 7, 9, 10]), "0–2, 7, 9–10");
        assert_eq!(ranges(&[]), "");
    }
}
