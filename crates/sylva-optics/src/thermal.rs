//! Band-mean Planck radiance and its inverse (PHYSICS.md, "Thermal bands").
//!
//! Radiance is spectral radiance averaged over the band, in W m⁻² sr⁻¹ µm⁻¹:
//! L(T) = (1/(λ2 − λ1)) ∫ B_λ(λ, T) dλ. The integral uses composite Gauss–Legendre quadrature in
//! `f64` (relative error below 1e-12 for bands of the thermal infrared). A band with a tabulated
//! spectral response r weights by it instead: L(T) = ∫ r B_λ dλ / ∫ r dλ
//! ([`response_radiance`]). [`PlanckTable`] tabulates L and dL/dT so that per-pixel inversion is
//! a cubic Hermite solve, accurate to far below 1e-4 K.

use crate::spectrum::{MeanRule, Response};

/// First radiation constant for radiance, 2hc² (W m² sr⁻¹).
pub const C1: f64 = 2.0 * 6.626_070_15e-34 * 299_792_458.0 * 299_792_458.0;
/// Second radiation constant, hc/k (m K).
pub const C2: f64 = 6.626_070_15e-34 * 299_792_458.0 / 1.380_649e-23;

/// Planck's law at one wavelength, with the wavelength's factors worked out once: B_λ(T) =
/// scale / (exp(c / T) − 1) with scale = C1 / λ⁵ (per µm) and c = C2 / λ.
#[derive(Clone, Copy, Debug)]
struct PlanckAt {
    scale: f64,
    c: f64,
}

impl PlanckAt {
    fn new(lambda_um: f64) -> Self {
        let l = lambda_um * 1e-6;
        PlanckAt {
            scale: C1 / l.powi(5) * 1e-6,
            c: C2 / l,
        }
    }

    /// B_λ at `t_k`, W m⁻² sr⁻¹ µm⁻¹.
    fn radiance(self, t_k: f64) -> f64 {
        self.scale / (self.c / t_k).exp_m1()
    }

    /// B_λ and ∂B_λ/∂T at `t_k`.
    fn radiance_and_dt(self, t_k: f64) -> (f64, f64) {
        let x = self.c / t_k;
        let em1 = x.exp_m1();
        let b = self.scale / em1;
        (b, b * (x / t_k) * (em1 + 1.0) / em1)
    }
}

/// Planck's spectral radiance B_λ at wavelength `lambda_um` (µm) and temperature `t_k` (K), in
/// W m⁻² sr⁻¹ µm⁻¹.
pub fn planck(lambda_um: f64, t_k: f64) -> f64 {
    PlanckAt::new(lambda_um).radiance(t_k)
}

/// ∂B_λ/∂T at `lambda_um` and `t_k`, in W m⁻² sr⁻¹ µm⁻¹ K⁻¹.
pub fn planck_dt(lambda_um: f64, t_k: f64) -> f64 {
    PlanckAt::new(lambda_um).radiance_and_dt(t_k).1
}

/// Band-mean spectral radiance over `range_um` = [λ1, λ2] (µm) at `t_k`, W m⁻² sr⁻¹ µm⁻¹.
pub fn band_radiance(range_um: [f64; 2], t_k: f64) -> f64 {
    response_radiance(&Response::Box { range_um }, t_k)
}

/// d(band radiance)/dT, W m⁻² sr⁻¹ µm⁻¹ K⁻¹.
pub fn band_radiance_dt(range_um: [f64; 2], t_k: f64) -> f64 {
    response_radiance_dt(&Response::Box { range_um }, t_k)
}

/// Response-weighted band radiance ∫ r B_λ dλ / ∫ r dλ at `t_k`, W m⁻² sr⁻¹ µm⁻¹; a box
/// response gives exactly [`band_radiance`].
pub fn response_radiance(response: &Response, t_k: f64) -> f64 {
    response.mean_of(|l| planck(l, t_k))
}

/// d([`response_radiance`])/dT, W m⁻² sr⁻¹ µm⁻¹ K⁻¹.
pub fn response_radiance_dt(response: &Response, t_k: f64) -> f64 {
    response.mean_of(|l| planck_dt(l, t_k))
}

/// The temperature whose response-weighted band radiance is `radiance` (bisection on the
/// exact integral); NaN for non-positive radiance.
pub fn response_temperature_exact(response: &Response, radiance: f64) -> f64 {
    temperature_exact(&response.mean_rule(), radiance)
}

/// [`response_temperature_exact`] with the response's rule built.
fn temperature_exact(rule: &MeanRule, radiance: f64) -> f64 {
    if radiance.is_nan() || radiance <= 0.0 {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (1.0f64, 20_000.0f64);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if rule.mean_of(|l| planck(l, mid)) < radiance {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The temperature whose band radiance is `radiance`, by bisection on the exact integral
/// (slow; [`PlanckTable::temperature`] is the per-pixel path). NaN for non-positive radiance.
pub fn band_temperature_exact(range_um: [f64; 2], radiance: f64) -> f64 {
    response_temperature_exact(&Response::Box { range_um }, radiance)
}

/// Brightness temperature by the band-centre approximation the peer models use: Planck inverted
/// in closed form at λc = (λ1 + λ2)/2. Kept to show its difference from the band integral.
pub fn band_centre_temperature(range_um: [f64; 2], radiance: f64) -> f64 {
    centre_temperature(0.5 * (range_um[0] + range_um[1]), radiance)
}

/// Planck's B_λ inverted in closed form at the single wavelength `centre_um` (µm): the
/// temperature whose B_λ(λc, T) is `radiance`.
pub fn centre_temperature(centre_um: f64, radiance: f64) -> f64 {
    let l = centre_um * 1e-6;
    C2 / (l * (1.0 + C1 * 1e-6 / (l.powi(5) * radiance)).ln())
}

/// Band radiance and its derivative tabulated on a uniform temperature grid, for fast inversion.
#[derive(Clone, Debug)]
pub struct PlanckTable {
    response: Response,
    /// The response's quadrature rule (and centre), built once.
    rule: MeanRule,
    t0: f64,
    dt: f64,
    l: Vec<f64>,
    dl: Vec<f64>,
    /// Per cell [i − 1, i] (index i − 1) the cubic Hermite interpolant of L in power form,
    /// L(s) = c0 + s (c1 + s (c2 + s c3)) for s in [0, 1] across the cell.
    cubic: Vec<[f64; 4]>,
    /// Where to start looking for a radiance's cell: the radiance's leading bits (its f64 bit
    /// pattern shifted right by `key_shift`, a piecewise-linear log₂) less `key0` index this,
    /// the first node whose key is at least the radiance's ([`PlanckTable::cell`]).
    start: Vec<u16>,
    key0: u64,
    key_shift: u32,
}

impl PlanckTable {
    /// Lowest tabulated temperature (K); outside the table the exact bisection is used.
    pub const T_MIN: f64 = 150.0;
    /// Highest tabulated temperature (K).
    pub const T_MAX: f64 = 450.0;

    /// Tabulates the band `range_um` (µm) from 150 K to 450 K every 0.5 K.
    pub fn new(range_um: [f64; 2]) -> Self {
        Self::for_response(Response::Box { range_um })
    }

    /// Tabulates the response-weighted band radiance of `response` from 150 K to 450 K every
    /// 0.5 K (a box response is [`PlanckTable::new`]).
    pub fn for_response(response: Response) -> Self {
        let dt = 0.5;
        let n = ((Self::T_MAX - Self::T_MIN) / dt) as usize + 1;
        let rule = response.mean_rule();
        let nodes: Vec<(PlanckAt, f64)> =
            rule.nodes().map(|(l, w)| (PlanckAt::new(l), w)).collect();
        let (l, dl): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|i| {
                let t = Self::T_MIN + i as f64 * dt;
                nodes.iter().fold((0.0, 0.0), |(l, dl), (p, w)| {
                    let (b, db) = p.radiance_and_dt(t);
                    (l + w * b, dl + w * db)
                })
            })
            .unzip();
        let cubic = (1..n)
            .map(|i| {
                let (l0, l1) = (l[i - 1], l[i]);
                let (d0, d1) = (dl[i - 1] * dt, dl[i] * dt);
                [
                    l0,
                    d0,
                    3.0 * (l1 - l0) - 2.0 * d0 - d1,
                    2.0 * (l0 - l1) + d0 + d1,
                ]
            })
            .collect();
        // The finest key (most mantissa bits) whose index stays small: 256 keys an octave for
        // thermal-infrared bands, where a key spans well under one 0.5 K cell.
        let key_shift = (44..=52)
            .find(|&shift| (l[n - 1].to_bits() >> shift) - (l[0].to_bits() >> shift) < 8192)
            .unwrap_or(52);
        let key0 = l[0].to_bits() >> key_shift;
        let keys = ((l[n - 1].to_bits() >> key_shift) - key0 + 1) as usize;
        let start = (0..keys)
            .map(|k| l.partition_point(|v| (v.to_bits() >> key_shift) - key0 < k as u64) as u16)
            .collect();
        PlanckTable {
            t0: Self::T_MIN,
            dt,
            l,
            dl,
            cubic,
            start,
            key0,
            key_shift,
            response,
            rule,
        }
    }

    /// The band this table is for (µm): the box, or the support of the response.
    pub fn range_um(&self) -> [f64; 2] {
        self.response.support_um()
    }

    /// The band's response.
    pub fn response(&self) -> &Response {
        &self.response
    }

    /// The band's centre (µm) for the band-centre approximation ([`MeanRule::centre_um`]).
    pub fn centre_um(&self) -> f64 {
        self.rule.centre_um()
    }

    /// The band-centre brightness temperature of `radiance` ([`centre_temperature`] at
    /// [`PlanckTable::centre_um`]); for a box band exactly [`band_centre_temperature`].
    pub fn centre_temperature(&self, radiance: f64) -> f64 {
        centre_temperature(self.centre_um(), radiance)
    }

    /// Band radiance at `t_k` (exact integral; cheap enough for per-material constants).
    pub fn radiance(&self, t_k: f64) -> f64 {
        self.rule.mean_of(|l| planck(l, t_k))
    }

    /// Brightness temperature of `radiance` (K), to better than 1e-6 K inside the table; NaN for
    /// non-positive or NaN radiance.
    pub fn temperature(&self, radiance: f64) -> f64 {
        self.invert(radiance).0
    }

    /// The tabulated cell i (the root lies between nodes i − 1 and i) of a radiance inside the
    /// table: the first node whose radiance is at least `radiance`, at least 1. Starts at the
    /// node its key indexes (no node before it reaches `radiance`) and steps on; in the
    /// thermal infrared that is the cell itself or the next.
    fn cell(&self, radiance: f64) -> usize {
        let key = (radiance.to_bits() >> self.key_shift) - self.key0;
        let mut i = self.start[key as usize] as usize;
        while self.l[i] < radiance {
            i += 1;
        }
        i.max(1)
    }

    /// The brightness temperature of `radiance` and dL/dT there (the interpolant's derivative
    /// inside the table, the exact integral's outside it).
    fn invert(&self, radiance: f64) -> (f64, f64) {
        if radiance.is_nan() || radiance <= 0.0 {
            return (f64::NAN, f64::NAN);
        }
        let last = self.l.len() - 1;
        if radiance < self.l[0] || radiance > self.l[last] {
            let t = temperature_exact(&self.rule, radiance);
            return (t, self.exact_dt(t));
        }
        let i = self.cell(radiance);
        let [c0, c1, c2, c3] = self.cubic[i - 1];
        let slope = |s: f64| c1 + s * (2.0 * c2 + s * 3.0 * c3);
        // Newton on the cubic from the chord's root. The cubic is close to its chord over a
        // 0.5 K cell: in 7.5–14 µm the first step is below 1e-3 of the cell and the second
        // below 3e-9, and a step δ leaves an error of about 4e-3 δ², so stopping after a step
        // below 1e-7 leaves far less than f64 resolves (two steps in the thermal infrared).
        let (l0, l1) = (self.l[i - 1], self.l[i]);
        let mut s = ((radiance - l0) / (l1 - l0)).clamp(0.0, 1.0);
        for _ in 0..8 {
            let step = (c0 + s * (c1 + s * (c2 + s * c3)) - radiance) / slope(s);
            s = (s - step).clamp(0.0, 1.0);
            if step.abs() < 1e-7 {
                break;
            }
        }
        (self.t0 + (i as f64 - 1.0 + s) * self.dt, slope(s) / self.dt)
    }

    /// Standard error of a brightness temperature from the radiance's standard error, by the
    /// delta method: σ_T = σ_L / (dL/dT).
    pub fn temperature_stderr(&self, radiance: f64, radiance_stderr: f64) -> f64 {
        self.temperature_with_stderr(radiance, radiance_stderr).1
    }

    /// [`Self::temperature`] and [`Self::temperature_stderr`] together, inverting once; dL/dT
    /// is the interpolant's at the root (relative error below 1e-6 in the thermal infrared).
    pub fn temperature_with_stderr(&self, radiance: f64, radiance_stderr: f64) -> (f64, f64) {
        let (t, dl_dt) = self.invert(radiance);
        (t, radiance_stderr / dl_dt)
    }

    /// d(band radiance)/dT at `t_k` by the exact integral.
    fn exact_dt(&self, t_k: f64) -> f64 {
        self.rule.mean_of(|l| planck_dt(l, t_k))
    }

    /// d(band radiance)/dT at `t_k`: linear interpolation of the tabulated derivative inside
    /// the table (relative error below 1e-4 from 150 K up, cheap enough per pixel; ample for a
    /// standard error), the exact integral
    /// outside it.
    pub fn radiance_dt(&self, t_k: f64) -> f64 {
        let last = self.dl.len() - 1;
        if !(Self::T_MIN..=Self::T_MAX).contains(&t_k) {
            return self.exact_dt(t_k);
        }
        // x ≥ 0 here, so truncation is the floor.
        let x = (t_k - self.t0) / self.dt;
        let i = (x as usize).min(last - 1);
        let f = x - i as f64;
        self.dl[i] * (1.0 - f) + self.dl[i + 1] * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stefan_boltzmann_over_all_wavelengths() {
        // ∫ B_λ dλ over (0.5, 1000) µm at 300 K is σT⁴/π to within the tails (< 1e-4).
        let t = 300.0;
        let total = band_radiance([0.5, 1000.0], t) * (1000.0 - 0.5);
        let sigma = 5.670_374_419e-8;
        let expected = sigma * t.powi(4) / std::f64::consts::PI;
        assert!(
            (total / expected - 1.0).abs() < 1e-3,
            "{total} vs {expected}"
        );
    }

    #[test]
    fn table_inverts_to_a_micro_kelvin() {
        let table = PlanckTable::new([7.5, 14.0]);
        let mut t = 250.0;
        while t <= 340.0 {
            let back = table.temperature(band_radiance([7.5, 14.0], t));
            assert!((back - t).abs() < 1e-6, "{t} -> {back}");
            t += 0.37;
        }
    }

    #[test]
    fn every_cell_is_found_from_the_radiance_key() {
        // Thermal infrared, mid-wave and a short-wave band (2^56 in radiance over the table, so
        // a coarser key): every node and every cell's midpoint inverts to its temperature
        // (to the interpolant's accuracy, which is coarser at 1.6 µm and 150 K), and its
        // derivative is the integral's.
        for (range, tol) in [([7.5, 14.0], 1e-6), ([3.5, 4.0], 1e-6), ([1.5, 1.7], 1e-5)] {
            let table = PlanckTable::new(range);
            for i in 0..table.l.len() {
                let t = PlanckTable::T_MIN + 0.5 * i as f64;
                let back = table.temperature(table.l[i]);
                assert!((back - t).abs() < 1e-9, "{range:?} node {i}: {back}");
                if i > 0 {
                    let tm = t - 0.25;
                    let (back, dl) = table.invert(table.radiance(tm));
                    assert!((back - tm).abs() < tol, "{range:?} {tm} K: {back}");
                    let exact = response_radiance_dt(table.response(), tm);
                    assert!(
                        (dl / exact - 1.0).abs() < 10.0 * tol,
                        "{range:?} {tm} K: {dl}"
                    );
                }
            }
        }
    }

    #[test]
    fn band_radiance_matches_the_planck_table() {
        // tests/data/analytic/planck_band_7p5_14um.csv: band-mean radiance
        // (W m⁻² sr⁻¹ µm⁻¹) over 7.5–14 µm for 250–340 K, and B_λ at 10 and 11 µm.
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/analytic/planck_band_7p5_14um.csv"
        );
        let text = std::fs::read_to_string(path)
            .expect("tests/data/analytic/planck_band_7p5_14um.csv is in the repository");
        let mut rows = 0;
        for line in text.lines().skip(1) {
            let c: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse().expect("a number"))
                .collect();
            let t = c[0];
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            assert!(
                rel(band_radiance([7.5, 14.0], t), c[2]) < 1e-4,
                "{t} K band mean"
            );
            assert!(
                rel(band_radiance([7.5, 14.0], t) * 6.5, c[1]) < 1e-4,
                "{t} K band integral"
            );
            assert!(rel(planck(10.0, t), c[3]) < 1e-4, "{t} K at 10 µm");
            assert!(rel(planck(11.0, t), c[4]) < 1e-4, "{t} K at 11 µm");
            rows += 1;
        }
        assert!(rows >= 10, "the table has its rows");
    }

    #[test]
    fn a_flat_response_table_is_the_box_band() {
        use crate::spectrum::{Bounds, Spectrum};
        // A response of 1 on 8–14 µm with 1 nm steps is the box: the same band radiance.
        let nm: Vec<f64> = (8000..=14000).map(f64::from).collect();
        let r = Response::Table(
            Spectrum::new(nm.clone(), vec![1.0; nm.len()], Bounds::NonNegative).unwrap(),
        );
        for t in [250.0, 300.0, 340.0] {
            let a = response_radiance(&r, t);
            let b = band_radiance([8.0, 14.0], t);
            assert!((a / b - 1.0).abs() < 1e-12, "{t}: {a} vs {b}");
        }
    }

    #[test]
    fn a_triangle_response_weights_planck_and_inverts() {
        use crate::spectrum::{Bounds, Spectrum};
        // Triangle 10–11–12 µm: the weighted mean of B_λ, against a fine midpoint sum.
        let r = Response::Table(
            Spectrum::new(
                vec![10_000.0, 11_000.0, 12_000.0],
                vec![0.0, 1.0, 0.0],
                Bounds::NonNegative,
            )
            .unwrap(),
        );
        let t = 300.0;
        let n = 200_000;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            let l = 10.0 + (i as f64 + 0.5) * 2.0 / n as f64;
            let w = 1.0 - (l - 11.0).abs();
            num += w * planck(l, t);
            den += w;
        }
        let exact = num / den;
        let got = response_radiance(&r, t);
        assert!((got / exact - 1.0).abs() < 1e-9, "{got} vs {exact}");
        // Not the box mean over 10–12 µm.
        assert!((got / band_radiance([10.0, 12.0], t) - 1.0).abs() > 1e-4);
        let table = PlanckTable::for_response(r);
        assert_eq!(table.range_um(), [10.0, 12.0]);
        let back = table.temperature(got);
        assert!((back - t).abs() < 1e-6, "{back}");
        assert!(
            (table.radiance_dt(t) / response_radiance_dt(table.response(), t) - 1.0).abs() < 1e-4
        );
    }

    #[test]
    fn a_bundled_tirs_response_round_trips_and_has_its_own_centre() {
        // Landsat 8 TIRS B10 at 1 nm (5001 samples): the table inverts its own radiance, its
        // derivative matches the integral, and the band centre is the response's, not the
        // 9–14 µm table's midpoint.
        let (_, s) = &crate::srf::sensor("landsat-8-tirs").unwrap()[0];
        let table = PlanckTable::for_response(Response::Table(s.clone()));
        let mut t = 200.0;
        while t <= 400.0 {
            let back = table.temperature(table.radiance(t));
            assert!((back - t).abs() < 1e-6, "{t} -> {back}");
            let exact = response_radiance_dt(table.response(), t);
            assert!((table.radiance_dt(t) / exact - 1.0).abs() < 1e-4, "{t}");
            t += 7.3;
        }
        assert_eq!(table.range_um(), [9.0, 14.0]);
        let c = table.centre_um();
        assert!((c - 10.9).abs() < 0.1, "{c}");
        let l = table.radiance(300.0);
        assert!((table.centre_temperature(l) - centre_temperature(c, l)).abs() < 1e-12);
        // A box's centre is its midpoint, as before.
        let b = PlanckTable::new([8.0, 14.0]);
        assert_eq!(b.centre_um(), 11.0);
        assert_eq!(
            b.centre_temperature(l),
            band_centre_temperature([8.0, 14.0], l)
        );
    }

    #[test]
    fn band_centre_inverts_its_own_planck() {
        let r = [10.0, 12.0];
        let l = planck(11.0, 300.0);
        assert!((band_centre_temperature(r, l) - 300.0).abs() < 1e-9);
    }

    #[test]
    fn tabulated_derivative_matches_the_integral() {
        let t = PlanckTable::new([8.0, 14.0]);
        let mut k = 0.0f64;
        for step in 0..200 {
            let tk = 151.3 + step as f64 * 1.49;
            let exact = band_radiance_dt([8.0, 14.0], tk);
            let rel = (t.radiance_dt(tk) / exact - 1.0).abs();
            k = k.max(rel);
        }
        assert!(k < 1e-4, "worst relative error {k}");
        // Outside the table: the exact integral.
        assert_eq!(t.radiance_dt(500.0), band_radiance_dt([8.0, 14.0], 500.0));
        assert!(t.radiance_dt(f64::NAN).is_nan());
    }
}
