#!/usr/bin/env python3
"""Reference PROSPECT-D spectra from an independent implementation, the `prosail` PyPI package,
for the Rust test `prospect_matches_the_prosail_reference` (crates/sylva-optics/tests/).

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install prosail==2.0.5 numpy scipy numba
    /tmp/venv/bin/python scripts/prospect-reference.py

Writes tests/data/prospect/params.csv (the parameter sets) and tests/data/prospect/spectra.csv
(set, wavelength, leaf reflectance and transmittance from prosail.run_prospect with
prospect_version="D", alpha=40, 400-2500 nm at 1 nm).
"""
import pathlib

import numpy as np
import prosail

OUT = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "prospect"

# (N, cab, car, ant, cbrown, cw, cm): a typical green leaf, a pale one, a thick dark one with
# anthocyanins and brown pigments, a thin dry one, and the extremes of Sylva's ranges.
SETS = [
    (1.5, 40.0, 8.0, 0.0, 0.0, 0.01, 0.009),
    (1.2, 10.0, 3.0, 1.0, 0.1, 0.005, 0.002),
    (2.5, 80.0, 20.0, 15.0, 0.5, 0.03, 0.02),
    (1.0, 25.0, 5.0, 0.0, 0.8, 0.001, 0.004),
    (4.0, 200.0, 50.0, 50.0, 1.0, 0.2, 0.1),
]

if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / "params.csv", "w", newline="\n") as f:
        f.write(f"# prosail {prosail.__version__ if hasattr(prosail, '__version__') else '2.0.5'}, "
                "run_prospect(..., prospect_version='D', alpha=40.0)\n")
        f.write("set,N,cab,car,ant,cbrown,cw,cm\n")
        for i, p in enumerate(SETS):
            f.write(",".join([str(i)] + [repr(v) for v in p]) + "\n")
    with open(OUT / "spectra.csv", "w", newline="\n") as f:
        f.write("set,wavelength_nm,reflectance,transmittance\n")
        for i, (n, cab, car, ant, cbrown, cw, cm) in enumerate(SETS):
            wv, r, t = prosail.run_prospect(n, cab, car, cbrown, cw, cm, ant=ant,
                                            prospect_version="D", alpha=40.0)
            assert np.all(np.isfinite(r)) and np.all(np.isfinite(t))
            for w, rr, tt in zip(wv, r, t):
                f.write(f"{i},{int(w)},{rr:.9f},{tt:.9f}\n")
