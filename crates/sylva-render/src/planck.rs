//! The one place a band's spectral response becomes its Planck table (PHYSICS.md, "Thermal
//! bands"): the pass's emission and sky radiance, the rounds' errors in kelvin and the outputs'
//! brightness temperatures all read the table [`planck_table`] gives, so a thermal band with a
//! tabulated response is weighted by it everywhere alike.

use std::sync::Mutex;
use sylva_optics::spectrum::Response;
use sylva_optics::thermal::PlanckTable;

/// Tables kept across calls by response: building one takes milliseconds for a box and up to
/// a few hundred for a 1 nm table, and a sweep, a retrieval loop or the rounds of a render ask
/// for the same few again and again.
static TABLES: Mutex<Vec<PlanckTable>> = Mutex::new(Vec::new());
/// Most tables kept (the oldest goes first).
const KEPT: usize = 32;

/// The Planck table of `response` (cached by response, bit-identical to a fresh
/// [`PlanckTable::for_response`]).
pub fn planck_table(response: &Response) -> PlanckTable {
    let mut cache = TABLES.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(t) = cache.iter().find(|t| t.response() == response) {
        return t.clone();
    }
    let t = PlanckTable::for_response(response.clone());
    if cache.len() >= KEPT {
        cache.remove(0);
    }
    cache.push(t.clone());
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use sylva_optics::spectrum::{Bounds, Spectrum};

    #[test]
    fn cached_tables_equal_fresh_ones() {
        let triangle = Response::Table(
            Spectrum::new(
                vec![10_000.0, 11_000.0, 12_000.0],
                vec![0.0, 1.0, 0.0],
                Bounds::NonNegative,
            )
            .unwrap(),
        );
        let responses = [
            Response::Box {
                range_um: [8.0, 14.0],
            },
            Response::Box {
                range_um: [10.5, 11.5],
            },
            triangle,
        ];
        for r in &responses {
            let (a, b) = (planck_table(r), planck_table(r));
            let fresh = PlanckTable::for_response(r.clone());
            assert_eq!(a.response(), r);
            for l in [1.0, 5.0, 9.0] {
                let f = fresh.temperature(l).to_bits();
                assert_eq!(a.temperature(l).to_bits(), f);
                assert_eq!(b.temperature(l).to_bits(), f);
            }
        }
        // Two boxes are two tables.
        let (a, b) = (planck_table(&responses[0]), planck_table(&responses[1]));
        assert_ne!(a.temperature(5.0), b.temperature(5.0));
    }
}
