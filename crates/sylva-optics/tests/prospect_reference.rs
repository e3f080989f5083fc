//! PROSPECT-D against an independent implementation: the spectra of the `prosail` PyPI package
//! (2.0.5) in tests/data/prospect/, made by `scripts/prospect-reference.py` (the command is in
//! its doc string). Five parameter sets, 400–2500 nm at 1 nm.

use sylva_optics::prospect::{prospect_d, ProspectParams};

fn repo_file(rel: &str) -> String {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../").to_string() + rel;
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn rows(text: &str) -> impl Iterator<Item = Vec<f64>> + '_ {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
}

#[test]
fn prospect_matches_the_prosail_reference() {
    let params: Vec<ProspectParams> = rows(&repo_file("tests/data/prospect/params.csv"))
        .map(|c| ProspectParams {
            n: c[1],
            cab: c[2],
            car: c[3],
            ant: c[4],
            cbrown: c[5],
            cw: c[6],
            cm: c[7],
        })
        .collect();
    assert_eq!(params.len(), 5);
    let ours: Vec<_> = params
        .iter()
        .map(|p| {
            assert!(p.check().is_empty(), "{p:?} is in range");
            prospect_d(p)
        })
        .collect();
    let mut worst = [0.0f64; 2];
    let mut n = 0;
    for c in rows(&repo_file("tests/data/prospect/spectra.csv")) {
        let (set, nm) = (c[0] as usize, c[1]);
        let (r, t) = &ours[set];
        let i = (nm - 400.0) as usize;
        assert_eq!(r.wavelengths_nm()[i], nm);
        worst[0] = worst[0].max((r.values()[i] - c[2]).abs());
        worst[1] = worst[1].max((t.values()[i] - c[3]).abs());
        n += 1;
    }
    assert_eq!(n, 5 * 2101, "every set and wavelength is compared");
    // The reference is written to 1e-9; the bound of the issue is 1e-4.
    assert!(
        worst[0] <= 1e-4 && worst[1] <= 1e-4,
        "max |Δρ|, |Δτ| = {worst:?}"
    );
    eprintln!("max |Δρ| = {:.2e}, max |Δτ| = {:.2e}", worst[0], worst[1]);
}
