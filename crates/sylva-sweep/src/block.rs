//! The `sweep:` block (docs/SWEEPS.md): named parameters, each a key path with a list, a range
//! or a seeded random draw; how they combine; and the points they make.
//!
//! Parsing works on the YAML value with the key positions of [`sylva_exp::span::SpanIndex`], so
//! every problem is reported at once with its file, line and key path, like the experiment's own
//! checks.

use crate::keypath::KeyPath;
use serde_yaml_ng::{Mapping, Number, Value};
use std::path::Path;
use sylva_exp::span::SpanIndex;
use sylva_exp::Diagnostic;

/// Most points one sweep may have.
pub const MAX_POINTS: usize = 1_000_000;

/// Column names of the sweep table that a parameter may not take.
pub const RESERVED_COLUMNS: [&str; 8] = {
    // `point`, then summary.csv's columns ([`sylva_exp::SUMMARY_COLUMNS`], the one list).
    let mut out = ["point"; 8];
    let mut i = 0;
    while i < sylva_exp::SUMMARY_COLUMNS.len() {
        out[i + 1] = sylva_exp::SUMMARY_COLUMNS[i];
        i += 1;
    }
    out
};

/// How the parameters' values combine into points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Combine {
    /// Every combination (the Cartesian product); the default.
    #[default]
    Grid,
    /// The i-th values of every parameter together; all parameters have the same length.
    Zip,
}

/// Where a parameter's values come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// `values: [..]`, as written.
    Values(Vec<f64>),
    /// `range: [start, stop, step]`: start, start + step, ... up to stop (included when on the
    /// grid).
    Range {
        /// First value.
        start: f64,
        /// Last value when on the grid.
        stop: f64,
        /// Step (> 0).
        step: f64,
    },
    /// `random: {min, max}`: one Latin-hypercube draw per sample, uniform in [min, max).
    Random {
        /// Lower bound.
        min: f64,
        /// Upper bound (> min).
        max: f64,
    },
    /// The column of its name in the sweep's `design` table, one value per point.
    Design(Vec<f64>),
}

/// One swept parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Its name: the column of the sweep table.
    pub name: String,
    /// The key it sets.
    pub path: KeyPath,
    /// Its values.
    pub source: Source,
    /// Whether it changes the scene's geometry (a key under `scene`, or `seed`): such
    /// parameters vary slowest, and a point that changes one rebuilds the scene.
    pub changes_geometry: bool,
}

/// The parsed block, with every point's values.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Block {
    pub parameters: Vec<Parameter>,
    pub combine: Combine,
    pub samples: Option<usize>,
    pub seed: u64,
    pub images: bool,
    /// Per point, per parameter: the YAML number to write.
    pub points: Vec<Vec<Value>>,
}

struct Ctx<'a> {
    file: &'a Path,
    spans: &'a SpanIndex,
    diags: Vec<Diagnostic>,
}

impl Ctx<'_> {
    fn err(&mut self, path: &str, message: impl Into<String>) {
        self.diags
            .push(Diagnostic::at_key(self.file, self.spans, path, message));
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "empty",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Sequence(_) => "a list",
        Value::Mapping(_) => "a mapping",
        Value::Tagged(_) => "a tagged value",
    }
}

fn finite(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// Checks a mapping's keys against `known`, reporting unknown ones with a suggestion.
fn check_keys(ctx: &mut Ctx<'_>, at: &str, m: &Mapping, known: &[&str]) {
    for k in m.keys() {
        let name = k.as_str().map_or_else(|| format!("{k:?}"), str::to_string);
        if !known.contains(&name.as_str()) {
            let hint = sylva_exp::suggest::closest(&name, known.iter().copied())
                .map(|c| format!("; did you mean `{c}`?"))
                .unwrap_or_default();
            let list = known
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ");
            ctx.err(
                &format!("{at}.{name}"),
                format!("unknown key `{name}`, expected one of {list}{hint}"),
            );
        }
    }
}

/// Number of decimals in the shortest round-trip text of `x` (`0.05` → 2).
fn decimals(x: f64) -> usize {
    let s = format!("{x}");
    s.split_once('.').map_or(0, |(_, d)| d.len())
}

/// The values of a range, as YAML numbers: integers when start, stop and step all are, else
/// floats rounded to the decimals of start and step (so `[0.1, 0.5, 0.1]` gives 0.3, not
/// 0.30000000000000004).
fn range_values(start: &Number, stop: &Number, step: &Number) -> Vec<Value> {
    if let (Some(a), Some(b), Some(s)) = (start.as_i64(), stop.as_i64(), step.as_i64()) {
        if s > 0 && b >= a {
            return (0..=((b - a) / s))
                .map(|i| Value::from(a + i * s))
                .collect();
        }
    }
    let (a, b, s) = (
        start.as_f64().unwrap_or(f64::NAN),
        stop.as_f64().unwrap_or(f64::NAN),
        step.as_f64().unwrap_or(f64::NAN),
    );
    let n = range_len(a, b, s);
    let d = decimals(a).max(decimals(s));
    (0..n)
        .map(|i| {
            let v = a + i as f64 * s;
            let v = if d <= 15 {
                format!("{v:.d$}").parse().unwrap_or(v)
            } else {
                v
            };
            Value::from(v)
        })
        .collect()
}

/// Number of values of a range (start ≤ stop, step > 0, all finite).
fn range_len(a: f64, b: f64, s: f64) -> usize {
    let n = ((b - a) / s + 1e-9).floor() + 1.0;
    if n.is_finite() && n >= 1.0 {
        n.min(MAX_POINTS as f64 + 1.0) as usize
    } else {
        0
    }
}

/// A reproducible 64-bit stream (SplitMix64, Steele et al. 2014): the Latin-hypercube draws
/// depend on nothing but the seed and the parameter's name.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1), 53 bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in 0..n (n ≥ 1), by rejection (no modulo bias).
    fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let x = self.next_u64();
            if x < zone {
                return x % n;
            }
        }
    }
}

/// Latin-hypercube draws of one parameter: `n` values in [min, max), one in each of the n
/// equal strata, in an order shuffled by the parameter's own stream.
pub fn latin_hypercube(seed: u64, name: &str, n: usize, min: f64, max: f64) -> Vec<f64> {
    let mut rng = SplitMix64(sylva_exp::experiment::derive_seed(seed, "sweep_lhs", name));
    let mut perm: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        perm.swap(i, j);
    }
    perm.iter()
        .map(|&k| {
            let u = (k as f64 + rng.next_f64()) / n as f64;
            let v = min + (max - min) * u;
            // Rounding can land exactly on max for a tiny interval; keep the draw inside it.
            if v >= max {
                min.max(max - (max - min) * f64::EPSILON)
            } else {
                v
            }
        })
        .collect()
}

fn is_simple_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// Parses the `sweep:` value. `doc` is the experiment without the block (key paths must exist
/// in it); `default_seed` is the experiment's seed.
pub(crate) fn parse(
    sweep: &Value,
    doc: &Value,
    default_seed: u64,
    file: &Path,
    spans: &SpanIndex,
) -> Result<Block, Vec<Diagnostic>> {
    let mut ctx = Ctx {
        file,
        spans,
        diags: Vec::new(),
    };
    let Some(m) = sweep.as_mapping() else {
        ctx.err(
            "sweep",
            format!(
                "the sweep block must be a mapping with `parameters` (and optionally \
                 `design`, `combine`, `samples`, `seed`, `images`), not {}",
                kind(sweep)
            ),
        );
        return Err(ctx.diags);
    };
    check_keys(
        &mut ctx,
        "sweep",
        m,
        &[
            "parameters",
            "design",
            "combine",
            "samples",
            "seed",
            "images",
        ],
    );
    let design = m.get("design").and_then(|d| design_file(&mut ctx, d));
    let from_design = m.contains_key("design");
    if from_design && m.get("combine").is_some_and(|c| c.as_str() != Some("zip")) {
        ctx.err(
            "sweep.combine",
            "a `design` table gives whole points (its rows are zipped); leave out `combine`",
        );
    }

    let combine = match m.get("combine") {
        None => Combine::Grid,
        Some(v) => match v.as_str() {
            Some("grid") => Combine::Grid,
            Some("zip") => Combine::Zip,
            _ => {
                ctx.err(
                    "sweep.combine",
                    format!("`combine` is `grid` or `zip`, not {}", show(v)),
                );
                Combine::Grid
            }
        },
    };
    let samples = match m.get("samples") {
        None => None,
        Some(v) => match v.as_u64() {
            Some(n) if n >= 1 && n as usize <= MAX_POINTS => Some(n as usize),
            _ => {
                ctx.err(
                    "sweep.samples",
                    format!(
                        "`samples` is the number of Latin-hypercube draws, a whole number from \
                         1 to {MAX_POINTS}, not {}",
                        show(v)
                    ),
                );
                None
            }
        },
    };
    let seed = match m.get("seed") {
        None => default_seed,
        Some(v) => v.as_u64().unwrap_or_else(|| {
            ctx.err(
                "sweep.seed",
                format!("`seed` is a whole number ≥ 0, not {}", show(v)),
            );
            default_seed
        }),
    };
    let images = match m.get("images") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => {
            ctx.err(
                "sweep.images",
                format!("`images` is true or false, not {}", show(v)),
            );
            false
        }
    };

    // Parameters, with their YAML values (None for random ones, drawn below).
    let mut params: Vec<(Parameter, Option<Vec<Value>>)> = Vec::new();
    match m.get("parameters") {
        None => ctx.err(
            "sweep",
            "the sweep block needs `parameters`: {NAME: {path: KEY, values: [..]}, ...}",
        ),
        Some(Value::Mapping(pm)) if !pm.is_empty() => {
            for (k, v) in pm {
                let Some(name) = k.as_str() else {
                    ctx.err(
                        "sweep.parameters",
                        format!("parameter names are text, not {}", show(k)),
                    );
                    continue;
                };
                if let Some(p) = parameter(&mut ctx, name, v, doc, from_design) {
                    if let Some((q, _)) = params.iter().find(|(q, _)| q.path.text == p.0.path.text)
                    {
                        let msg = format!(
                            "parameters `{}` and `{name}` both set `{}`",
                            q.name, p.0.path.text
                        );
                        ctx.err(&format!("sweep.parameters.{name}.path"), msg);
                    }
                    params.push(p);
                }
            }
        }
        Some(v) => ctx.err(
            "sweep.parameters",
            format!(
                "`parameters` is a mapping from names to {{path: KEY, values | range | random}}, \
                 with at least one entry, not {}",
                show(v)
            ),
        ),
    }

    let any_random = params.iter().any(|(_, v)| v.is_none());
    if any_random && samples.is_none() && m.get("samples").is_none() {
        ctx.err(
            "sweep",
            "random parameters need `samples: N`, the number of Latin-hypercube draws",
        );
    }
    if !any_random && samples.is_some() {
        ctx.err(
            "sweep.samples",
            "`samples` is the number of draws of `random` parameters, and there are none",
        );
    }
    if !ctx.diags.is_empty() {
        return Err(ctx.diags);
    }
    let combine = if from_design {
        let Some(design) = design else {
            return Err(ctx.diags);
        };
        let names: Vec<&str> = params.iter().map(|(p, _)| p.name.as_str()).collect();
        let text = std::fs::read_to_string(&design).map_err(|e| {
            ctx.err(
                "sweep.design.file",
                format!("cannot read the design table {}: {e}", design.display()),
            );
            std::mem::take(&mut ctx.diags)
        })?;
        let columns = crate::design::parse(&text, &design, &names, MAX_POINTS)?;
        for ((p, vals), col) in params.iter_mut().zip(columns) {
            p.source = Source::Design(col.iter().map(num).collect());
            *vals = Some(col);
        }
        Combine::Zip
    } else {
        combine
    };

    // The random block: n draws of every random parameter.
    let n = samples.unwrap_or(0);
    let mut columns: Vec<Vec<Value>> = Vec::with_capacity(params.len());
    for (p, vals) in &params {
        columns.push(match (vals, &p.source) {
            (Some(v), _) => v.clone(),
            (None, Source::Random { min, max }) => latin_hypercube(seed, &p.name, n, *min, *max)
                .into_iter()
                .map(Value::from)
                .collect(),
            (None, _) => unreachable!("only random parameters lack values"),
        });
    }
    let parameters: Vec<Parameter> = params.into_iter().map(|(p, _)| p).collect();
    let random: Vec<usize> = (0..parameters.len())
        .filter(|&i| matches!(parameters[i].source, Source::Random { .. }))
        .collect();

    let points = match combine {
        Combine::Zip => {
            let lens: Vec<(usize, usize)> = columns.iter().map(Vec::len).enumerate().collect();
            let len = lens[0].1;
            if lens.iter().any(|&(_, l)| l != len) {
                let list = lens
                    .iter()
                    .map(|&(i, l)| format!("`{}` {l}", parameters[i].name))
                    .collect::<Vec<_>>()
                    .join(", ");
                ctx.err(
                    "sweep.combine",
                    format!(
                        "`combine: zip` needs parameters of equal length (random ones have \
                         `samples` values), but they have {list}"
                    ),
                );
                return Err(ctx.diags);
            }
            let mut pts: Vec<Vec<Value>> = (0..len)
                .map(|k| columns.iter().map(|c| c[k].clone()).collect())
                .collect();
            // Points of the same geometry next to each other, otherwise as written.
            let geo: Vec<usize> = (0..parameters.len())
                .filter(|&i| parameters[i].changes_geometry)
                .collect();
            pts.sort_by(|a, b| {
                geo.iter()
                    .map(|&i| num(&a[i]).total_cmp(&num(&b[i])))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            pts
        }
        Combine::Grid => {
            // Axes: one per listed parameter, one for the random block; geometry axes first.
            let mut axes: Vec<(Vec<usize>, bool)> = Vec::new();
            for (i, p) in parameters.iter().enumerate() {
                if !random.contains(&i) {
                    axes.push((vec![i], p.changes_geometry));
                } else if i == random[0] {
                    let geo = random.iter().any(|&j| parameters[j].changes_geometry);
                    axes.push((random.clone(), geo));
                }
            }
            axes.sort_by_key(|(_, geo)| !*geo);
            let lens: Vec<usize> = axes.iter().map(|(a, _)| columns[a[0]].len()).collect();
            let total = lens
                .iter()
                .try_fold(1usize, |acc, &l| acc.checked_mul(l))
                .filter(|&t| t <= MAX_POINTS);
            let Some(total) = total else {
                ctx.err(
                    "sweep.parameters",
                    format!(
                        "the grid has {} points, more than the limit of {MAX_POINTS}",
                        lens.iter()
                            .map(|l| l.to_string())
                            .collect::<Vec<_>>()
                            .join(" × ")
                    ),
                );
                return Err(ctx.diags);
            };
            let mut pts = Vec::with_capacity(total);
            let mut idx = vec![0usize; axes.len()];
            for _ in 0..total {
                let mut row = vec![Value::Null; parameters.len()];
                for (a, (members, _)) in axes.iter().enumerate() {
                    for &i in members {
                        row[i] = columns[i][idx[a]].clone();
                    }
                }
                pts.push(row);
                // Odometer: the last axis varies fastest.
                for a in (0..axes.len()).rev() {
                    idx[a] += 1;
                    if idx[a] < lens[a] {
                        break;
                    }
                    idx[a] = 0;
                }
            }
            pts
        }
    };
    if points.len() > MAX_POINTS {
        ctx.err(
            "sweep.parameters",
            format!(
                "the sweep has {} points, more than the limit of {MAX_POINTS}",
                points.len()
            ),
        );
        return Err(ctx.diags);
    }
    Ok(Block {
        parameters,
        combine,
        samples,
        seed,
        images,
        points,
    })
}

/// `sweep.design`: `{file: FILE}`, the table's path (relative to the experiment file).
fn design_file(ctx: &mut Ctx<'_>, d: &Value) -> Option<std::path::PathBuf> {
    let Some(m) = d.as_mapping() else {
        ctx.err(
            "sweep.design",
            format!("`design` is {{file: TABLE.csv}}, not {}", show(d)),
        );
        return None;
    };
    check_keys(ctx, "sweep.design", m, &["file"]);
    match m.get("file") {
        Some(Value::String(f)) if !f.is_empty() => {
            let dir = ctx.file.parent().unwrap_or(Path::new(""));
            Some(dir.join(f))
        }
        Some(other) => {
            ctx.err(
                "sweep.design.file",
                format!("`file` is the path of a CSV table, not {}", show(other)),
            );
            None
        }
        None => {
            ctx.err(
                "sweep.design",
                "`design` needs `file`: the CSV table's path",
            );
            None
        }
    }
}

/// The number in a YAML value (NaN if it is none).
pub(crate) fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A short rendering of a YAML value for messages.
fn show(v: &Value) -> String {
    match v {
        Value::Number(n) => format!("`{n}`"),
        Value::String(s) => format!("`{s}`"),
        Value::Bool(b) => format!("`{b}`"),
        other => kind(other).to_string(),
    }
}

/// One `parameters.NAME` entry: the parameter, and its values unless it is random.
fn parameter(
    ctx: &mut Ctx<'_>,
    name: &str,
    v: &Value,
    doc: &Value,
    from_design: bool,
) -> Option<(Parameter, Option<Vec<Value>>)> {
    let at = format!("sweep.parameters.{name}");
    let mut ok = true;
    if !is_simple_name(name) {
        ctx.err(
            &at,
            format!(
                "parameter name `{name}` becomes a table column: letters, digits, `_` and `-` \
                 only"
            ),
        );
        ok = false;
    } else if RESERVED_COLUMNS.contains(&name) {
        ctx.err(
            &at,
            format!(
                "parameter name `{name}` is a column of the sweep table already; choose another"
            ),
        );
        ok = false;
    }
    let Some(m) = v.as_mapping() else {
        ctx.err(
            &at,
            format!(
                "a parameter is {{path: KEY, values: [..]}}, {{path: KEY, range: [start, stop, \
                 step]}} or {{path: KEY, random: {{min: A, max: B}}}}, not {}",
                kind(v)
            ),
        );
        return None;
    };
    check_keys(ctx, &at, m, &["path", "values", "range", "random"]);

    // The key path, which must exist in the experiment and hold a number.
    let path = match m.get("path") {
        None => {
            ctx.err(
                &at,
                "a parameter needs `path`, the key it sets (e.g. `illumination.sun.zenith`)",
            );
            None
        }
        Some(Value::String(s)) => match KeyPath::parse(s) {
            Err(e) => {
                ctx.err(&format!("{at}.path"), e);
                None
            }
            Ok(p) => match p.get(doc) {
                Err(e) => {
                    ctx.err(&format!("{at}.path"), e);
                    None
                }
                Ok(Value::Number(_)) => Some(p),
                Ok(other) => {
                    ctx.err(
                        &format!("{at}.path"),
                        format!(
                            "`{}` is {} in the experiment file; a sweep sets numbers only",
                            p.text,
                            kind(other)
                        ),
                    );
                    None
                }
            },
        },
        Some(other) => {
            ctx.err(
                &format!("{at}.path"),
                format!(
                    "`path` is a key path such as `materials.leaf.optics.nir.reflectance`, not {}",
                    show(other)
                ),
            );
            None
        }
    };

    let given: Vec<&str> = ["values", "range", "random"]
        .into_iter()
        .filter(|k| m.contains_key(*k))
        .collect();
    if from_design {
        if !given.is_empty() {
            ctx.err(
                &at,
                format!(
                    "with a `design` table a parameter gives only `path`: its values are the \
                     table's column `{name}`, not {}",
                    given.join(" and ")
                ),
            );
        }
        let path = path?;
        let changes_geometry = matches!(path.root(), "scene" | "seed");
        // The values are filled in from the table by `parse`.
        return ok.then(|| {
            (
                Parameter {
                    name: name.to_string(),
                    path,
                    source: Source::Design(Vec::new()),
                    changes_geometry,
                },
                Some(Vec::new()),
            )
        });
    }
    if given.len() != 1 {
        ctx.err(
            &at,
            if given.is_empty() {
                "a parameter needs one of `values`, `range` or `random` (or the sweep a `design` \
                 table)"
                    .to_string()
            } else {
                format!(
                    "give one of `values`, `range` or `random`, not {}",
                    given.join(" and ")
                )
            },
        );
        return None;
    }
    let (source, values) = match given[0] {
        "values" => {
            let key = format!("{at}.values");
            match m.get("values") {
                Some(Value::Sequence(s)) if !s.is_empty() => {
                    let mut out = Vec::new();
                    for (i, x) in s.iter().enumerate() {
                        match x {
                            Value::Number(_) if finite(x).is_some() => out.push(x.clone()),
                            _ => {
                                ctx.err(
                                    &format!("{key}[{i}]"),
                                    format!("sweep values are finite numbers, not {}", show(x)),
                                );
                                ok = false;
                            }
                        }
                    }
                    (Source::Values(out.iter().map(num).collect()), Some(out))
                }
                Some(other) => {
                    ctx.err(
                        &key,
                        format!(
                            "`values` is a non-empty list of numbers, not {}",
                            show(other)
                        ),
                    );
                    return None;
                }
                None => unreachable!("checked above"),
            }
        }
        "range" => {
            let key = format!("{at}.range");
            let r = m.get("range").and_then(Value::as_sequence);
            let nums: Option<Vec<&Number>> = r.filter(|r| r.len() == 3).and_then(|r| {
                r.iter()
                    .map(|x| match x {
                        Value::Number(n) if finite(x).is_some() => Some(n),
                        _ => None,
                    })
                    .collect()
            });
            let Some(n) = nums else {
                ctx.err(&key, "`range` is [start, stop, step], three finite numbers");
                return None;
            };
            let (a, b, s) = (
                n[0].as_f64().unwrap_or(f64::NAN),
                n[1].as_f64().unwrap_or(f64::NAN),
                n[2].as_f64().unwrap_or(f64::NAN),
            );
            if s <= 0.0 || b < a {
                ctx.err(
                    &key,
                    format!("`range: [{a}, {b}, {s}]` needs step > 0 and stop ≥ start"),
                );
                return None;
            }
            if range_len(a, b, s) > MAX_POINTS {
                ctx.err(
                    &key,
                    format!("`range: [{a}, {b}, {s}]` has more than {MAX_POINTS} values"),
                );
                return None;
            }
            let vals = range_values(n[0], n[1], n[2]);
            (
                Source::Range {
                    start: a,
                    stop: b,
                    step: s,
                },
                Some(vals),
            )
        }
        _ => {
            let key = format!("{at}.random");
            let r = m.get("random").and_then(Value::as_mapping);
            let Some(r) = r else {
                ctx.err(&key, "`random` is {min: A, max: B}");
                return None;
            };
            check_keys(ctx, &key, r, &["min", "max"]);
            let (lo, hi) = (r.get("min").and_then(finite), r.get("max").and_then(finite));
            match (lo, hi) {
                (Some(lo), Some(hi)) if lo < hi => (Source::Random { min: lo, max: hi }, None),
                (Some(lo), Some(hi)) => {
                    ctx.err(
                        &key,
                        format!("`random` needs min < max, got min {lo}, max {hi}"),
                    );
                    return None;
                }
                _ => {
                    ctx.err(&key, "`random` is {min: A, max: B}, two finite numbers");
                    return None;
                }
            }
        }
    };
    let path = path?;
    if !ok {
        return None;
    }
    let changes_geometry = matches!(path.root(), "scene" | "seed");
    Some((
        Parameter {
            name: name.to_string(),
            path,
            source,
            changes_geometry,
        },
        values,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_stop_on_the_grid_and_round_to_the_written_decimals() {
        let n = |x: f64| Number::from(x);
        let v: Vec<f64> = range_values(&n(0.1), &n(0.5), &n(0.1))
            .iter()
            .map(num)
            .collect();
        assert_eq!(v, [0.1, 0.2, 0.3, 0.4, 0.5]);
        let v: Vec<f64> = range_values(&n(0.0), &n(1.0), &n(0.3))
            .iter()
            .map(num)
            .collect();
        assert_eq!(v, [0.0, 0.3, 0.6, 0.9]);
        let ints = range_values(&Number::from(16), &Number::from(64), &Number::from(16));
        assert!(ints.iter().all(|x| x.is_i64()));
        assert_eq!(
            ints.iter().map(num).collect::<Vec<_>>(),
            [16.0, 32.0, 48.0, 64.0]
        );
    }

    #[test]
    fn latin_hypercube_puts_one_draw_in_every_stratum_and_is_reproducible() {
        let n = 50;
        let a = latin_hypercube(7, "lai", n, 1.0, 6.0);
        assert_eq!(a, latin_hypercube(7, "lai", n, 1.0, 6.0));
        assert_ne!(a, latin_hypercube(8, "lai", n, 1.0, 6.0));
        assert_ne!(a, latin_hypercube(7, "rho", n, 1.0, 6.0));
        let mut strata: Vec<usize> = a
            .iter()
            .map(|x| {
                assert!((1.0..6.0).contains(x), "{x}");
                ((x - 1.0) / 5.0 * n as f64).floor() as usize
            })
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..n).collect::<Vec<_>>());
        // Not in stratum order (shuffled): the first ten are not increasing.
        assert!(a[..10].windows(2).any(|w| w[0] > w[1]));
    }

    #[test]
    fn splitmix_below_is_in_range() {
        let mut r = SplitMix64(1);
        let mut seen = [false; 7];
        for _ in 0..500 {
            seen[r.below(7) as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }
}
