//! Leaf-cloud tests: areas, leaf angle statistics against closed forms and the shared G-function
//! table, containment, determinism, leaf files and bad input.

use super::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn cloud(shape: CrownShape, leaf: LeafShape, lad: Lad, amount: Amount) -> LeafCloud {
    LeafCloud {
        shape,
        offset: [0.0, 0.0, 5.0],
        leaf,
        lad,
        amount,
        material: 3,
    }
}

/// Unit normal of each leaf (from its first triangle).
fn leaf_normals(mesh: &Mesh, leaf: &LeafShape) -> Vec<DVec3> {
    let per = leaf.triangles();
    (0..mesh.triangles.len() / per)
        .map(|k| {
            let [p, q, r] = mesh.triangle(k * per);
            (q - p).cross(r - p).as_dvec3().normalize()
        })
        .collect()
}

/// Mean and standard error of a sample.
fn mean_se(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = v.collect();
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
fn lai_gives_count_and_area() {
    for (shape, leaf) in [
        (
            CrownShape::Sphere { radius: 2.0 },
            LeafShape::Disc { radius: 0.05 },
        ),
        (
            CrownShape::Box {
                size: [2.0, 3.0, 1.0],
            },
            LeafShape::Square { size: 0.1 },
        ),
        (
            CrownShape::Ellipsoid {
                radii: [2.0, 1.5, 3.0],
            },
            LeafShape::Disc { radius: 0.1 },
        ),
        (
            CrownShape::Cylinder {
                radius: 1.0,
                height: 2.0,
            },
            LeafShape::Square { size: 0.07 },
        ),
        (
            CrownShape::Cone {
                radius: 1.5,
                height: 4.0,
            },
            LeafShape::Disc { radius: 0.04 },
        ),
    ] {
        let c = cloud(shape, leaf, Lad::Spherical, Amount::Lai(2.5));
        let mesh = build(&c, 1).unwrap();
        let target = 2.5 * shape.max_cross_section();
        let n = (target / leaf.area()).round();
        assert_eq!(mesh.triangles.len(), n as usize * leaf.triangles());
        assert!(mesh.materials.iter().all(|&m| m == 3));
        let area = mesh_area(&mesh);
        // The count is rounded (at most half a leaf off); the polygons are exact up to f32.
        assert!(
            (area - n * leaf.area()).abs() < 1e-5 * area,
            "{shape:?}: {area} vs {n} leaves"
        );
        assert!((area - target).abs() <= 0.5 * leaf.area() + 1e-5 * area);
    }
}

#[test]
fn disc_polygon_has_exact_area() {
    let c = cloud(
        CrownShape::Sphere { radius: 1.0 },
        LeafShape::Disc { radius: 0.3 },
        Lad::Spherical,
        Amount::Count(1),
    );
    let mesh = build(&c, 9).unwrap();
    assert_eq!(mesh.triangles.len(), DISC_SEGMENTS - 2);
    assert!((mesh_area(&mesh) - PI * 0.09).abs() < 1e-6);
    // Every corner lies at the same distance from the centre, in the leaf plane.
    let centre = mesh.positions.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / DISC_SEGMENTS as f64;
    let n = leaf_normals(&mesh, &c.leaf)[0];
    let r0 = (mesh.positions[0].as_dvec3() - centre).length();
    for p in &mesh.positions {
        let d = p.as_dvec3() - centre;
        assert!((d.length() - r0).abs() < 1e-5 && d.dot(n).abs() < 1e-5);
    }
}

#[test]
fn lad_statistics_match_closed_forms() {
    // Mean |n_z| = E[cos θ] and mean inclination E[θ] of each distribution.
    let cases = [
        (Lad::Spherical, 0.5, 1.0),
        (Lad::Planophile, 8.0 / (3.0 * PI), PI / 4.0 - 1.0 / PI),
        (Lad::Erectophile, 4.0 / (3.0 * PI), PI / 4.0 + 1.0 / PI),
        (Lad::Uniform, 2.0 / PI, PI / 4.0),
        (Lad::MeanInclination(57.295_779_513), 0.5, 1.0),
    ];
    let leaf = LeafShape::Square { size: 0.01 };
    for (lad, cos_mean, theta_mean) in cases {
        let c = cloud(
            CrownShape::Sphere { radius: 1.0 },
            leaf,
            lad,
            Amount::Count(40_000),
        );
        let normals = leaf_normals(&build(&c, 2).unwrap(), &leaf);
        assert!(
            normals.iter().all(|n| n.z >= -1e-6),
            "{lad:?}: normals point up"
        );
        let (m, se) = mean_se(normals.iter().map(|n| n.z.abs()));
        assert!(
            (m - cos_mean).abs() < 4.0 * se,
            "{lad:?}: mean|nz| {m} vs {cos_mean} (se {se})"
        );
        let (t, se) = mean_se(normals.iter().map(|n| n.z.abs().min(1.0).acos()));
        assert!(
            (t - theta_mean).abs() < 4.0 * se,
            "{lad:?}: mean θ {t} vs {theta_mean} (se {se})"
        );
        // Azimuths are uniform: the mean horizontal component vanishes.
        let (mx, sx) = mean_se(normals.iter().map(|n| n.x));
        let (my, sy) = mean_se(normals.iter().map(|n| n.y));
        assert!(
            mx.abs() < 4.0 * sx && my.abs() < 4.0 * sy,
            "{lad:?}: azimuth bias"
        );
    }
    for (lad, nz) in [(Lad::Horizontal, 1.0), (Lad::Vertical, 0.0)] {
        let c = cloud(
            CrownShape::Sphere { radius: 1.0 },
            leaf,
            lad,
            Amount::Count(100),
        );
        for n in leaf_normals(&build(&c, 2).unwrap(), &leaf) {
            assert!((n.z.abs() - nz).abs() < 1e-5, "{lad:?}");
        }
    }
}

#[test]
fn campbell_mean_inclination_is_solved() {
    assert!((lad::campbell_mean_inclination(1.0) - 1.0).abs() < 1e-6);
    assert!((campbell_x(57.295_779_513).unwrap() - 1.0).abs() < 1e-4);
    // Larger x is flatter.
    let x = campbell_x(26.76).unwrap();
    assert!(x > 1.0 && (lad::campbell_mean_inclination(x).to_degrees() - 26.76).abs() < 1e-6);
    assert!(campbell_x(80.0).unwrap() < 1.0);
    assert!(campbell_x(95.0).is_err() && campbell_x(0.0).is_err() && campbell_x(f64::NAN).is_err());
}

/// The G-function G(θv) = mean |n·Ω(θv)| of the generated normals against the shared table.
#[test]
fn g_function_matches_shared_table() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/analytic/G_function_table.csv"
    );
    let text = std::fs::read_to_string(path).expect("tests/data/analytic/G_function_table.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|f| f.trim().parse().unwrap()).collect())
        .collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Mean inclination of Campbell's x by an independent quadrature of its density in θ.
    let mean_of_x = |x: f64| {
        let n = 200_000;
        let h = FRAC_PI_2 / n as f64;
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..n {
            let t = (i as f64 + 0.5) * h;
            let g = t.sin() / (t.cos().powi(2) + x * x * t.sin().powi(2)).powi(2);
            a += t * g;
            b += g;
        }
        (a / b).to_degrees()
    };
    let cases = [
        ("G_spherical_uniform_RAMI", Lad::Spherical),
        ("G_planophile", Lad::Planophile),
        ("G_erectophile", Lad::Erectophile),
        ("G_uniform_deWit", Lad::Uniform),
        ("G_horizontal", Lad::Horizontal),
        ("G_vertical", Lad::Vertical),
        ("G_ellipsoidal_x0.5", Lad::MeanInclination(mean_of_x(0.5))),
        ("G_ellipsoidal_x1", Lad::MeanInclination(mean_of_x(1.0))),
        ("G_ellipsoidal_x2", Lad::MeanInclination(mean_of_x(2.0))),
        ("G_ellipsoidal_x3", Lad::MeanInclination(mean_of_x(3.0))),
    ];
    let leaf = LeafShape::Square { size: 0.01 };
    for (name, lad) in cases {
        let c = cloud(
            CrownShape::Sphere { radius: 1.0 },
            leaf,
            lad,
            Amount::Count(40_000),
        );
        let normals = leaf_normals(&build(&c, 7).unwrap(), &leaf);
        let k = column(name);
        for row in &rows {
            let tv = row[0].to_radians();
            let omega = DVec3::new(tv.sin(), 0.0, tv.cos());
            let (g, se) = mean_se(normals.iter().map(|n| n.dot(omega).abs()));
            // Table values are rounded to 1e-6; f32 normals add ~1e-6.
            let tol = 4.0 * se + 1e-5;
            assert!(
                (g - row[k]).abs() < tol,
                "{name} at {}°: {g} vs {} (tol {tol})",
                row[0],
                row[k]
            );
        }
    }
}

#[test]
fn leaves_lie_inside_the_crown() {
    let leaf = LeafShape::Disc { radius: 0.02 };
    for shape in [
        CrownShape::Box {
            size: [1.0, 2.0, 0.5],
        },
        CrownShape::Sphere { radius: 1.0 },
        CrownShape::Ellipsoid {
            radii: [0.5, 1.0, 2.0],
        },
        CrownShape::Cylinder {
            radius: 0.7,
            height: 1.2,
        },
        CrownShape::Cone {
            radius: 1.0,
            height: 3.0,
        },
    ] {
        let c = cloud(shape, leaf, Lad::Spherical, Amount::Count(3000));
        let mesh = build(&c, 5).unwrap();
        let (mut zmin, mut zmax) = (f64::MAX, f64::MIN);
        for leaf_verts in mesh.positions.chunks(DISC_SEGMENTS) {
            let centre = leaf_verts.iter().map(|p| p.as_dvec3()).sum::<DVec3>()
                / DISC_SEGMENTS as f64
                - DVec3::from_array(c.offset);
            // Allow f32 rounding of the vertices.
            let shrink = 1.0 - 1e-5;
            assert!(
                shape.contains((centre * shrink).to_array()),
                "{shape:?}: {centre}"
            );
            zmin = zmin.min(centre.z);
            zmax = zmax.max(centre.z);
        }
        // The leaves fill the crown's height, not a part of it.
        let h = shape.half_extents()[2];
        assert!(
            zmin < -0.8 * h && zmax > 0.8 * h,
            "{shape:?}: {zmin}..{zmax}"
        );
    }
}

#[test]
fn cone_density_is_uniform_in_volume() {
    // A cone, apex up, holds 7/8 of its volume in its lower half.
    let shape = CrownShape::Cone {
        radius: 1.0,
        height: 2.0,
    };
    let c = cloud(
        shape,
        LeafShape::Square { size: 0.01 },
        Lad::Spherical,
        Amount::Count(20_000),
    );
    let mesh = build(&c, 3).unwrap();
    let below = mesh
        .positions
        .chunks(4)
        .filter(|q| (q.iter().map(|p| p.z as f64).sum::<f64>() / 4.0 - 5.0) < 0.0)
        .count() as f64;
    let p = 7.0 / 8.0;
    let n = 20_000.0;
    assert!(
        (below / n - p).abs() < 4.0 * (p * (1.0 - p) / n).sqrt(),
        "{}",
        below / n
    );
}

#[test]
fn same_seed_same_mesh() {
    let c = cloud(
        CrownShape::Ellipsoid {
            radii: [2.0, 2.0, 3.0],
        },
        LeafShape::Disc { radius: 0.05 },
        Lad::MeanInclination(40.0),
        Amount::Lai(1.0),
    );
    let a = build(&c, 42).unwrap();
    assert_eq!(a, build(&c, 42).unwrap());
    assert_ne!(a.positions, build(&c, 43).unwrap().positions);
}

#[test]
fn bad_input_is_an_error() {
    let ok = cloud(
        CrownShape::Sphere { radius: 1.0 },
        LeafShape::Disc { radius: 0.05 },
        Lad::Spherical,
        Amount::Lai(1.0),
    );
    let msg = |c: LeafCloud| build(&c, 0).unwrap_err().to_string();
    assert!(msg(LeafCloud {
        amount: Amount::Lai(-1.0),
        ..ok.clone()
    })
    .contains("lai"));
    assert!(msg(LeafCloud {
        amount: Amount::Lai(f64::NAN),
        ..ok.clone()
    })
    .contains("lai"));
    assert!(msg(LeafCloud {
        leaf: LeafShape::Disc { radius: 0.0 },
        ..ok.clone()
    })
    .contains("leaf radius"));
    assert!(msg(LeafCloud {
        leaf: LeafShape::Square { size: -1.0 },
        ..ok.clone()
    })
    .contains("leaf size"));
    assert!(msg(LeafCloud {
        shape: CrownShape::Sphere {
            radius: f64::INFINITY
        },
        ..ok.clone()
    })
    .contains("sphere radius"));
    assert!(msg(LeafCloud {
        shape: CrownShape::Cone {
            radius: 1.0,
            height: 0.0
        },
        ..ok.clone()
    })
    .contains("cone height"));
    assert!(msg(LeafCloud {
        amount: Amount::Lai(1e6),
        ..ok.clone()
    })
    .contains("budget"));
    assert!(msg(LeafCloud {
        amount: Amount::Count(u64::MAX),
        ..ok.clone()
    })
    .contains("budget"));
    assert!(msg(LeafCloud {
        lad: Lad::MeanInclination(90.5),
        ..ok.clone()
    })
    .contains("mean_inclination"));
    assert!(msg(LeafCloud {
        offset: [0.0, f64::NAN, 0.0],
        ..ok.clone()
    })
    .contains("offset"));
    // Zero leaves is a valid, empty cloud.
    assert!(build(
        &LeafCloud {
            amount: Amount::Lai(0.0),
            ..ok
        },
        0
    )
    .unwrap()
    .triangles
    .is_empty());
}

#[test]
fn rami_het01_leaf_file() {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/rami/scenes/het01_UNI_sphere.def.gz"
    ));
    let mesh = from_leaf_file(path, [0.0, 0.0, 10.0], 1).unwrap();
    assert_eq!(mesh.triangles.len(), 49_999 * (DISC_SEGMENTS - 2));
    let target = 49_999.0 * PI * 0.01;
    let area = mesh_area(&mesh);
    assert!((area - target).abs() < 1e-5 * target, "{area} vs {target}");
    // LAI 5 over the sphere's cross-section of radius 10.
    assert!((area / (PI * 100.0) - 5.0).abs() < 1e-3);
    let b = mesh.bounds();
    assert!(b.min.z > -0.2 && b.max.z < 20.2 && b.min.x > -10.2 && b.max.x < 10.2);
    assert!(mesh.materials.iter().all(|&m| m == 1));
}

#[test]
fn leaf_file_plain_gzip_and_errors() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let text = "# two leaves\n\n0.1 0 0 1 0 0 1\n  0.2 1 1 1 0 0 -3\n";
    let plain = dir.path().join("leaves.txt");
    std::fs::write(&plain, text).unwrap();
    let gz = dir.path().join("leaves.txt.gz");
    let mut enc = flate2::write::GzEncoder::new(
        std::fs::File::create(&gz).unwrap(),
        flate2::Compression::default(),
    );
    enc.write_all(text.as_bytes()).unwrap();
    enc.finish().unwrap();
    let a = from_leaf_file(&plain, [0.0; 3], 0).unwrap();
    assert_eq!(a, {
        let mut b = from_leaf_file(&gz, [0.0; 3], 0).unwrap();
        b.name = a.name.clone();
        b
    });
    assert!((mesh_area(&a) - PI * (0.01 + 0.04)).abs() < 1e-6);
    // The second leaf is horizontal at z = 1; its normal keeps the file's sign.
    let n = leaf_normals(&a, &LeafShape::Disc { radius: 0.2 })[1];
    assert!((n.z + 1.0).abs() < 1e-6);

    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "0.1 0 0 1 0 0 1\n0.1 0 0 x 0 0 1\n").unwrap();
    let e = from_leaf_file(&bad, [0.0; 3], 0).unwrap_err().to_string();
    assert!(e.contains("bad.txt:2") && e.contains("zc"), "{e}");
    std::fs::write(&bad, "0.1 0 0 1 0 0\n").unwrap();
    assert!(from_leaf_file(&bad, [0.0; 3], 0)
        .unwrap_err()
        .to_string()
        .contains(":1: expected 7"));
    std::fs::write(&bad, "0.1 0 0 1 0 0 0\n").unwrap();
    assert!(from_leaf_file(&bad, [0.0; 3], 0)
        .unwrap_err()
        .to_string()
        .contains("zero"));
    std::fs::write(&bad, "-0.1 0 0 1 0 0 1\n").unwrap();
    assert!(from_leaf_file(&bad, [0.0; 3], 0)
        .unwrap_err()
        .to_string()
        .contains("radius"));
    let missing = dir.path().join("missing.def");
    let e = from_leaf_file(&missing, [0.0; 3], 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.def"), "{e}");
}
