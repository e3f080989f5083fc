//! Placement tests: counts, distances, determinism, uniformity and CSV errors.

use super::*;

const EXTENT: [[f64; 2]; 2] = [[10.0, 110.0], [-20.0, 30.0]];

fn min_pair_distance(p: &[Placed], periodic: Option<[f64; 2]>) -> f64 {
    let mut best = f64::MAX;
    for i in 0..p.len() {
        for j in 0..i {
            let mut dx = (p[i].xy[0] - p[j].xy[0]).abs();
            let mut dy = (p[i].xy[1] - p[j].xy[1]).abs();
            if let Some([w, h]) = periodic {
                dx = dx.min(w - dx);
                dy = dy.min(h - dy);
            }
            best = best.min((dx * dx + dy * dy).sqrt());
        }
    }
    best
}

#[test]
fn random_count_extent_and_distance() {
    for periodic in [false, true] {
        let p = random(EXTENT, 300, 3.0, periodic, 11).unwrap();
        assert_eq!(p.len(), 300);
        assert!(p
            .iter()
            .all(|q| (10.0..110.0).contains(&q.xy[0]) && (-20.0..30.0).contains(&q.xy[1])));
        assert!(p
            .iter()
            .all(|q| q.scale == 1.0 && q.rotation_deg == 0.0 && q.z.is_none()));
        let wrap = periodic.then_some([100.0, 50.0]);
        let d = min_pair_distance(&p, wrap);
        assert!(d >= 3.0, "periodic {periodic}: {d}");
    }
    // Non-periodic placement may put points close across the edges; periodic must not.
    let open = random(EXTENT, 300, 3.0, false, 11).unwrap();
    assert!(min_pair_distance(&open, Some([100.0, 50.0])) < 3.0);
}

#[test]
fn random_is_deterministic_and_uniform() {
    let a = random(EXTENT, 2000, 0.5, true, 5).unwrap();
    assert_eq!(a, random(EXTENT, 2000, 0.5, true, 5).unwrap());
    assert_ne!(a, random(EXTENT, 2000, 0.5, true, 6).unwrap());
    // Without a minimum distance the points are uniform: a quarter fall in each quadrant.
    let b = random(EXTENT, 4000, 0.0, false, 8).unwrap();
    let q = b.iter().filter(|p| p.xy[0] < 60.0 && p.xy[1] < 5.0).count() as f64 / 4000.0;
    assert!(
        (q - 0.25).abs() < 4.0 * (0.25f64 * 0.75 / 4000.0).sqrt(),
        "{q}"
    );
}

/// The placement rule without a grid: the same darts, each tested against every earlier point.
fn brute_force(
    extent: [[f64; 2]; 2],
    count: usize,
    d: f64,
    periodic: bool,
    seed: u64,
) -> Vec<[f64; 2]> {
    use rand::{Rng, SeedableRng};
    let [[x0, x1], [y0, y1]] = extent;
    let (w, h) = (x1 - x0, y1 - y0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out: Vec<[f64; 2]> = Vec::new();
    while out.len() < count {
        let p = [x0 + w * rng.random::<f64>(), y0 + h * rng.random::<f64>()];
        let close = out.iter().any(|q| {
            let mut dx = ((q[0] - x0) - (p[0] - x0)).abs();
            let mut dy = ((q[1] - y0) - (p[1] - y0)).abs();
            if periodic {
                dx = dx.min(w - dx);
                dy = dy.min(h - dy);
            }
            dx * dx + dy * dy < d * d
        });
        if !close {
            out.push(p);
        }
    }
    out
}

#[test]
fn the_grid_accepts_exactly_the_darts_a_test_against_every_point_accepts() {
    // Dense (packing fraction 0.5), moderate and sparse, with grids of 1 to 33 cells a side.
    for (extent, count, d) in [
        (EXTENT, 2200, 1.2),
        (EXTENT, 300, 3.0),
        ([[0.0, 7.0], [0.0, 40.0]], 12, 3.1),
    ] {
        for periodic in [false, true] {
            let fast: Vec<[f64; 2]> = random(extent, count, d, periodic, 17)
                .unwrap()
                .iter()
                .map(|p| p.xy)
                .collect();
            assert_eq!(
                fast,
                brute_force(extent, count, d, periodic, 17),
                "{count} points {d} m apart, periodic {periodic}"
            );
        }
    }
}

#[test]
fn random_too_dense_is_an_error() {
    // More discs than hexagonal packing allows: refused at once.
    let e = random([[0.0, 10.0], [0.0, 10.0]], 200, 1.0, false, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("200") && e.contains("hexagonal"), "{e}");
    // Below the packing bound but above what dart throwing reaches (~0.55): gives up.
    let e = random([[0.0, 10.0], [0.0, 10.0]], 100, 1.0, true, 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("could place only") && e.contains("of 100"),
        "{e}"
    );
    assert!(random([[0.0, 0.0], [0.0, 1.0]], 1, 0.0, false, 1).is_err());
    assert!(random(EXTENT, 1, -1.0, false, 1).is_err());
    assert!(random(EXTENT, 1, f64::NAN, false, 1).is_err());
    assert!(random(EXTENT, 0, 5.0, false, 1).unwrap().is_empty());
}

#[test]
fn random_many_is_fast_enough() {
    // 30,000 points at a moderate density (packing fraction 0.24).
    let p = random([[0.0, 1000.0], [0.0, 1000.0]], 30_000, 3.2, true, 2).unwrap();
    assert_eq!(p.len(), 30_000);
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn csv_reads_named_columns() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "trees.csv",
        "# a tree list\nSpecies, y ,x,rotation,height,extra,z,crown_diameter,scale\n\
         birch,2.5,1,90,12,foo,,3,\n\"pine\",4,3.5,,8,bar,1.5,,2\n\n",
    );
    let t = from_csv(&p).unwrap();
    assert_eq!(
        t,
        vec![
            Placed {
                xy: [1.0, 2.5],
                z: None,
                rotation_deg: 90.0,
                scale: 1.0,
                height: Some(12.0),
                crown_diameter: Some(3.0),
                species: Some("birch".into()),
            },
            Placed {
                xy: [3.5, 4.0],
                z: Some(1.5),
                rotation_deg: 0.0,
                scale: 2.0,
                height: Some(8.0),
                crown_diameter: None,
                species: Some("pine".into()),
            },
        ]
    );
    let q = from_csv(&write(&dir, "xy.csv", "x,y\n1,2\n")).unwrap();
    assert_eq!(q, vec![Placed::at(1.0, 2.0)]);
}

#[test]
fn csv_errors_name_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let err = |name: &str, text: &str| from_csv(&write(&dir, name, text)).unwrap_err().to_string();
    let e = err("a.csv", "x,y\n1,2\n3,abc\n");
    assert!(
        e.contains("a.csv:3") && e.contains("column 2") && e.contains("`y`") && e.contains("abc"),
        "{e}"
    );
    let e = err("b.csv", "x,z\n1,2\n");
    assert!(e.contains("b.csv:1") && e.contains("no `y` column"), "{e}");
    let e = err("c.csv", "x,y\n1,2,3\n");
    assert!(e.contains("c.csv:2") && e.contains("3 fields"), "{e}");
    let e = err("d.csv", "x,y,height\n1,2,-4\n");
    assert!(
        e.contains("d.csv:2") && e.contains("height") && e.contains("positive"),
        "{e}"
    );
    let e = err("e.csv", "x,y,x\n1,2,3\n");
    assert!(e.contains("twice"), "{e}");
    let e = err("f.csv", "x,y\n,2\n");
    assert!(e.contains("f.csv:2") && e.contains("empty"), "{e}");
    let e = err("g.csv", "");
    assert!(e.contains("header"), "{e}");
    let e = err("h.csv", "x,y\n1,inf\n");
    assert!(e.contains("finite"), "{e}");
    let e = from_csv(&dir.path().join("none.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("none.csv"), "{e}");
}

fn rows_in(region: Region) -> Rows {
    Rows {
        row_width_m: 0.5,
        plant_spacing_m: 0.25,
        azimuth_deg: 0.0,
        origin: None,
        region,
        jitter_m: 0.0,
        random_rotation: false,
    }
}

#[test]
fn rows_exact_without_jitter() {
    let r = rows_in(Region::Extent([[0.0, 10.0], [0.0, 5.0]]));
    let p = rows(&r, 0).unwrap();
    // 20 rows along y, 20 plants each.
    assert_eq!(p.len(), 20 * 20);
    let mut want = Vec::new();
    for k in 0..20 {
        for j in 0..20 {
            want.push([0.25 + 0.5 * k as f64, 0.125 + 0.25 * j as f64]);
        }
    }
    let mut got: Vec<[f64; 2]> = p.iter().map(|q| q.xy).collect();
    got.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for (g, w) in got.iter().zip(&want) {
        assert!(
            (g[0] - w[0]).abs() < 1e-9 && (g[1] - w[1]).abs() < 1e-9,
            "{g:?} vs {w:?}"
        );
    }
    // Rows along x (azimuth 90°): 10 rows of 40 plants.
    let p = rows(
        &Rows {
            azimuth_deg: 90.0,
            ..r.clone()
        },
        0,
    )
    .unwrap();
    assert_eq!(p.len(), 400);
    let ys: std::collections::BTreeSet<i64> =
        p.iter().map(|q| (q.xy[1] * 1e6).round() as i64).collect();
    assert_eq!(ys.len(), 10);
}

#[test]
fn rows_stay_inside_regions() {
    let tri = Region::Polygon(vec![[0.0, 0.0], [20.0, 0.0], [0.0, 20.0]]);
    for (region, azimuth, area) in [
        (Region::Extent([[-3.0, 7.0], [2.0, 9.0]]), 33.0, 70.0),
        (tri.clone(), 0.0, 200.0),
        (tri, 71.0, 200.0),
    ] {
        let r = Rows {
            azimuth_deg: azimuth,
            jitter_m: 0.1,
            random_rotation: true,
            ..rows_in(region.clone())
        };
        let p = rows(&r, 4).unwrap();
        assert!(p.iter().all(|q| region.contains(q.xy)));
        // One plant per 0.125 m² cell, up to the boundary cells.
        let expect = area / 0.125;
        assert!(
            (p.len() as f64 - expect).abs() < 0.05 * expect,
            "{} vs {expect}",
            p.len()
        );
        assert!(p.iter().all(|q| (0.0..360.0).contains(&q.rotation_deg)));
        assert!(p.iter().any(|q| q.rotation_deg > 180.0));
        assert_eq!(p, rows(&r, 4).unwrap());
    }
    assert!(rows(
        &Rows {
            row_width_m: 0.0,
            ..rows_in(Region::Extent([[0.0, 1.0], [0.0, 1.0]]))
        },
        0
    )
    .is_err());
    assert!(rows(&rows_in(Region::Polygon(vec![[0.0, 0.0], [1.0, 1.0]])), 0).is_err());
}

#[test]
fn less_and_dart_lists_equal_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = write(
        &dir,
        "t.csv",
        "species,x,y,z,rotation,scale\nbirch,11,22,0.5,30,1\npine,13.5,20,0,0,1\n",
    );
    let less = write(
        &dir,
        "instances.txt",
        "birch 1 2 0.5 30\n\n# second\npine 3.5 0 0\n",
    );
    let dart = write(
        &dir,
        "objects.txt",
        "index x y z sx sy sz rx ry rz\nbirch 1 2 0.5 1 1 1 0 0 30\npine 3.5 0\n",
    );
    let want = from_csv(&csv).unwrap();
    let mut l = from_less_instances(&less, [10.0, 20.0]).unwrap();
    assert_eq!(l, want);
    let d = from_dart_objects(&dart, [10.0, 20.0]).unwrap();
    // DART's short form has no z: the second tree stands on the ground.
    l[1].z = None;
    assert_eq!(d, l);
    let bad = write(&dir, "b.txt", "birch 1 x 0\n");
    let e = from_less_instances(&bad, [0.0; 2]).unwrap_err().to_string();
    assert!(e.contains("b.txt:1") && e.contains("y"), "{e}");
    let bad = write(&dir, "c.txt", "1 1 2 0.5 1 2 1 0\n");
    assert!(from_dart_objects(&bad, [0.0; 2])
        .unwrap_err()
        .to_string()
        .contains("uniform"));
    let bad = write(&dir, "d.txt", "1 1 2 0.5\n");
    assert!(from_dart_objects(&bad, [0.0; 2])
        .unwrap_err()
        .to_string()
        .contains("d.txt:1"));
}

#[test]
fn csv_values_must_fit_single_precision() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "trees.csv", "x,y\n1,2\n1e300,3\n");
    let e = from_csv(&p).unwrap_err().to_string();
    assert!(
        e.contains("trees.csv:3: column 1 (`x`): 1e300 is outside the range of a world x"),
        "{e}"
    );
    let p = write(&dir, "ok.csv", "x,y\n1e8,-1e8\n");
    assert_eq!(from_csv(&p).unwrap()[0].xy, [1e8, -1e8]);
    let e = from_csv(&write(&dir, "s.csv", "x,y,scale\n1,2,1e30\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("s.csv:2: column 3 (`scale`): 1e30 is outside the range of a scale"),
        "{e}"
    );
}

#[test]
fn tree_lists_count_rows_against_the_budget_and_need_one() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "t.csv", "x,y\n1,1\n2,2\n3,3\n");
    assert_eq!(from_csv_limited(&p, 3).unwrap().len(), 3);
    let e = from_csv_limited(&p, 2).unwrap_err().to_string();
    assert!(
        e.contains("t.csv:4: more than 2 rows") && e.contains("max_instances"),
        "{e}"
    );
    let e = from_csv(&write(&dir, "h.csv", "x,y\n# none\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("h.csv:1: the tree list has a header but no rows"),
        "{e}"
    );
    let l = write(&dir, "i.txt", "a 1 2 0\nb 1 2 0\n");
    let e = from_less_instances_limited(&l, [0.0; 2], 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("i.txt:2: more than 1 rows"), "{e}");
    let e = from_dart_objects(&write(&dir, "d.txt", "# empty\n"), [0.0; 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("d.txt:1: the tree list has no rows"), "{e}");
}

#[test]
fn a_huge_random_count_does_not_allocate_up_front() {
    // Far more points than the extent can take at this distance: refused by the packing
    // bound, and with no distance the vector only grows as points are placed (the
    // experiment's instance budget bounds `count` before this is called).
    let e = random([[0.0, 1.0], [0.0, 1.0]], 1 << 40, 0.5, false, 1).unwrap_err();
    assert!(e.to_string().contains("cannot be 0.5 m apart"), "{e}");
    assert_eq!(
        random([[0.0, 1.0], [0.0, 1.0]], 3, 0.0, false, 1)
            .unwrap()
            .len(),
        3
    );
}
