//! Spectra and band averages (docs/EXPERIMENTS.md, "Spectra").
//!
//! A [`Spectrum`] is a tabulated function of wavelength, linear between its samples and
//! undefined outside them. A band's [`Response`] is a box over `range_um` or a tabulated
//! spectral response function (SRF). A band's value of a spectrum s is its response-weighted
//! mean, for reflective bands also weighted by the solar spectrum E (the default
//! [`solar_spectrum`]):
//!
//!   s̄ = ∫ s(λ) r(λ) E(λ) dλ / ∫ r(λ) E(λ) dλ.
//!
//! The integrals are exact for the piecewise-linear interpolants: between consecutive knots of
//! s, r and E all three are linear, their product a cubic, which Simpson's rule integrates
//! exactly. Thermal bands weight by the response alone ([`Response::mean_of`]).
//!
//! Key design decision: wavelengths are stored in nm (the unit of the bundled tables); a CSV
//! states its unit in the header (`wavelength_nm` or `wavelength_um`). This module runs once per
//! experiment, not per path: it allocates and parses, unlike the rest of the crate, but does no
//! I/O (the bundled tables are compiled in).

use std::fmt;
use std::sync::OnceLock;

/// A problem with a spectrum: what is wrong and, when it concerns one sample, its index.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectrumError {
    /// The 0-based index of the offending sample, if one is to blame.
    pub index: Option<usize>,
    /// What is wrong, lower case, no trailing period.
    pub message: String,
}

impl fmt::Display for SpectrumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// A problem in a CSV table, with its 1-based line.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvError {
    /// 1-based line of the text.
    pub line: usize,
    /// What is wrong, lower case, no trailing period.
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

/// Which values a spectrum may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bounds {
    /// 0 ≤ v ≤ 1: reflectance, transmittance, emissivity.
    UnitInterval,
    /// v ≥ 0 with some v > 0: a spectral response or an irradiance.
    NonNegative,
}

/// A tabulated function of wavelength: strictly increasing wavelengths (nm), finite values,
/// linear between samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    nm: Vec<f64>,
    values: Vec<f64>,
}

impl Spectrum {
    /// A spectrum from wavelengths in nm and values, checked: at least two samples, finite
    /// positive strictly increasing wavelengths, finite values within `bounds`.
    pub fn new(nm: Vec<f64>, values: Vec<f64>, bounds: Bounds) -> Result<Self, SpectrumError> {
        let err = |index, message: String| Err(SpectrumError { index, message });
        if nm.len() != values.len() {
            return err(
                None,
                format!(
                    "{} wavelengths but {} values: give one value per wavelength",
                    nm.len(),
                    values.len()
                ),
            );
        }
        if nm.len() < 2 {
            return err(None, "a spectrum needs at least two samples".into());
        }
        for (i, &w) in nm.iter().enumerate() {
            if !w.is_finite() || w <= 0.0 {
                return err(Some(i), format!("wavelength {w} is not a positive number"));
            }
            if i > 0 && w <= nm[i - 1] {
                return err(
                    Some(i),
                    format!("wavelengths must increase: {w} nm follows {} nm", nm[i - 1]),
                );
            }
        }
        for (i, &v) in values.iter().enumerate() {
            let ok = v.is_finite()
                && match bounds {
                    Bounds::UnitInterval => (0.0..=1.0).contains(&v),
                    Bounds::NonNegative => v >= 0.0,
                };
            if !ok {
                let want = match bounds {
                    Bounds::UnitInterval => "in [0, 1]",
                    Bounds::NonNegative => "a number ≥ 0",
                };
                return err(Some(i), format!("value {v} at {} nm must be {want}", nm[i]));
            }
        }
        if bounds == Bounds::NonNegative && values.iter().all(|&v| v == 0.0) {
            return err(
                None,
                "every value is 0: a response needs a positive value".into(),
            );
        }
        Ok(Spectrum { nm, values })
    }

    /// A model's output, trusted to be ordered and in range (PROSPECT-D's 1 nm grid).
    pub(crate) fn from_model(nm: Vec<f64>, values: Vec<f64>) -> Self {
        debug_assert_eq!(nm.len(), values.len());
        Spectrum { nm, values }
    }

    /// A constant spectrum over `range_nm` (for tests and box bands).
    pub fn constant(range_nm: [f64; 2], v: f64) -> Self {
        Spectrum {
            nm: range_nm.to_vec(),
            values: vec![v, v],
        }
    }

    /// Parses a two-column CSV `wavelength_nm,NAME` or `wavelength_um,NAME` (the header states
    /// the unit; `#` lines and blank lines are skipped). Errors name the line.
    pub fn parse_csv(text: &str, bounds: Bounds) -> Result<Self, CsvError> {
        let mut rows = Rows::new(text);
        let (hline, header) = rows.next_row().ok_or(CsvError {
            line: 1,
            message: "empty table: expected a header `wavelength_nm,value`".into(),
        })?;
        if header.len() != 2 {
            return Err(CsvError {
                line: hline,
                message: format!(
                    "expected the header `wavelength_nm,value` (or `wavelength_um,value`), not \
                     `{}`",
                    header.join(",")
                ),
            });
        }
        let scale = unit_scale(&header[0], hline)?;
        let (mut nm, mut values, mut lines) = (Vec::new(), Vec::new(), Vec::new());
        while let Some((line, row)) = rows.next_row() {
            if row.len() != 2 {
                return Err(CsvError {
                    line,
                    message: format!("expected 2 fields, found {}", row.len()),
                });
            }
            nm.push(number(&row[0], line)? * scale);
            values.push(number(&row[1], line)?);
            lines.push(line);
        }
        Spectrum::new(nm, values, bounds).map_err(|e| CsvError {
            line: e.index.map_or(hline, |i| lines[i]),
            message: e.message,
        })
    }

    /// Wavelengths (nm).
    pub fn wavelengths_nm(&self) -> &[f64] {
        &self.nm
    }

    /// Values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// [first, last] wavelength (nm).
    pub fn range_nm(&self) -> [f64; 2] {
        [self.nm[0], self.nm[self.nm.len() - 1]]
    }

    /// Whether the spectrum is defined on all of `range_nm`.
    pub fn covers(&self, range_nm: [f64; 2]) -> bool {
        let [a, b] = self.range_nm();
        a <= range_nm[0] && range_nm[1] <= b
    }

    /// The linear interpolant at `nm`; 0 outside the samples.
    pub fn at(&self, nm: f64) -> f64 {
        let [a, b] = self.range_nm();
        if !(a..=b).contains(&nm) {
            return 0.0;
        }
        let i = self
            .nm
            .partition_point(|&w| w <= nm)
            .clamp(1, self.nm.len() - 1);
        let (x0, x1) = (self.nm[i - 1], self.nm[i]);
        let (y0, y1) = (self.values[i - 1], self.values[i]);
        if nm == x1 {
            return y1;
        }
        y0 + (y1 - y0) * (nm - x0) / (x1 - x0)
    }
}

/// A band's spectral response.
#[derive(Clone, Debug, PartialEq)]
pub enum Response {
    /// 1 on [λ1, λ2] (µm), 0 elsewhere: a band given by its `range_um`.
    Box {
        /// [λ1, λ2] (µm).
        range_um: [f64; 2],
    },
    /// A tabulated relative response (any scale, ≥ 0).
    Table(Spectrum),
}

impl Response {
    /// Where the response is not 0 (nm): the box, or from the last zero sample before the
    /// first positive one to the first zero sample after the last positive one. A table with
    /// no positive value (which [`Bounds::NonNegative`] refuses, but [`Bounds::UnitInterval`]
    /// takes) is 0 everywhere: its support is the whole table, over which
    /// [`Response::band_mean`] then finds the weights integrate to 0.
    pub fn support_nm(&self) -> [f64; 2] {
        match self {
            Response::Box { range_um } => [range_um[0] * 1000.0, range_um[1] * 1000.0],
            Response::Table(s) => {
                let v = s.values();
                let w = s.wavelengths_nm();
                match (
                    v.iter().position(|&x| x > 0.0),
                    v.iter().rposition(|&x| x > 0.0),
                ) {
                    (Some(first), Some(last)) => {
                        [w[first.saturating_sub(1)], w[(last + 1).min(w.len() - 1)]]
                    }
                    _ => s.range_nm(),
                }
            }
        }
    }

    /// [`Response::support_nm`] in µm.
    pub fn support_um(&self) -> [f64; 2] {
        match self {
            Response::Box { range_um } => *range_um,
            r => {
                let [a, b] = r.support_nm();
                [a / 1000.0, b / 1000.0]
            }
        }
    }

    /// The response at `nm`.
    pub fn at(&self, nm: f64) -> f64 {
        match self {
            Response::Box { .. } => {
                let [a, b] = self.support_nm();
                if (a..=b).contains(&nm) {
                    1.0
                } else {
                    0.0
                }
            }
            Response::Table(s) => s.at(nm),
        }
    }

    /// The response's knots within its support (nm), the support's ends included.
    fn knots(&self) -> Vec<f64> {
        let [a, b] = self.support_nm();
        match self {
            Response::Box { .. } => vec![a, b],
            Response::Table(s) => s
                .wavelengths_nm()
                .iter()
                .copied()
                .filter(|&w| a <= w && w <= b)
                .collect(),
        }
    }

    /// The band value of `s`: its mean weighted by this response and, when given, by `weight`
    /// (the solar spectrum of a reflective band). Exact for the linear interpolants.
    ///
    /// # Errors
    /// When `s` or `weight` does not cover the response's support, or the weights integrate
    /// to 0 there; the message names both ranges.
    pub fn band_mean(&self, s: &Spectrum, weight: Option<&Spectrum>) -> Result<f64, String> {
        let support = self.support_nm();
        let show = |r: [f64; 2]| format!("{}–{} nm", r[0], r[1]);
        if !s.covers(support) {
            return Err(format!(
                "the spectrum covers {} but the band's response spans {}",
                show(s.range_nm()),
                show(support)
            ));
        }
        if let Some(w) = weight {
            if !w.covers(support) {
                return Err(format!(
                    "the solar spectrum covers {} but the band's response spans {}",
                    show(w.range_nm()),
                    show(support)
                ));
            }
        }
        let mut knots = self.knots();
        let inside = |w: &f64| support[0] < *w && *w < support[1];
        knots.extend(s.wavelengths_nm().iter().filter(|w| inside(w)));
        if let Some(w) = weight {
            knots.extend(w.wavelengths_nm().iter().filter(|w| inside(w)));
        }
        knots.sort_by(f64::total_cmp);
        knots.dedup();
        let wt = |x: f64| self.at(x) * weight.map_or(1.0, |w| w.at(x));
        let (mut num, mut den) = (0.0, 0.0);
        for k in knots.windows(2) {
            let (a, b) = (k[0], k[1]);
            let m = 0.5 * (a + b);
            // Simpson on [a, b]; the response of a box jumps at its ends, so its inside
            // value is taken there.
            let (wa, wm, wb) = match self {
                Response::Box { .. } => {
                    let e = |x: f64| weight.map_or(1.0, |w| w.at(x));
                    (e(a), e(m), e(b))
                }
                Response::Table(_) => (wt(a), wt(m), wt(b)),
            };
            let h = (b - a) / 6.0;
            den += h * (wa + 4.0 * wm + wb);
            num += h * (wa * s.at(a) + 4.0 * wm * s.at(m) + wb * s.at(b));
        }
        if den <= 0.0 {
            return Err(format!(
                "the weights integrate to 0 over the band's response ({})",
                show(support)
            ));
        }
        Ok(num / den)
    }

    /// The response-weighted mean of `f(λ_µm)`: ∫ r f dλ / ∫ r dλ, by
    /// [`Response::mean_rule`]. Build the rule once where one response meets many `f`.
    pub fn mean_of(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.mean_rule().mean_of(f)
    }

    /// The quadrature rule of [`Response::mean_of`]: 8-point Gauss–Legendre on equal pieces
    /// of at most [`RULE_PIECE_UM`] across the support, with weights that carry the response.
    ///
    /// A box's weights are the Gauss–Legendre ones. A table's are those of product
    /// integration: node k's weight is ∫ r ℓ_k dλ / ∫ r dλ, with ℓ_k the Lagrange polynomial
    /// of the node's piece, integrated between the table's knots (where r is linear) by 4-point
    /// Gauss–Legendre on pieces of at most 10 nm. The rule is exact for `f` of degree 7 on each
    /// piece (a box's for degree 15); for Planck's function it stays within 1e-12 of the direct
    /// integral over every segment for every bundled thermal band (the tests), while a 1 nm
    /// table costs 160 nodes per µm instead of 4 per segment. A table that is 0 everywhere has
    /// NaN weights.
    pub fn mean_rule(&self) -> MeanRule {
        let [a, b] = self.support_um();
        let n = (((b - a) / RULE_PIECE_UM).ceil() as usize).max(1);
        let h = (b - a) / n as f64;
        let mid = |i: usize| a + (i as f64 + 0.5) * h;
        let nodes_um: Vec<f64> = (0..n)
            .flat_map(|i| GL8_NODES.iter().map(move |x| mid(i) + 0.5 * h * x))
            .collect();
        let weights: Vec<f64> = match self {
            Response::Box { .. } => (0..n)
                .flat_map(|_| GL8_WEIGHTS.iter().map(|w| w * 0.5 * h / (b - a)))
                .collect(),
            Response::Table(s) => {
                let mut weights = vec![0.0; 8 * n];
                let mut den = 0.0;
                for k in self.knots().windows(2) {
                    let (ka, kb) = (k[0], k[1]);
                    let m = ((kb - ka) / 10.0).ceil().max(1.0) as usize;
                    let hk = (kb - ka) / m as f64;
                    for j in 0..m {
                        let kmid = ka + (j as f64 + 0.5) * hk;
                        for (x, w) in GL_NODES.iter().zip(GL_WEIGHTS) {
                            let nm = kmid + 0.5 * hk * x;
                            let wr = w * 0.5 * hk * s.at(nm);
                            den += wr;
                            // The node's piece, and its place there on [−1, 1].
                            let l = nm / 1000.0;
                            let i = (((l - a) / h) as usize).min(n - 1);
                            let u = (l - mid(i)) / (0.5 * h);
                            for (q, weight) in weights[8 * i..8 * i + 8].iter_mut().enumerate() {
                                *weight += wr * lagrange8(q, u);
                            }
                        }
                    }
                }
                weights.iter_mut().for_each(|w| *w /= den);
                weights
            }
        };
        let centre_um = match self {
            Response::Box { range_um } => 0.5 * (range_um[0] + range_um[1]),
            Response::Table(_) => nodes_um.iter().zip(&weights).map(|(l, w)| w * l).sum(),
        };
        MeanRule {
            nodes_um,
            weights,
            centre_um,
        }
    }

    /// The band's centre (µm) ([`MeanRule::centre_um`]).
    pub fn centre_um(&self) -> f64 {
        self.mean_rule().centre_um()
    }
}

/// The widest piece (µm) of [`Response::mean_rule`].
pub const RULE_PIECE_UM: f64 = 0.05;

/// The Lagrange polynomial of 8-point Gauss–Legendre node `k` at `u` in [−1, 1].
fn lagrange8(k: usize, u: f64) -> f64 {
    let xk = GL8_NODES[k];
    GL8_NODES
        .iter()
        .enumerate()
        .filter(|&(m, _)| m != k)
        .map(|(_, &xm)| (u - xm) / (xk - xm))
        .product()
}

/// A quadrature rule for a response-weighted mean ([`Response::mean_rule`]): nodes λᵢ (µm) and
/// weights wᵢ that sum to 1, with Σ wᵢ f(λᵢ) ≈ ∫ r f dλ / ∫ r dλ.
#[derive(Clone, Debug, PartialEq)]
pub struct MeanRule {
    nodes_um: Vec<f64>,
    weights: Vec<f64>,
    centre_um: f64,
}

impl MeanRule {
    /// The nodes (µm) and their weights.
    pub fn nodes(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.nodes_um
            .iter()
            .copied()
            .zip(self.weights.iter().copied())
    }

    /// The band's centre (µm), as the band-centre approximation and band placement take it:
    /// (λ1 + λ2)/2 of a box, the response-weighted mean wavelength ∫ r λ dλ / ∫ r dλ of a
    /// table.
    pub fn centre_um(&self) -> f64 {
        self.centre_um
    }

    /// Σ wᵢ f(λᵢ): the response-weighted mean of `f(λ_µm)`.
    pub fn mean_of(&self, f: impl Fn(f64) -> f64) -> f64 {
        self.nodes().map(|(l, w)| w * f(l)).sum()
    }
}

/// 8-point Gauss–Legendre on [−1, 1] (exact to degree 15).
const GL8_NODES: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL8_WEIGHTS: [f64; 8] = [
    0.101_228_536_290_376_3,
    0.222_381_034_453_374_5,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];
/// 4-point Gauss–Legendre on [−1, 1] (exact to degree 7).
const GL_NODES: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const GL_WEIGHTS: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// The default solar spectrum of reflective bands: the ASTM G173-03 extraterrestrial spectral
/// irradiance (W m⁻² nm⁻¹, 280–4000 nm; data/spectra/README.md).
pub fn solar_spectrum() -> &'static Spectrum {
    static SOLAR: OnceLock<Spectrum> = OnceLock::new();
    SOLAR.get_or_init(|| {
        Spectrum::parse_csv(
            include_str!("../../../data/spectra/solar-astm-g173-etr.csv"),
            Bounds::NonNegative,
        )
        .expect("the bundled solar spectrum parses")
    })
}

/// The unit scale of a wavelength header: `wavelength_nm` → 1, `wavelength_um` → 1000.
fn unit_scale(header: &str, line: usize) -> Result<f64, CsvError> {
    match header {
        "wavelength_nm" => Ok(1.0),
        "wavelength_um" | "wavelength_µm" => Ok(1000.0),
        h => Err(CsvError {
            line,
            message: format!(
                "the first column must be `wavelength_nm` or `wavelength_um` (its unit), not \
                 `{h}`"
            ),
        }),
    }
}

fn number(field: &str, line: usize) -> Result<f64, CsvError> {
    field.parse::<f64>().map_err(|_| CsvError {
        line,
        message: format!("`{field}` is not a number"),
    })
}

/// The non-blank, non-`#` lines of a CSV text, split at commas and trimmed, with their 1-based
/// line numbers.
pub(crate) struct Rows<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
}

impl<'a> Rows<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Rows {
            lines: text.lines().enumerate(),
        }
    }

    pub(crate) fn next_row(&mut self) -> Option<(usize, Vec<String>)> {
        for (i, l) in self.lines.by_ref() {
            let l = l.trim().trim_start_matches('\u{feff}');
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            return Some((i + 1, l.split(',').map(|f| f.trim().to_string()).collect()));
        }
        None
    }
}

/// Parses a long-format table of several bands' responses, `band,wavelength_nm,response` (or
/// `wavelength_um`): each band's rows together, in increasing wavelength. Bands come back in
/// the table's order.
pub fn parse_bands_csv(text: &str) -> Result<Vec<(String, Spectrum)>, CsvError> {
    let mut rows = Rows::new(text);
    let (hline, header) = rows.next_row().ok_or(CsvError {
        line: 1,
        message: "empty table: expected a header `band,wavelength_nm,response`".into(),
    })?;
    if header.len() != 3 || header[0] != "band" {
        return Err(CsvError {
            line: hline,
            message: format!(
                "expected the header `band,wavelength_nm,response` (or `wavelength_um`), not `{}`",
                header.join(",")
            ),
        });
    }
    let scale = unit_scale(&header[1], hline)?;
    let mut out: Vec<(String, Spectrum)> = Vec::new();
    // The band being read: its name, first line, wavelengths, values and their lines.
    type Band = (String, usize, Vec<f64>, Vec<f64>, Vec<usize>);
    let mut cur: Option<Band> = None;
    let finish = |c: Band, out: &mut Vec<(String, Spectrum)>| {
        let (name, first, nm, v, lines) = c;
        let s = Spectrum::new(nm, v, Bounds::NonNegative).map_err(|e| CsvError {
            line: e.index.map_or(first, |i| lines[i]),
            message: format!("band `{name}`: {}", e.message),
        })?;
        out.push((name, s));
        Ok::<(), CsvError>(())
    };
    while let Some((line, row)) = rows.next_row() {
        if row.len() != 3 {
            return Err(CsvError {
                line,
                message: format!("expected 3 fields, found {}", row.len()),
            });
        }
        let name = row[0].clone();
        if name.is_empty() {
            return Err(CsvError {
                line,
                message: "the band name is empty".into(),
            });
        }
        let same = cur.as_ref().is_some_and(|c| c.0 == name);
        if !same {
            if out.iter().any(|(n, _)| *n == name) {
                return Err(CsvError {
                    line,
                    message: format!("band `{name}` appears again: give each band's rows together"),
                });
            }
            if let Some(c) = cur.take() {
                finish(c, &mut out)?;
            }
            cur = Some((name, line, Vec::new(), Vec::new(), Vec::new()));
        }
        let c = cur.as_mut().expect("set above");
        c.2.push(number(&row[1], line)? * scale);
        c.3.push(number(&row[2], line)?);
        c.4.push(line);
    }
    match cur {
        Some(c) => finish(c, &mut out)?,
        None => {
            return Err(CsvError {
                line: hline,
                message: "the table has no rows".into(),
            })
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(nm: &[f64], v: &[f64]) -> Spectrum {
        Spectrum::new(nm.to_vec(), v.to_vec(), Bounds::NonNegative).unwrap()
    }

    #[test]
    fn the_mean_rule_is_exact_for_degree_15_on_one_piece_and_degree_7_on_many() {
        // One piece (0.04 µm): the mean of (λ − 10)^15 over [10, 10.04] is 0.04^15 / 16.
        let one = Response::Box {
            range_um: [10.0, 10.04],
        };
        let got = one.mean_of(|l| (l - 10.0).powi(15));
        let exact = 0.04f64.powi(15) / 16.0;
        assert!((got / exact - 1.0).abs() < 1e-12, "{got} {exact}");
        // 120 pieces over [8, 14]: the mean of λ^7 is (14^8 − 8^8) / (8 · 6).
        let many = Response::Box {
            range_um: [8.0, 14.0],
        };
        let got = many.mean_of(|l| l.powi(7));
        let exact = (14f64.powi(8) - 8f64.powi(8)) / 48.0;
        assert!((got / exact - 1.0).abs() < 1e-13, "{got} {exact}");
        let weights: f64 = many.mean_rule().nodes().map(|(_, w)| w).sum();
        assert!((weights - 1.0).abs() < 1e-14, "{weights}");
    }

    /// ∫ r f dλ / ∫ r dλ by 4-point Gauss–Legendre on pieces of at most 1 nm between the
    /// table's knots: the direct sum that the product rule of `mean_rule` stands in for.
    fn direct_mean(s: &Spectrum, f: impl Fn(f64) -> f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for k in s.wavelengths_nm().windows(2) {
            let m = (k[1] - k[0]).ceil().max(1.0) as usize;
            let h = (k[1] - k[0]) / m as f64;
            for j in 0..m {
                let mid = k[0] + (j as f64 + 0.5) * h;
                for (x, w) in GL_NODES.iter().zip(GL_WEIGHTS) {
                    let nm = mid + 0.5 * h * x;
                    num += w * s.at(nm) * f(nm / 1000.0);
                    den += w * s.at(nm);
                }
            }
        }
        num / den
    }

    #[test]
    fn a_tables_product_rule_matches_the_direct_integral_of_planck() {
        // Every bundled thermal band (1 nm and 50 nm tables) and a coarse triangle whose knots
        // fall inside the rule's pieces, at the ends and middle of the Planck tables' range.
        let mut tables: Vec<Spectrum> = crate::srf::THERMAL_SENSORS
            .iter()
            .flat_map(|name| {
                crate::srf::sensor(name)
                    .unwrap()
                    .iter()
                    .map(|b| b.1.clone())
            })
            .collect();
        tables.push(spec(&[10_013.0, 10_337.0, 11_091.0], &[0.0, 1.0, 0.0]));
        for s in tables {
            let r = Response::Table(s.clone());
            let rule = r.mean_rule();
            for t in [150.0, 300.0, 450.0] {
                let got = rule.mean_of(|l| crate::thermal::planck(l, t));
                let exact = direct_mean(&s, |l| crate::thermal::planck(l, t));
                assert!((got / exact - 1.0).abs() < 1e-12, "{t} K: {got} {exact}");
            }
            let got = rule.mean_of(|l| l);
            let exact = direct_mean(&s, |l| l);
            assert!((got / exact - 1.0).abs() < 1e-13, "centre {got} {exact}");
        }
    }

    #[test]
    fn a_zero_table_as_a_response_has_the_table_as_support_and_no_band_mean() {
        // Fuzz (spectrum_csv): `wavelength_nm,r` with only zeros parses as a reflectance, and
        // `support_nm` of it as a response panicked (`expect("a positive value")`).
        let s = Spectrum::parse_csv(
            "\u{feff}wavelength_nm,r\n650,0\n700,0\n",
            Bounds::UnitInterval,
        )
        .unwrap();
        let r = Response::Table(s.clone());
        assert_eq!(r.support_nm(), [650.0, 700.0]);
        let e = r.band_mean(&s, Some(solar_spectrum())).unwrap_err();
        assert!(e.contains("integrate to 0"), "{e}");
        assert!(
            Spectrum::parse_csv("wavelength_nm,r\n650,0\n700,0\n", Bounds::NonNegative).is_err()
        );
    }

    #[test]
    fn csv_reads_either_unit_and_names_bad_lines() {
        let s = Spectrum::parse_csv(
            "# soil\nwavelength_um,value\n0.4,0.1\n\n0.5,0.2\n",
            Bounds::UnitInterval,
        )
        .unwrap();
        assert_eq!(s.wavelengths_nm(), &[400.0, 500.0]);
        assert!((s.at(450.0) - 0.15).abs() < 1e-15);
        let e = Spectrum::parse_csv(
            "wavelength_nm,value\n400,0.1\n390,0.2\n",
            Bounds::UnitInterval,
        )
        .unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.message.contains("must increase"), "{}", e.message);
        let e = Spectrum::parse_csv(
            "wavelength_nm,value\n400,0.1\n500,1.2\n",
            Bounds::UnitInterval,
        )
        .unwrap_err();
        assert_eq!((e.line, e.message.contains("[0, 1]")), (3, true));
        let e = Spectrum::parse_csv(
            "wavelength_nm,value\n400,-0.1\n500,0.2\n",
            Bounds::UnitInterval,
        )
        .unwrap_err();
        assert_eq!(e.line, 2);
        let e = Spectrum::parse_csv("lambda,value\n400,0.1\n", Bounds::UnitInterval).unwrap_err();
        assert_eq!(e.line, 1);
        let e =
            Spectrum::parse_csv("wavelength_nm,value\n400,x\n", Bounds::UnitInterval).unwrap_err();
        assert_eq!((e.line, e.message.as_str()), (2, "`x` is not a number"));
    }

    #[test]
    fn box_band_mean_of_a_linear_spectrum_is_its_midpoint_value() {
        // s(λ) = λ/1000 on 400–1000 nm, flat weight: the mean over 600–700 nm is 0.65.
        let s = spec(&[400.0, 1000.0], &[0.4, 1.0]);
        let b = Response::Box {
            range_um: [0.6, 0.7],
        };
        let m = b.band_mean(&s, None).unwrap();
        assert!((m - 0.65).abs() < 1e-14, "{m}");
    }

    #[test]
    fn band_mean_is_exact_for_a_triangle_response_and_a_ramp_weight() {
        // r: triangle 0 at 500, 1 at 600, 0 at 700; s = 1 on [500, 600], 0 on [600.5, 700]
        // (a ramp between); E = λ. Closed form by hand with polynomials per piece.
        let r = Response::Table(spec(&[500.0, 600.0, 700.0], &[0.0, 1.0, 0.0]));
        let s = spec(&[400.0, 600.0, 700.0], &[1.0, 1.0, 0.0]);
        let e = spec(&[300.0, 800.0], &[300.0, 800.0]);
        let m = r.band_mean(&s, Some(&e)).unwrap();
        // ∫ r E s and ∫ r E exactly, in closed form:
        // on [500,600]: r = (x−500)/100, s = 1; on [600,700]: r = (700−x)/100, s = (700−x)/100.
        let poly = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
            // composite Simpson with many steps: exact for these cubics anyway
            let n = 1000;
            let h = (b - a) / n as f64;
            (0..n)
                .map(|i| {
                    let x0 = a + i as f64 * h;
                    h / 6.0 * (f(x0) + 4.0 * f(x0 + 0.5 * h) + f(x0 + h))
                })
                .sum::<f64>()
        };
        let num = poly(&|x| (x - 500.0) / 100.0 * x, 500.0, 600.0)
            + poly(&|x| ((700.0 - x) / 100.0).powi(2) * x, 600.0, 700.0);
        let den = poly(&|x| (x - 500.0) / 100.0 * x, 500.0, 600.0)
            + poly(&|x| (700.0 - x) / 100.0 * x, 600.0, 700.0);
        assert!((m - num / den).abs() < 1e-13, "{m} vs {}", num / den);
        // Not the unweighted mean: the weights matter.
        assert!((m - 2.0 / 3.0).abs() > 1e-3);
    }

    #[test]
    fn a_spectrum_short_of_the_response_is_an_error() {
        let r = Response::Table(spec(&[400.0, 410.0, 420.0, 430.0], &[0.0, 1.0, 1.0, 0.0]));
        assert_eq!(r.support_nm(), [400.0, 430.0]);
        let s = spec(&[405.0, 900.0], &[0.1, 0.1]);
        let e = r.band_mean(&s, None).unwrap_err();
        assert!(e.contains("405–900 nm") && e.contains("400–430 nm"), "{e}");
    }

    #[test]
    fn the_solar_spectrum_is_astm_g173() {
        let s = solar_spectrum();
        assert_eq!(s.range_nm(), [280.0, 4000.0]);
        // ASTMG173.csv: 500 nm → 1.916 W m⁻² nm⁻¹ extraterrestrial.
        assert!((s.at(500.0) - 1.916).abs() < 1e-12, "{}", s.at(500.0));
        // Every row is read: the trapezoid integral over 280–4000 nm is 1347.93432 W m⁻²
        // (numpy.trapezoid of the same file; the solar constant 1366.1 less the tails).
        let w = s.wavelengths_nm();
        let v = s.values();
        let total: f64 = (1..w.len())
            .map(|i| 0.5 * (v[i] + v[i - 1]) * (w[i] - w[i - 1]))
            .sum();
        assert!((total - 1_347.934_32).abs() < 1e-6, "{total}");
    }

    #[test]
    fn table_mean_of_a_linear_function_matches_the_centroid() {
        // A triangle response 1000–1100–1200 nm is symmetric: the mean of λ is 1.1 µm.
        let r = Response::Table(spec(&[1000.0, 1100.0, 1200.0], &[0.0, 2.0, 0.0]));
        let m = r.mean_of(|l| l);
        assert!((m - 1.1).abs() < 1e-14, "{m}");
    }

    #[test]
    fn long_tables_split_by_band_and_refuse_interleaving() {
        let t = "band,wavelength_nm,response\nB1,400,0\nB1,410,1\nB1,420,0\nB2,500,1\nB2,510,1\n";
        let b = parse_bands_csv(t).unwrap();
        assert_eq!(b.len(), 2);
        assert_eq!(b[1].0, "B2");
        let e = parse_bands_csv(&format!("{t}B1,430,0\n")).unwrap_err();
        assert_eq!(e.line, 7);
        let e = parse_bands_csv("band,wavelength_nm,response\nB1,400,0\nB1,410,0\n").unwrap_err();
        assert!(e.message.contains("every value is 0"), "{}", e.message);
    }
}
