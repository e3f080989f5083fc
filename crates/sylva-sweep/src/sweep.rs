//! [`Sweep`]: an experiment file with a `sweep:` block, loaded and checked, every point
//! validated as an experiment of its own.

use crate::block::{self, Block, Combine, Parameter};
use crate::error::{Error, Result};
use serde_yaml_ng::Value;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use sylva_exp::span::SpanIndex;
use sylva_exp::{Diagnostic, Diagnostics, Experiment};

/// Most point errors listed when loading (the rest are counted).
const MAX_LISTED_POINT_ERRORS: usize = 20;

/// One point of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Its index, 0-based, in run order (geometry-changing parameters vary slowest).
    pub index: usize,
    /// The value of every parameter, in [`Sweep::parameters`] order.
    pub values: Vec<f64>,
}

/// A loaded sweep: the base experiment, the parameters and every point.
///
/// Each point's experiment is the base file with the point's values written at the parameters'
/// key paths, and is built on demand by [`Sweep::experiment`] (every one was validated by
/// [`load`]). The seed is the file's for every point, so a point renders exactly like a plain
/// run of [`Sweep::point_yaml`].
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file.
    pub file: PathBuf,
    /// The experiment without its `sweep:` block (diagnostics point at the file's lines).
    pub base: Experiment,
    /// The parameters, in file order: the table's parameter columns.
    pub parameters: Vec<Parameter>,
    /// Every point, in run order.
    pub points: Vec<Point>,
    /// How the parameters combine.
    pub combine: Combine,
    /// Number of Latin-hypercube draws of the random parameters, if any.
    pub samples: Option<usize>,
    /// The seed of the Latin-hypercube draws (`sweep.seed`, default the experiment's seed).
    pub seed: u64,
    /// Whether every point also writes its images and outputs (`images: true`).
    pub images: bool,
    /// BLAKE3 (hex) of the sweep's content: the experiment without the block, the parameters and
    /// every point's values (not comments or layout). Shards must agree on it to merge.
    pub hash: String,
    doc: Value,
    yaml: Vec<Vec<Value>>,
    spans: SpanIndex,
}

/// Reads and checks the sweep file at `path`: the base experiment, the `sweep:` block and every
/// point (each one validated as an experiment).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::Experiment`] when the base experiment is
/// invalid; [`Error::Invalid`] with every problem of the `sweep:` block (unknown keys, a key path
/// the experiment does not have, ...); [`Error::Points`] listing the points that are invalid
/// experiments (e.g. ρ + τ > 1), their diagnostics at the file's lines.
pub fn load(path: &Path) -> Result<Sweep> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    from_str(&text, path)
}

/// Parses and checks sweep `text` as if read from `path` (relative paths in it are relative to
/// `path`'s folder).
///
/// # Errors
/// As [`load`], except that the file itself is not read.
pub fn from_str(text: &str, path: &Path) -> Result<Sweep> {
    let spans = SpanIndex::new(text);
    let mut doc: Value = match serde_yaml_ng::from_str(text) {
        Ok(v) => v,
        // The experiment parser reports malformed YAML with its line and column.
        Err(_) => {
            return Err(match sylva_exp::from_str(text, path) {
                Err(e) => Error::Experiment(e),
                Ok(_) => Error::Invalid(Diagnostics(vec![diag(
                    path,
                    (1, 1),
                    "",
                    "the file is not a YAML mapping",
                )])),
            })
        }
    };
    let sweep = match doc.as_mapping_mut().and_then(|m| m.shift_remove("sweep")) {
        Some(s) => s,
        None => {
            return Err(Error::Invalid(Diagnostics(vec![diag(
                path,
                (1, 1),
                "",
                "no `sweep:` block: a sweep file is an experiment with a top-level `sweep:` \
                 (docs/SWEEPS.md); run a plain experiment with `sylva run`",
            )])))
        }
    };

    // The base experiment, validated from the file's text with the block blanked out, so that
    // its diagnostics keep their lines.
    let blanked = blank_block(text, &spans, &doc);
    let exact = blanked.is_some();
    let base_text = blanked.unwrap_or_else(|| serde_yaml_ng::to_string(&doc).unwrap_or_default());
    let base = sylva_exp::from_str(&base_text, path)
        .map_err(|e| Error::Experiment(if exact { e } else { relocate(e, &spans) }))?;

    let Block {
        parameters,
        combine,
        samples,
        seed,
        images,
        points,
    } = block::parse(&sweep, &doc, base.seed, path, &spans)
        .map_err(|d| Error::Invalid(Diagnostics(d)))?;

    let hash = {
        let mut h = blake3::Hasher::new();
        let text = |h: &mut blake3::Hasher, s: &str| {
            h.update(&(s.len() as u64).to_le_bytes());
            h.update(s.as_bytes());
        };
        text(&mut h, "sylva-sweep-v1");
        text(&mut h, &serde_yaml_ng::to_string(&doc).unwrap_or_default());
        for p in &parameters {
            text(&mut h, &p.name);
            text(&mut h, &p.path.text);
        }
        h.update(&(points.len() as u64).to_le_bytes());
        for pt in &points {
            for v in pt {
                h.update(&block::num(v).to_bits().to_le_bytes());
            }
        }
        h.finalize().to_hex().to_string()
    };

    let sweep = Sweep {
        file: path.to_path_buf(),
        base,
        points: points
            .iter()
            .enumerate()
            .map(|(index, v)| Point {
                index,
                values: v.iter().map(block::num).collect(),
            })
            .collect(),
        parameters,
        combine,
        samples,
        seed,
        images,
        hash,
        doc,
        yaml: points,
        spans,
    };

    // Every point must be a valid experiment.
    let mut errors = Vec::new();
    let mut failed = 0usize;
    for k in 0..sweep.len() {
        if let Err(e) = sweep.experiment(k) {
            failed += 1;
            if errors.len() < MAX_LISTED_POINT_ERRORS {
                errors.push(e);
            }
        }
    }
    if failed > 0 {
        if failed > errors.len() {
            errors.push(Error::Invalid(Diagnostics(vec![Diagnostic::at_key(
                path,
                &sweep.spans,
                "sweep",
                format!("... and {} more invalid points", failed - errors.len()),
            )])));
        }
        return Err(if errors.len() == 1 {
            errors.pop().expect("one error")
        } else {
            Error::Points(errors)
        });
    }
    Ok(sweep)
}

fn diag(file: &Path, (line, column): (usize, usize), path: &str, message: &str) -> Diagnostic {
    Diagnostic {
        file: file.to_path_buf(),
        line,
        column,
        path: path.to_string(),
        message: message.to_string(),
    }
}

/// `text` with the lines of its top-level `sweep:` block blanked (so every other line keeps its
/// number), provided that the result parses to exactly `doc`; `None` otherwise.
fn blank_block(text: &str, spans: &SpanIndex, doc: &Value) -> Option<String> {
    if !spans.contains("sweep") {
        return None;
    }
    let (line, col) = spans.locate("sweep");
    let lines: Vec<&str> = text.split('\n').collect();
    let l0 = line.checked_sub(1)?;
    let indent = col.checked_sub(1)?;
    let first = lines.get(l0)?;
    if first.len() < indent
        || !first.is_char_boundary(indent)
        || !first[..indent].chars().all(|c| c == ' ')
        || !first[indent..].starts_with("sweep")
    {
        return None;
    }
    let mut end = l0 + 1;
    while end < lines.len() {
        let l = lines[end];
        let t = l.trim_start_matches(' ');
        let deeper = l.len() - t.len() > indent;
        let empty = t.trim().is_empty() || t.starts_with('#');
        if deeper || empty {
            end += 1;
        } else {
            break;
        }
    }
    let out: Vec<&str> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| if (l0..end).contains(&i) { "" } else { *l })
        .collect();
    let out = out.join("\n");
    let parsed: Value = serde_yaml_ng::from_str(&out).ok()?;
    (parsed == *doc).then_some(out)
}

/// Moves the diagnostics of an experiment error to the lines of the sweep file, by key path (a
/// point's experiment is parsed from generated text whose lines are not the file's).
fn relocate(e: sylva_exp::Error, spans: &SpanIndex) -> sylva_exp::Error {
    let fix = |mut d: Diagnostic| {
        let at = if d.path.is_empty() {
            "sweep"
        } else {
            d.path.as_str()
        };
        (d.line, d.column) = spans.locate(at);
        d
    };
    match e {
        sylva_exp::Error::Invalid(Diagnostics(v)) => {
            sylva_exp::Error::Invalid(Diagnostics(v.into_iter().map(fix).collect()))
        }
        sylva_exp::Error::Generate { object, diagnostic } => sylva_exp::Error::Generate {
            object,
            diagnostic: fix(diagnostic),
        },
        other => other,
    }
}

impl Sweep {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the sweep has no points (never true for a loaded sweep).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The parameter names, in column order.
    pub fn parameter_names(&self) -> Vec<&str> {
        self.parameters.iter().map(|p| p.name.as_str()).collect()
    }

    /// `name = value, ...` of point `k`.
    pub fn describe(&self, k: usize) -> String {
        self.parameters
            .iter()
            .zip(&self.points[k].values)
            .map(|(p, v)| format!("{} = {v}", p.name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The experiment file of point `k`: the base file (without the `sweep:` block, comments
    /// dropped) with the point's values written at the parameters' key paths. `sylva run` of
    /// this text, saved beside the sweep file, renders exactly what the sweep renders for `k`.
    ///
    /// # Panics
    /// If `k` is not a point index.
    pub fn point_yaml(&self, k: usize) -> String {
        let mut doc = self.doc.clone();
        for (p, v) in self.parameters.iter().zip(&self.yaml[k]) {
            *p.path
                .get_mut(&mut doc)
                .expect("the key path was checked when the sweep was loaded") = v.clone();
        }
        serde_yaml_ng::to_string(&doc).expect("a YAML value serialises")
    }

    /// The validated experiment of point `k` (its diagnostics point at the sweep file's lines).
    ///
    /// # Errors
    /// [`Error::Point`] when the point is not a valid experiment (not for a loaded sweep, which
    /// checked every point).
    ///
    /// # Panics
    /// If `k` is not a point index.
    pub fn experiment(&self, k: usize) -> Result<Experiment> {
        sylva_exp::from_str(&self.point_yaml(k), &self.file).map_err(|e| self.point_error(k, e))
    }

    /// An experiment error of point `k` as an [`Error::Point`], its diagnostics moved to the
    /// sweep file's lines.
    pub fn point_error(&self, k: usize, e: sylva_exp::Error) -> Error {
        Error::Point {
            point: k,
            values: self.describe(k),
            source: Box::new(relocate(e, &self.spans)),
        }
    }

    /// The line and column of key `path` in the sweep file (or of its nearest ancestor).
    pub fn locate(&self, path: &str) -> (usize, usize) {
        self.spans.locate(path)
    }
}

/// A deterministic slice of a sweep: shard `index` of `count`, 0-based (`--shard I/N` with
/// 0 ≤ I < N, as Slurm's `SLURM_ARRAY_TASK_ID` for `--array=0-(N-1)` and Kubernetes'
/// `JOB_COMPLETION_INDEX`).
///
/// Shards are contiguous blocks of points in run order: shard I holds points
/// ⌊I·P/N⌋ .. ⌊(I+1)·P/N⌋ − 1 of P, so each shard sees few geometry changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    /// 0-based index, less than `count`.
    pub index: usize,
    /// Number of shards (≥ 1).
    pub count: usize,
}

impl Shard {
    /// The shard `index` of `count`.
    ///
    /// # Errors
    /// [`Error::Shard`] unless 0 ≤ index < count.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if count == 0 || index >= count {
            return Err(Error::Shard {
                spec: format!("{index}/{count}"),
                message: format!(
                    "the shard index is 0-based and less than the shard count: 0..{} for {count} \
                     shards",
                    count.saturating_sub(1)
                ),
            });
        }
        Ok(Shard { index, count })
    }

    /// The points of this shard in a sweep of `total` points.
    pub fn points(&self, total: usize) -> Range<usize> {
        let at = |i: usize| (i as u128 * total as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }

    /// The shard that holds point `k` of `total`.
    pub fn of_point(k: usize, total: usize, count: usize) -> usize {
        // The largest I with ⌊I·P/N⌋ ≤ k.
        let mut i = ((k as u128 * count as u128) / total.max(1) as u128) as usize;
        i = i.min(count - 1);
        while i + 1 < count
            && (Shard {
                index: i + 1,
                count,
            })
            .points(total)
            .start
                <= k
        {
            i += 1;
        }
        while i > 0 && (Shard { index: i, count }).points(total).start > k {
            i -= 1;
        }
        i
    }

    /// File stem of its outputs: `shard-I-of-N`.
    pub fn stem(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = Error;

    /// Parses `I/N`.
    fn from_str(s: &str) -> Result<Shard> {
        let bad = |message: &str| Error::Shard {
            spec: s.to_string(),
            message: message.to_string(),
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 0/16 (0-based index / number of shards)"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("the shard index I of I/N is not a whole number ≥ 0"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("the shard count N of I/N is not a whole number ≥ 1"))?;
        Shard::new(i, n).map_err(|_| {
            bad(&format!(
                "the shard index is 0-based and less than the shard count: 0..{} for {n} shards",
                n.saturating_sub(1)
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_point_once_in_contiguous_blocks() {
        for total in [0usize, 1, 5, 9, 10, 1000] {
            for count in [1usize, 2, 3, 7, 16] {
                let mut seen = vec![0u32; total];
                let mut prev_end = 0;
                for index in 0..count {
                    let r = Shard { index, count }.points(total);
                    assert_eq!(r.start, prev_end);
                    prev_end = r.end;
                    for k in r {
                        seen[k] += 1;
                        assert_eq!(Shard::of_point(k, total, count), index);
                    }
                }
                assert_eq!(prev_end, total);
                assert!(seen.iter().all(|&s| s == 1));
            }
        }
        assert_eq!(Shard { index: 1, count: 3 }.points(9), 3..6);
    }

    #[test]
    fn shard_specs_parse_and_bad_ones_say_why() {
        assert_eq!(
            "0/16".parse::<Shard>().expect("ok"),
            Shard {
                index: 0,
                count: 16
            }
        );
        assert_eq!(
            "15/16".parse::<Shard>().expect("ok").stem(),
            "shard-15-of-16"
        );
        for bad in ["16/16", "1/0", "a/3", "3", "-1/3", "1/3/4"] {
            let e = bad.parse::<Shard>().expect_err(bad).to_string();
            assert!(e.starts_with(&format!("--shard {bad}: ")), "{e}");
        }
        assert!("3/3"
            .parse::<Shard>()
            .expect_err("0-based")
            .to_string()
            .contains("0..2"));
    }
}
