//! Terrain tests: the three readers agree, interpolation is exact at the data and linear
//! inside triangles, snapping, edge mismatch and bad input.

use super::*;
use rand::{Rng, SeedableRng};

const NC: usize = 5;
const NR: usize = 4;
const CELL: f64 = 2.0;
const XLL: f64 = 100.0;
const YLL: f64 = 200.0;

/// Height of cell (row r from the north, column c), exactly representable in f32.
fn z(r: usize, c: usize) -> f64 {
    (3 * c + 2 * r + (c * r) % 3) as f64 * 0.5
}

fn centre(r: usize, c: usize) -> [f64; 2] {
    [
        XLL + (c as f64 + 0.5) * CELL,
        YLL + ((NR - 1 - r) as f64 + 0.5) * CELL,
    ]
}

fn write_files(dir: &Path) -> [std::path::PathBuf; 3] {
    let mut asc = format!("ncols {NC}\nnrows {NR}\nxllcorner {XLL}\nyllcorner {YLL}\ncellsize {CELL}\nNODATA_value -9999\n");
    let mut xyz = String::from("x,y,z\n");
    for r in 0..NR {
        for c in 0..NC {
            asc.push_str(&format!("{} ", z(r, c)));
            let [x, y] = centre(r, c);
            xyz.push_str(&format!("{x},{y},{}\n", z(r, c)));
        }
        asc.push('\n');
    }
    let pa = dir.join("dem.asc");
    std::fs::write(&pa, asc).unwrap();
    let px = dir.join("dem.xyz");
    std::fs::write(&px, xyz).unwrap();
    let pt = dir.join("dem.tif");
    write_tif(
        &pt,
        &(0..NR * NC)
            .map(|k| z(k / NC, k % NC) as f32)
            .collect::<Vec<_>>(),
        None,
    );
    [pa, pt, px]
}

fn write_tif(path: &Path, data: &[f32], nodata: Option<&str>) {
    // GeoKey directory: version 1.1.0, one key: GTRasterTypeGeoKey = PixelIsArea.
    write_tif_keys(path, data, nodata, &[1u16, 1, 0, 1, 1025, 0, 1, 1]);
}

fn write_tif_keys(path: &Path, data: &[f32], nodata: Option<&str>, keys: &[u16]) {
    use tiff::encoder::{colortype::Gray32Float, TiffEncoder};
    let f = std::fs::File::create(path).unwrap();
    let mut enc = TiffEncoder::new(f).unwrap();
    let mut img = enc.new_image::<Gray32Float>(NC as u32, NR as u32).unwrap();
    img.encoder()
        .write_tag(Tag::ModelPixelScaleTag, &[CELL, CELL, 0.0][..])
        .unwrap();
    let top = YLL + NR as f64 * CELL;
    img.encoder()
        .write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, XLL, top, 0.0][..])
        .unwrap();
    img.encoder()
        .write_tag(Tag::GeoKeyDirectoryTag, keys)
        .unwrap();
    if let Some(n) = nodata {
        img.encoder().write_tag(Tag::GdalNodata, n).unwrap();
    }
    img.write_data(data).unwrap();
}

use tiff::tags::Tag;

#[test]
fn the_crs_of_a_geotiff_comes_from_its_geokeys() {
    // Projected (3072) and geographic (2048) CRS keys; the projected one names the CRS.
    assert_eq!(
        geokeys_epsg(&[1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 32650]),
        Some(32650)
    );
    assert_eq!(
        geokeys_epsg(&[1, 1, 0, 2, 1024, 0, 1, 2, 2048, 0, 1, 4326]),
        Some(4326)
    );
    assert_eq!(
        geokeys_epsg(&[1, 1, 0, 2, 2048, 0, 1, 4326, 3072, 0, 1, 32650]),
        Some(32650)
    );
    // User-defined (32767), undefined (0), a value stored in another tag, no directory: none.
    assert_eq!(geokeys_epsg(&[1, 1, 0, 1, 3072, 0, 1, 32767]), None);
    assert_eq!(geokeys_epsg(&[1, 1, 0, 1, 2048, 0, 1, 0]), None);
    assert_eq!(geokeys_epsg(&[1, 1, 0, 1, 3072, 34736, 1, 0]), None);
    assert_eq!(geokeys_epsg(&[]), None);

    let dir = tempfile::tempdir().unwrap();
    let [asc, tif, _] = write_files(dir.path());
    let data: Vec<f32> = (0..NR * NC).map(|k| z(k / NC, k % NC) as f32).collect();
    let utm = dir.path().join("utm.tif");
    write_tif_keys(
        &utm,
        &data,
        None,
        &[1, 1, 0, 2, 1025, 0, 1, 1, 3072, 0, 1, 32650],
    );
    let d = Dem::read(&utm, MAX_DEM_CELLS).unwrap();
    assert_eq!(d.epsg, Some(32650));
    assert!(!d.asc);
    assert_eq!(d.points, read_geotiff(&tif).unwrap());
    assert_eq!(Dem::read(&tif, MAX_DEM_CELLS).unwrap().epsg, None);
    // The extent is that of the cell centres; the lowest height is z(0, 0) = 0.
    let a = Dem::read(&asc, MAX_DEM_CELLS).unwrap();
    assert!(a.asc && a.epsg.is_none());
    let (lo, hi) = (centre(NR - 1, 0), centre(0, NC - 1));
    assert_eq!(a.extent(), Some([[lo[0], hi[0]], [lo[1], hi[1]]]));
    assert_eq!(a.min_height(), Some(0.0));
}

#[test]
fn messages_give_world_coordinates_for_a_local_terrain() {
    let pts = [[0.0, 0.0, 1.0], [4.0, 0.0, 1.0], [0.0, 4.0, 1.0]];
    let t = Terrain::from_points(&pts, "dem")
        .unwrap()
        .with_origin([412000.0, 4312000.0, 0.0]);
    let e = t.height_at(5.0, 5.0).unwrap_err().to_string();
    assert!(e.contains("(412005, 4312005) is outside"), "{e}");
    let mut placed = vec![Placed::at(6.0, 1.0)];
    let e = snap_to_ground(&mut placed, &t, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("object 1 at (412006, 4312001)"), "{e}");
}

#[test]
fn asc_tif_and_xyz_give_the_same_surface() {
    let dir = tempfile::tempdir().unwrap();
    let t: Vec<Terrain> = write_files(dir.path())
        .iter()
        .map(|p| Terrain::from_file(p).unwrap())
        .collect();
    for r in 0..NR {
        for c in 0..NC {
            let [x, y] = centre(r, c);
            for terrain in &t {
                assert_eq!(
                    terrain.height_at(x, y).unwrap(),
                    z(r, c),
                    "{terrain:?} at ({x}, {y})"
                );
            }
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        let x = rng.random_range(XLL + 1.0..XLL + 9.0);
        let y = rng.random_range(YLL + 1.0..YLL + 7.0);
        let h: Vec<f64> = t.iter().map(|t| t.height_at(x, y).unwrap()).collect();
        assert!(h[0] == h[1] && h[1] == h[2], "{h:?}");
    }
    assert_eq!(t[0].mesh(2).triangles.len(), 2 * (NC - 1) * (NR - 1));
    assert!(t[0].mesh(2).materials.iter().all(|&m| m == 2));
}

#[test]
fn interpolation_is_linear_inside_triangles() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    // Coordinates and heights on a 1/64 grid, exact in f32, so the mesh holds the data exactly.
    let q = |v: f64| (v * 64.0).round() / 64.0;
    let pts: Vec<[f64; 3]> = (0..300)
        .map(|_| {
            [
                q(rng.random_range(0.0..50.0)),
                q(rng.random_range(0.0..50.0)),
                q(rng.random_range(0.0..10.0)),
            ]
        })
        .collect();
    let t = Terrain::from_points(&pts, "scatter").unwrap();
    for p in &pts {
        assert_eq!(t.height_at(p[0], p[1]).unwrap(), p[2]);
    }
    let mesh = t.mesh(0);
    for k in 0..mesh.triangles.len() {
        let v = mesh.triangle(k).map(|p| p.as_dvec3());
        // Normals up: counter-clockwise seen from above.
        assert!((v[1] - v[0]).cross(v[2] - v[0]).z > 0.0);
        let (a, b) = (rng.random::<f64>(), rng.random::<f64>());
        let (a, b) = if a + b > 1.0 {
            (1.0 - a, 1.0 - b)
        } else {
            (a, b)
        };
        let p = v[0] + a * (v[1] - v[0]) + b * (v[2] - v[0]);
        let h = t.height_at(p.x, p.y).unwrap();
        assert!((h - p.z).abs() < 1e-9, "triangle {k}: {h} vs {}", p.z);
    }
}

#[test]
fn objects_snap_to_a_slope() {
    let plane = |x: f64, y: f64| 5.0 + 0.1 * x + 0.2 * y;
    let pts: Vec<[f64; 3]> = (0..11)
        .flat_map(|i| {
            (0..11).map(move |j| {
                [
                    i as f64 * 10.0,
                    j as f64 * 10.0,
                    plane(i as f64 * 10.0, j as f64 * 10.0),
                ]
            })
        })
        .collect();
    let t = Terrain::from_points(&pts, "slope").unwrap();
    let mut trees = vec![
        Placed::at(12.3, 45.6),
        Placed::at(99.0, 1.0),
        Placed {
            z: Some(3.0),
            ..Placed::at(50.0, 50.0)
        },
    ];
    snap_to_ground(&mut trees, &t, 0.25).unwrap();
    assert!((trees[0].z.unwrap() - plane(12.3, 45.6) - 0.25).abs() < 1e-9);
    assert!((trees[1].z.unwrap() - plane(99.0, 1.0) - 0.25).abs() < 1e-9);
    assert_eq!(trees[2].z, Some(3.0));
    let mut out = vec![Placed::at(120.0, 5.0)];
    let e = snap_to_ground(&mut out, &t, 0.0).unwrap_err().to_string();
    assert!(e.contains("object 1") && e.contains("outside"), "{e}");
    // The slope rises 0.1 × 100 across x and 0.2 × 100 across y.
    assert!((t.edge_mismatch([[0.0, 100.0], [0.0, 100.0]], 10).unwrap() - 20.0).abs() < 1e-9);
    // A surface periodic over the tile has no seam.
    let wave = |x: f64, y: f64| {
        (2.0 * std::f64::consts::PI * x / 100.0).sin() + (y / 50.0 * std::f64::consts::PI).cos()
    };
    let pts: Vec<[f64; 3]> = (0..11)
        .flat_map(|i| {
            (0..11).map(move |j| {
                [
                    i as f64 * 10.0,
                    j as f64 * 10.0,
                    wave(i as f64 * 10.0, j as f64 * 10.0),
                ]
            })
        })
        .collect();
    let w = Terrain::from_points(&pts, "wave").unwrap();
    assert!(w.edge_mismatch([[0.0, 100.0], [0.0, 100.0]], 37).unwrap() < 1e-9);
}

#[test]
fn holes_and_bad_input_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hole.asc");
    std::fs::write(&p, "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nnodata_value -9999\n1 2\n3 -9999\n").unwrap();
    let e = Terrain::from_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("hole.asc:8") && e.contains("row 2 column 2") && e.contains("hole"),
        "{e}"
    );
    std::fs::write(&p, "ncols 2\nnrows 2\nxllcorner 0\ncellsize 1\n1 2\n3 4\n").unwrap();
    assert!(Terrain::from_file(&p)
        .unwrap_err()
        .to_string()
        .contains("yllcorner"));
    std::fs::write(
        &p,
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3\n",
    )
    .unwrap();
    assert!(Terrain::from_file(&p)
        .unwrap_err()
        .to_string()
        .contains("3 values"));
    let t = dir.path().join("hole.tif");
    let mut data: Vec<f32> = (0..NR * NC).map(|k| k as f32).collect();
    data[7] = -32768.0;
    write_tif(&t, &data, Some("-32768"));
    let e = Terrain::from_file(&t).unwrap_err().to_string();
    assert!(e.contains("row 2 column 3"), "{e}");
    let x = dir.path().join("bad.xyz");
    std::fs::write(&x, "0 0 1\n1 0 1\n0 1 oops\n").unwrap();
    let e = Terrain::from_file(&x).unwrap_err().to_string();
    assert!(e.contains("bad.xyz:3"), "{e}");
    std::fs::write(&x, "0 0 1\n1 1 1\n2 2 1\n").unwrap();
    assert!(Terrain::from_file(&x)
        .unwrap_err()
        .to_string()
        .contains("on a line"));
    std::fs::write(&x, "0 0 1\n1 0 1\n0 1 1\n0 0 2\n").unwrap();
    assert!(Terrain::from_file(&x)
        .unwrap_err()
        .to_string()
        .contains("different heights"));
    std::fs::write(&x, "0 0 1\n1 0 1\n0 1 nan\n").unwrap();
    assert!(Terrain::from_file(&x)
        .unwrap_err()
        .to_string()
        .contains("not finite"));
    assert!(Terrain::from_file(&dir.path().join("dem.las"))
        .unwrap_err()
        .to_string()
        .contains("unknown DEM format"));
    assert!(Terrain::from_file(&dir.path().join("none.asc"))
        .unwrap_err()
        .to_string()
        .contains("none.asc"));
    let flat =
        Terrain::from_points(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "tri").unwrap();
    assert!(flat
        .height_at(1.0, 1.0)
        .unwrap_err()
        .to_string()
        .contains("outside"));
}

/// The error of reading `text` as `name` with `read`.
fn read_err(name: &str, text: &str, read: impl Fn(&Path) -> Result<Vec<[f64; 3]>>) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    read(&p).unwrap_err().to_string()
}

const ASC_TAIL: &str = "xllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";

#[test]
fn asc_header_counts_must_be_whole_positive_and_within_budget() {
    let asc = |h: &str| read_err("dem.asc", &format!("{h}{ASC_TAIL}"), read_asc);
    let e = asc("ncols 4.5\nnrows 1\n");
    assert!(
        e.contains("dem.asc:1: ncols must be a whole number") && e.contains("4.5"),
        "{e}"
    );
    let e = asc("nrows 2\nncols 0\n");
    assert!(e.contains("dem.asc:2: ncols must be a whole number"), "{e}");
    // The fuzz crash: 4.4e38 saturated to usize::MAX and ncols × nrows overflowed.
    let e = asc("ncols 4.4e38\nnrows 2\n");
    assert!(
        e.contains("dem.asc:1: ncols 4.4e38 exceeds the DEM cell limit"),
        "{e}"
    );
    // 1e10 cells over a 4-value file: refused before any allocation, by the value count.
    let e = asc("ncols 100000\nnrows 100000\n");
    assert!(
        e.contains("4 values, expected ncols × nrows = 10000000000"),
        "{e}"
    );
    // The budget itself, and raising it.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("dem.asc");
    std::fs::write(&p, format!("ncols 2\nnrows 2\n{ASC_TAIL}")).unwrap();
    let e = read_asc_limited(&p, 3).unwrap_err().to_string();
    assert!(
        e.contains("dem.asc:2: ncols × nrows = 4 cells exceeds the DEM cell limit of 3")
            && e.contains("max_dem_cells"),
        "{e}"
    );
    assert_eq!(read_asc_limited(&p, 4).unwrap().len(), 4);
    assert!(Terrain::from_file_limited(&p, 3).is_err());
    assert_eq!(Terrain::from_file_limited(&p, 4).unwrap().num_points(), 4);
}

#[test]
fn asc_header_values_must_be_finite() {
    let text = "ncols 2\nnrows 2\nxllcorner nan\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";
    let e = read_err("dem.asc", text, read_asc);
    assert!(
        e.contains("dem.asc:3: header `xllcorner` must be a finite number"),
        "{e}"
    );
    let text = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize inf\n1 2\n3 4\n";
    let e = read_err("dem.asc", text, read_asc);
    assert!(e.contains("dem.asc:5: header `cellsize`"), "{e}");
    let text = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2\n3 4\n";
    let e = read_err("dem.asc", text, read_asc);
    assert!(
        e.contains("dem.asc:5: cellsize") && e.contains("positive"),
        "{e}"
    );
    // A NaN nodata value is allowed (NaN cells are holes anyway).
    let text =
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nnodata_value nan\n1 2\n3 4\n";
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("dem.asc");
    std::fs::write(&p, text).unwrap();
    assert_eq!(read_asc(&p).unwrap().len(), 4);
}

#[test]
fn xyz_rejects_non_finite_values_and_duplicates_with_lines() {
    let e = read_err("dem.xyz", "x y z\n0 0 1\n1 0 1\n2 2 nan\n", read_xyz);
    assert!(e.contains("dem.xyz:4: height NaN is not finite"), "{e}");
    let e = read_err("dem.xyz", "0 0 1\ninf 0 1\n", read_xyz);
    assert!(e.contains("dem.xyz:2: x inf is not finite"), "{e}");
    let text = "0 0 1\n5 5 1\n9 0 2\n\n# c\n5 5 3\n0 9 1\n";
    let e = read_err("dem.xyz", text, read_xyz);
    assert!(
        e.contains(
            "dem.xyz:6: two points at (5, 5) have different heights 1 (line 2) and 3 (line 6)"
        ),
        "{e}"
    );
    // The same point twice with the same height is harmless.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("dem.xyz");
    std::fs::write(&p, "0 0 1\n5 5 1\n9 0 2\n5 5 1\n").unwrap();
    assert_eq!(read_xyz(&p).unwrap().len(), 4);
    let e = read_xyz_limited(&p, 3).unwrap_err().to_string();
    assert!(
        e.contains("dem.xyz:4: more than 3 points") && e.contains("max_dem_cells"),
        "{e}"
    );
}

#[test]
fn geotiff_over_the_cell_budget_is_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    let [_, tif, _] = write_files(dir.path());
    assert_eq!(
        read_geotiff_limited(&tif, (NC * NR) as u64).unwrap().len(),
        NC * NR
    );
    let e = read_geotiff_limited(&tif, 19).unwrap_err().to_string();
    assert!(
        e.contains("5 × 4 image has 20 pixels") && e.contains("max_dem_cells"),
        "{e}"
    );
}

#[test]
fn degenerate_point_sets_are_found_before_triangulating() {
    // A million collinear points (which the triangulation takes quadratic time over): refused
    // by the linear pre-check, with the line's ends.
    let line: Vec<[f64; 3]> = (0..1_000_000)
        .map(|i| [f64::from(i), 2.0 * f64::from(i), 1.0])
        .collect();
    let e = Terrain::from_points(&line, "dem.xyz")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1000000 points give no triangle: all lie on a line, from"),
        "{e}"
    );
    assert!(e.contains("(999999, 1999998)"), "{e}");
    // All at one (x, y) with one height: one distinct point.
    let same = vec![[3.0, 4.0, 1.0]; 10];
    let e = Terrain::from_points(&same, "p").unwrap_err().to_string();
    assert!(e.contains("fewer than 3 points (1)"), "{e}");
    assert_eq!(
        super::degenerate(&[[3.0, 4.0, 1.0], [3.0, 4.0, 2.0], [3.0, 4.0, 3.0]]),
        Some("all lie at (3, 4)".into())
    );
    // One point off the line by a millimetre over a kilometre spans an area.
    let mut bent: Vec<[f64; 3]> = (0..=1000).map(|i| [f64::from(i), 0.0, 0.0]).collect();
    assert!(super::degenerate(&bent).is_some());
    bent.push([500.0, 1e-3, 0.0]);
    assert_eq!(super::degenerate(&bent), None);
    // Rounding noise far below the 1e-9 tolerance is still a line.
    let noisy: Vec<[f64; 3]> = (0..100)
        .map(|i| [0.1 * f64::from(i), 0.3 * f64::from(i), 0.0])
        .collect();
    assert!(super::degenerate(&noisy).is_some());
}

#[test]
fn a_nodata_tag_that_is_no_number_and_a_repeated_asc_key_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("dem.tif");
    let data: Vec<f32> = (0..NR * NC).map(|k| k as f32).collect();
    write_tif(&t, &data, Some("none"));
    let e = Terrain::from_file(&t).unwrap_err().to_string();
    assert!(
        e.contains("GDAL_NODATA tag (42113) is `none`, not a number"),
        "{e}"
    );
    write_tif(&t, &data, Some("-9999"));
    assert!(Terrain::from_file(&t).is_ok());
    let a = dir.path().join("dem.asc");
    std::fs::write(
        &a,
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nNCOLS 3\n1 2\n3 4\n",
    )
    .unwrap();
    let e = Terrain::from_file(&a).unwrap_err().to_string();
    assert!(
        e.contains("dem.asc:6: header `ncols` appears twice (first on line 1)"),
        "{e}"
    );
    // A cell of 1e30 m and a height of 1e38 m are outside the representable world.
    std::fs::write(
        &a,
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1e30\n1 2\n3 4\n",
    )
    .unwrap();
    let e = Terrain::from_file(&a).unwrap_err().to_string();
    assert!(
        e.contains(
            "dem.asc:5: header `cellsize` (or `dx`): 1e30 is outside the range of a DEM cell size"
        ),
        "{e}"
    );
    std::fs::write(
        &a,
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 1e38\n",
    )
    .unwrap();
    let e = Terrain::from_file(&a).unwrap_err().to_string();
    assert!(
        e.contains(
            "dem.asc:7: height at row 2 column 2: 1e38 is outside the range of a world height"
        ),
        "{e}"
    );
}
