//! PROSPECT-D leaf optical properties (Féret, Gitelson, Noble & Jacquemoud 2017) with its
//! published coefficient tables (data/spectra/prospect-d.csv, `dataSpec_PDB` of 2017-01-16).
//!
//! The leaf is a plate model (Allen et al. 1969; Jacquemoud & Baret 1990): a compact first
//! layer of refractive index n(λ), lit at the incidence cone α = 40°, and N − 1 further layers
//! combined by Stokes' equations for a real N. A layer's absorption is
//! k(λ) = (Cab kab + Car kcar + Ant kant + Cbrown kbrown + Cw kw + Cm km) / N and its
//! transmissivity for isotropic light τ = (1 − k) e^{−k} + k² E1(k), with E1 the exponential
//! integral. Interface transmissivities are Stern's (1964) t_av(α, n). The output is the leaf's
//! directional-hemispherical reflectance and transmittance from 400 to 2500 nm at 1 nm.

use crate::spectrum::Spectrum;
use std::sync::OnceLock;

/// PROSPECT-D's inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProspectParams {
    /// Leaf structure parameter N (layers, ≥ 1).
    pub n: f64,
    /// Chlorophyll a + b content (µg cm⁻²).
    pub cab: f64,
    /// Carotenoid content (µg cm⁻²).
    pub car: f64,
    /// Anthocyanin content (µg cm⁻²).
    pub ant: f64,
    /// Brown pigment content (arbitrary units).
    pub cbrown: f64,
    /// Equivalent water thickness (cm, = g cm⁻²).
    pub cw: f64,
    /// Dry matter content (g cm⁻²).
    pub cm: f64,
}

/// The accepted range of each parameter, by its YAML name: [lo, hi]. The upper ends are wide
/// of the leaves PROSPECT-D was calibrated and validated on (Féret et al. 2017: Cab up to
/// ~110 µg cm⁻², Car ~30, Ant ~40, Cw ~0.05 cm, Cm ~0.03 g cm⁻²); N < 1 has no meaning in the
/// plate model.
pub const RANGES: [(&str, [f64; 2]); 7] = [
    ("N", [1.0, 4.0]),
    ("cab", [0.0, 200.0]),
    ("car", [0.0, 50.0]),
    ("ant", [0.0, 50.0]),
    ("cbrown", [0.0, 1.0]),
    ("cw", [0.0, 0.2]),
    ("cm", [0.0, 0.1]),
];

impl ProspectParams {
    /// The parameters in the order of [`RANGES`].
    pub fn values(&self) -> [f64; 7] {
        [
            self.n,
            self.cab,
            self.car,
            self.ant,
            self.cbrown,
            self.cw,
            self.cm,
        ]
    }

    /// Every parameter outside its range (or not finite), as (name, message).
    pub fn check(&self) -> Vec<(&'static str, String)> {
        RANGES
            .iter()
            .zip(self.values())
            .filter(|((_, [lo, hi]), v)| !(v.is_finite() && *lo <= *v && *v <= *hi))
            .map(|((name, [lo, hi]), v)| (*name, format!("must be in [{lo}, {hi}], not {v}")))
            .collect()
    }
}

/// The PROSPECT-D coefficient table, one row per nm from 400 to 2500.
struct Coefficients {
    nr: Vec<f64>,
    k: [Vec<f64>; 6],
}

const FIRST_NM: usize = 400;
const LAST_NM: usize = 2500;

fn coefficients() -> &'static Coefficients {
    static C: OnceLock<Coefficients> = OnceLock::new();
    C.get_or_init(|| {
        let text = include_str!("../../../data/spectra/prospect-d.csv");
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("wavelength_nm,nr,kab,kcar,kant,kbrown,kw,km"),
            "the bundled PROSPECT-D table's header"
        );
        let mut nr = Vec::new();
        let mut k: [Vec<f64>; 6] = Default::default();
        for (i, l) in lines.enumerate() {
            let c: Vec<f64> = l
                .split(',')
                .map(|v| v.parse().expect("a number in prospect-d.csv"))
                .collect();
            assert_eq!(c[0] as usize, FIRST_NM + i, "prospect-d.csv is at 1 nm");
            nr.push(c[1]);
            for (j, kj) in k.iter_mut().enumerate() {
                kj.push(c[2 + j]);
            }
        }
        assert_eq!(nr.len(), LAST_NM - FIRST_NM + 1);
        Coefficients { nr, k }
    })
}

/// Euler–Mascheroni constant.
const EULER: f64 = 0.577_215_664_901_532_9;

/// The exponential integral E1(x) = ∫₁^∞ e^{−xt}/t dt for x > 0: its power series up to 1, a
/// continued fraction (modified Lentz) above; relative error ~1e-15.
pub fn e1(x: f64) -> f64 {
    if x <= 1.0 {
        let mut sum = 0.0;
        let mut term = 1.0;
        for k in 1..100 {
            term *= -x / k as f64;
            let add = term / k as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs().max(1e-300) {
                break;
            }
        }
        -EULER - x.ln() - sum
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -((i * i) as f64);
            b += 2.0;
            d = 1.0 / (an * d + b);
            c = b + an / c;
            let del = c * d;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        h * (-x).exp()
    }
}

/// Stern's transmissivity t_av(α, n) of a plane dielectric interface for isotropic light within
/// the solid angle of half-angle `alpha_deg` (PROSPECT's `calctav`).
pub fn tav(alpha_deg: f64, nr: f64) -> f64 {
    let n2 = nr * nr;
    let np = n2 + 1.0;
    let nm = n2 - 1.0;
    let a = (nr + 1.0) * (nr + 1.0) / 2.0;
    let k = -(n2 - 1.0) * (n2 - 1.0) / 4.0;
    let sa = alpha_deg.to_radians().sin();
    let b1 = if alpha_deg != 90.0 {
        ((sa * sa - np / 2.0) * (sa * sa - np / 2.0) + k).sqrt()
    } else {
        0.0
    };
    let b2 = sa * sa - np / 2.0;
    let b = b1 - b2;
    let b3 = b * b * b;
    let a3 = a * a * a;
    let ts = (k * k / (6.0 * b3) + k / b - b / 2.0) - (k * k / (6.0 * a3) + k / a - a / 2.0);
    let tp1 = -2.0 * n2 * (b - a) / (np * np);
    let tp2 = -2.0 * n2 * np * (b / a).ln() / (nm * nm);
    let tp3 = n2 * (1.0 / b - 1.0 / a) / 2.0;
    let tp4 = 16.0
        * n2
        * n2
        * (n2 * n2 + 1.0)
        * ((2.0 * np * b - nm * nm) / (2.0 * np * a - nm * nm)).ln()
        / (np * np * np * nm * nm);
    let tp5 =
        16.0 * n2 * n2 * n2 * (1.0 / (2.0 * np * b - nm * nm) - 1.0 / (2.0 * np * a - nm * nm))
            / (np * np * np);
    let tp = tp1 + tp2 + tp3 + tp4 + tp5;
    (ts + tp) / (2.0 * sa * sa)
}

/// Incidence half-angle of PROSPECT's first interface (degrees).
pub const ALPHA_DEG: f64 = 40.0;

/// Leaf reflectance and transmittance of one wavelength, from the layer's refractive index and
/// absorption k (already divided by N).
fn leaf(n_layers: f64, nr: f64, k: f64) -> (f64, f64) {
    let tau = if k > 0.0 {
        (1.0 - k) * (-k).exp() + k * k * e1(k)
    } else {
        1.0
    };
    // One layer (Allen et al. 1969).
    let talf = tav(ALPHA_DEG, nr);
    let ralf = 1.0 - talf;
    let t12 = tav(90.0, nr);
    let r12 = 1.0 - t12;
    let t21 = t12 / (nr * nr);
    let r21 = 1.0 - t21;
    let denom = 1.0 - r21 * r21 * tau * tau;
    let ta = talf * tau * t21 / denom;
    let ra = ralf + r21 * tau * ta;
    let t = t12 * tau * t21 / denom;
    let r = r12 + r21 * tau * t;
    // N − 1 further layers (Stokes 1862).
    let (rsub, tsub) = if r + t >= 1.0 {
        // No absorption.
        let tsub = t / (t + (1.0 - t) * (n_layers - 1.0));
        (1.0 - tsub, tsub)
    } else if t <= 0.0 {
        // Opaque layers: only the first of them reflects.
        (r, 0.0)
    } else {
        let d = ((1.0 + r + t) * (1.0 + r - t) * (1.0 - r + t) * (1.0 - r - t)).sqrt();
        let rq = r * r;
        let tq = t * t;
        let a = (1.0 + rq - tq + d) / (2.0 * r);
        let b = (1.0 - rq + tq + d) / (2.0 * t);
        let bnm1 = b.powf(n_layers - 1.0);
        let bn2 = bnm1 * bnm1;
        let a2 = a * a;
        let den = a2 * bn2 - 1.0;
        (a * (bn2 - 1.0) / den, bnm1 * (a2 - 1.0) / den)
    };
    // The top layer on the N − 1 others.
    let den = 1.0 - rsub * r;
    (ra + ta * rsub * t / den, ta * tsub / den)
}

/// PROSPECT-D's leaf reflectance and transmittance at 1 nm from 400 to 2500 nm. The
/// parameters must pass [`ProspectParams::check`].
pub fn prospect_d(p: &ProspectParams) -> (Spectrum, Spectrum) {
    let c = coefficients();
    let contents = [p.cab, p.car, p.ant, p.cbrown, p.cw, p.cm];
    let n = c.nr.len();
    let (mut rho, mut tau) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let k: f64 = contents
            .iter()
            .zip(&c.k)
            .map(|(ci, ki)| ci * ki[i])
            .sum::<f64>()
            / p.n;
        let (r, t) = leaf(p.n, c.nr[i], k);
        rho.push(r);
        tau.push(t);
    }
    let nm: Vec<f64> = (FIRST_NM..=LAST_NM).map(|w| w as f64).collect();
    (
        Spectrum::from_model(nm.clone(), rho),
        Spectrum::from_model(nm, tau),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn e1_matches_tabulated_values() {
        // Abramowitz & Stegun, Table 5.1: E1(0.5) = 0.5597735948, E1(1) = 0.2193839344,
        // E1(2) = 0.04890051071, e^5 E1(5) = 0.1704221762... (x e^x E1(x) at 5 = 0.852110880).
        assert!((e1(0.5) - 0.559_773_594_8).abs() < 1e-10);
        assert!((e1(1.0) - 0.219_383_934_4).abs() < 1e-10);
        assert!((e1(2.0) - 0.048_900_510_71).abs() < 1e-11);
        assert!((5.0 * 5f64.exp() * e1(5.0) - 0.852_110_880).abs() < 1e-8);
        assert!((e1(1e-3) - 6.331_539_364).abs() < 1e-8);
    }

    #[test]
    fn tav_at_normal_hemisphere_matches_the_fresnel_integral() {
        // t_av(90°, n) is 1 − the hemispherical Fresnel reflectance: against a fine numerical
        // integral of the unpolarised Fresnel transmittance over cos θ sin θ dθ.
        let n = 1.45;
        let m = 200_000;
        let mut sum = 0.0;
        for i in 0..m {
            let th = (i as f64 + 0.5) / m as f64 * std::f64::consts::FRAC_PI_2;
            let (c, s) = (th.cos(), th.sin());
            let ct = (1.0 - s * s / (n * n)).sqrt();
            let rs = ((c - n * ct) / (c + n * ct)).powi(2);
            let rp = ((ct - n * c) / (ct + n * c)).powi(2);
            sum += (1.0 - 0.5 * (rs + rp)) * 2.0 * c * s;
        }
        let numeric = sum * std::f64::consts::FRAC_PI_2 / m as f64;
        assert!(
            (tav(90.0, n) - numeric).abs() < 1e-6,
            "{} vs {numeric}",
            tav(90.0, n)
        );
    }

    #[test]
    fn a_leaf_without_absorbers_conserves_energy() {
        // All contents 0: k = 0, τ = 1 and the leaf absorbs nothing: ρ + τ = 1 (to 1e-8: one
        // layer's r + t falls a rounding short of 1, and Stokes' D = √(…) of a near-zero
        // product amplifies it, in the published model as here).
        let p = ProspectParams {
            n: 1.7,
            cab: 0.0,
            car: 0.0,
            ant: 0.0,
            cbrown: 0.0,
            cw: 0.0,
            cm: 0.0,
        };
        let (r, t) = prospect_d(&p);
        for (a, b) in r.values().iter().zip(t.values()) {
            assert!((a + b - 1.0).abs() < 1e-8, "{a} + {b}");
        }
    }

    #[test]
    fn ranges_are_checked() {
        let mut p = ProspectParams {
            n: 0.9,
            cab: 40.0,
            car: 8.0,
            ant: 0.0,
            cbrown: 0.0,
            cw: 0.01,
            cm: 0.009,
        };
        assert_eq!(p.check().len(), 1);
        assert_eq!(p.check()[0].0, "N");
        p.n = 1.5;
        p.cw = f64::NAN;
        assert_eq!(p.check()[0].0, "cw");
        p.cw = 0.01;
        assert!(p.check().is_empty());
    }
}
