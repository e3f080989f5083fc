//! Map outputs read by GDAL itself (`gdalinfo -json`, `gdal_translate`): every orthographic
//! view's GeoTIFF has the experiment's CRS, the footprint's geotransform and corners (to
//! 1e-6 m), one band per value and standard error with descriptions, units, wavelengths and NaN
//! no-data, and pixels equal to the EXR's bit for bit; an open-boundary oblique view has no-data
//! exactly where the EXR has NaN; `output: {geotiff: false}` writes none; the EXR header and
//! run.json carry the same georeferencing, cameras their world pose. CRS keying is checked
//! case by case on encoded files (EPSG projected and geographic, sidecar cases, WKT).
//!
//! Needs gdal-bin: without `gdalinfo` the tests fail under `CI` and skip otherwise.

use std::path::{Path, PathBuf};
use std::process::Command;
use sylva_exp::georef::MapGrid;
use sylva_exp::geotiff::{encode_geotiff, GeoBand, CITATION_MAX_WKT};
use sylva_exp::{ExecuteOptions, Experiment, RunOptions};
use sylva_render::NoProgress;
use sylva_scene::Crs;

/// Whether GDAL's tools are here; without them the test fails under `CI` (which installs
/// gdal-bin) and skips with a message otherwise.
fn gdal_or_skip() -> bool {
    let present = Command::new("gdalinfo")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if present {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!("CI is set but gdalinfo is missing: install gdal-bin (scripts/install-ci-deps.sh)");
    }
    eprintln!("skipped: gdalinfo not found (install gdal-bin; under CI this fails instead)");
    false
}

/// `gdalinfo -json` of `tif`.
fn gdalinfo(tif: &Path) -> serde_json::Value {
    let out = Command::new("gdalinfo")
        .arg("-json")
        .arg(tif)
        .output()
        .expect("gdalinfo runs");
    assert!(
        out.status.success(),
        "gdalinfo {}: {}",
        tif.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "gdalinfo warns on {}: {}",
        tif.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("gdalinfo's JSON")
}

/// The pixels of every band as GDAL decodes them: `gdal_translate` to raw float32 (ENVI, band
/// after band).
fn gdal_pixels(tif: &Path, bands: usize, n: usize) -> Vec<Vec<f32>> {
    let raw = tif.with_extension("raw");
    let out = Command::new("gdal_translate")
        .args([
            "-q",
            "-of",
            "ENVI",
            "-ot",
            "Float32",
            "-co",
            "INTERLEAVE=BSQ",
        ])
        .arg(tif)
        .arg(&raw)
        .output()
        .expect("gdal_translate runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&raw).expect("raw pixels");
    assert_eq!(bytes.len(), 4 * bands * n, "{} bands of {n} pixels", bands);
    let all: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    all.chunks(n).map(<[f32]>::to_vec).collect()
}

fn exr_channel(img: &exr::prelude::FlatImage, name: &str) -> Vec<f32> {
    img.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .unwrap_or_else(|| panic!("no channel {name}"))
        .sample_data
        .values_as_f32()
        .collect()
}

/// The `sylva.georef` attribute of an EXR, parsed.
fn exr_georef(img: &exr::prelude::FlatImage) -> serde_json::Value {
    let a = img.layer_data[0]
        .attributes
        .other
        .get(&exr::prelude::Text::from(
            sylva_exp::output::GEOREF_ATTRIBUTE,
        ))
        .expect("the georef attribute");
    let exr::meta::attribute::AttributeValue::Text(t) = a else {
        panic!("georef is not text: {a:?}");
    };
    serde_json::from_slice(t.bytes()).expect("JSON")
}

/// Bit equality with NaN equal to NaN.
fn same_bits(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

const EXP: &str = r#"
name: maps
seed: 5
crs: CRS
scene:
  extent: [[500, 504], [1200, 1203]]
  boundary: BOUNDARY
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {ellipsoid: {radii: [0.8, 0.8, 0.8]}}
        offset: [0, 0, 1.2]
        leaf: {shape: disc, radius: 0.08, lad: spherical}
        lai: 2
        material: leaf
      placement: {at: [[501.5, 1201.5], [502.8, 1201.2]]}
materials:
  soil:
    optics: {red: {reflectance: 0.2}, tir: {emissivity: 0.95}}
    temperature: 300
  leaf:
    optics: {red: {reflectance: 0.08, transmittance: 0.05}, tir: {emissivity: 0.98}}
    temperature: {sunlit: 303, shaded: 298}
bands:
  red: {range_um: [0.62, 0.69], direct_fraction: 0.8}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 250}}
illumination: {sun: {zenith: 30, azimuth: 120}}
sensors:
SENSORS
output: OUTPUT
"#;

const NADIR: &str = r#"
  nadir:
    orthographic: {resolution: 0.5}
    spp: 2
  cam:
    perspective: {position: [502, 1201.5, 30], look_at: [502, 1201.5, 0], fov: 30, pixels: [4, 3]}
    spp: 1
"#;

fn experiment(dir: &Path, crs: &str, boundary: &str, sensors: &str, output: &str) -> Experiment {
    let text = EXP
        .replace("CRS", crs)
        .replace("BOUNDARY", boundary)
        .replace("SENSORS", sensors.trim_start_matches('\n').trim_end())
        .replace("OUTPUT", output);
    let file = dir.join("maps.yaml");
    std::fs::write(&file, text).expect("write");
    sylva_exp::load(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn render_into(exp: &Experiment, out: &Path) -> sylva_exp::RunReport {
    let opts = RunOptions {
        output: Some(out.to_path_buf()),
        execute: ExecuteOptions::new(&NoProgress),
    };
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    sylva_exp::run::run(exp, &mut cpu, &opts).unwrap_or_else(|e| panic!("{e}"))
}

fn run_json(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("run.json")).expect("run.json")).expect("JSON")
}

/// Checks `tif` against the EXR beside it: geotransform, corners, bands, no-data, pixels.
/// Returns gdalinfo's JSON.
fn check_against_exr(tif: &Path, footprint: [[f64; 2]; 2], res: f64) -> serde_json::Value {
    let info = gdalinfo(tif);
    let (w, h) = (
        ((footprint[0][1] - footprint[0][0]) / res).round() as usize,
        ((footprint[1][1] - footprint[1][0]) / res).round() as usize,
    );
    assert_eq!(info["size"], serde_json::json!([w, h]));
    let gt: Vec<f64> = serde_json::from_value(info["geoTransform"].clone()).unwrap();
    assert_eq!(
        gt,
        [footprint[0][0], res, 0.0, footprint[1][1], 0.0, -res],
        "geotransform"
    );
    let cc = &info["cornerCoordinates"];
    for (key, x, y) in [
        ("upperLeft", footprint[0][0], footprint[1][1]),
        ("upperRight", footprint[0][1], footprint[1][1]),
        ("lowerRight", footprint[0][1], footprint[1][0]),
        ("lowerLeft", footprint[0][0], footprint[1][0]),
    ] {
        let c: [f64; 2] = serde_json::from_value(cc[key].clone()).unwrap();
        assert!(
            (c[0] - x).abs() <= 1e-6 && (c[1] - y).abs() <= 1e-6,
            "{key}: {c:?} vs ({x}, {y})"
        );
    }
    assert_eq!(info["metadata"][""]["AREA_OR_POINT"], "Area");
    let bands = info["bands"].as_array().expect("bands");
    let names: Vec<&str> = bands
        .iter()
        .map(|b| b["description"].as_str().expect("a description"))
        .collect();
    assert_eq!(names, ["red", "red.stderr", "tir.bt", "tir.stderr"]);
    let units: Vec<&str> = bands.iter().map(|b| b["unit"].as_str().unwrap()).collect();
    assert_eq!(units, ["1", "1", "K", "K"]);
    for (b, range) in
        bands
            .iter()
            .zip([["0.62", "0.69"], ["0.62", "0.69"], ["8", "14"], ["8", "14"]])
    {
        assert_eq!(b["type"], "Float32");
        assert_eq!(b["noDataValue"], "NaN", "{b}");
        let md = &b["metadata"][""];
        assert_eq!(md["WAVELENGTH_MIN_UM"], range[0], "{b}");
        assert_eq!(md["WAVELENGTH_MAX_UM"], range[1], "{b}");
    }
    let exr_path = tif.with_extension("exr");
    let img = exr::prelude::read_all_flat_layers_from_file(&exr_path).expect("EXR");
    let pixels = gdal_pixels(tif, names.len(), w * h);
    for (name, px) in names.iter().zip(&pixels) {
        let e = exr_channel(&img, name);
        assert!(
            same_bits(&e, px),
            "band {name}: GeoTIFF and EXR pixels differ"
        );
        assert!(e.iter().any(|v| v.is_finite()), "band {name} has data");
    }
    // The EXR header says the same.
    let g = exr_georef(&img);
    let egt: Vec<f64> = serde_json::from_value(g["map"]["geotransform"].clone()).unwrap();
    assert_eq!(egt, gt, "the EXR's geotransform is GDAL's");
    let units: Vec<(String, String)> = g["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                c["unit"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    for (n, u) in [
        ("red", "1"),
        ("tir.bt", "K"),
        ("tir.radiance", "W m-2 sr-1 um-1"),
    ] {
        assert!(
            units.contains(&(n.to_string(), u.to_string())),
            "{n} in {units:?}"
        );
    }
    info
}

#[test]
fn a_nadir_view_is_a_geotiff_that_gdal_places_and_reads() {
    if !gdal_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path(), "EPSG:32650", "periodic", NADIR, "out");
    let out = dir.path().join("out");
    let report = render_into(&exp, &out);
    let tif = out.join("nadir.tif");
    assert!(
        report.outputs.files.contains(&tif),
        "{:?}",
        report.outputs.files
    );
    assert!(!out.join("cam.tif").exists(), "cameras are not maps");
    assert!(
        !out.join("nadir.tif.aux.xml").exists(),
        "EPSG:32650 needs no sidecar"
    );
    let fp = [[500.0, 504.0], [1200.0, 1203.0]];
    let info = check_against_exr(&tif, fp, 0.5);
    assert_eq!(
        info["stac"]["proj:epsg"], 32650,
        "{}",
        info["coordinateSystem"]
    );
    let wkt = info["coordinateSystem"]["wkt"].as_str().unwrap();
    assert!(wkt.contains("UTM zone 50N"), "{wkt}");

    // run.json: the map of the view and the camera's world pose.
    let run = run_json(&out);
    let sensors = run["sensors"].as_array().unwrap();
    let map = &sensors[0]["views"][0]["map"];
    assert_eq!(map["crs"], "EPSG:32650");
    assert_eq!(map["geotiff"], "nadir.tif");
    assert_eq!(map["footprint"], serde_json::json!(fp));
    assert_eq!(
        map["corners"],
        serde_json::json!([
            [500.0, 1203.0],
            [504.0, 1203.0],
            [504.0, 1200.0],
            [500.0, 1200.0]
        ])
    );
    assert_eq!(map["resolution"], serde_json::json!([0.5, 0.5]));
    assert_eq!(map["geotransform"], info["geoTransform"]);
    assert_eq!(sensors[1]["name"], "cam");
    assert!(
        sensors[1]["views"][0].get("map").is_none(),
        "cameras are not maps"
    );
    assert_eq!(
        sensors[1]["pose"]["position"],
        serde_json::json!([502.0, 1201.5, 30.0])
    );
    assert_eq!(
        sensors[1]["pose"]["look"],
        serde_json::json!([0.0, 0.0, -1.0])
    );
    let cam = exr::prelude::read_all_flat_layers_from_file(out.join("cam.exr")).expect("EXR");
    let g = exr_georef(&cam);
    assert!(g.get("map").is_none());
    assert_eq!(
        g["pose"]["position"],
        serde_json::json!([502.0, 1201.5, 30.0])
    );

    // The same render writes the same GeoTIFF bytes.
    let again = dir.path().join("again");
    render_into(&exp, &again);
    assert!(
        std::fs::read(&tif).unwrap() == std::fs::read(again.join("nadir.tif")).unwrap(),
        "GeoTIFF bytes differ between identical runs"
    );
    assert!(
        std::fs::read(out.join("nadir.exr")).unwrap()
            == std::fs::read(again.join("nadir.exr")).unwrap(),
        "EXR bytes differ between identical runs"
    );
}

#[test]
fn an_open_oblique_view_has_nodata_exactly_where_the_exr_has_nan() {
    if !gdal_or_skip() {
        return;
    }
    // A footprint 1.5 m wider than the tile on each side in x, seen from 40° off nadir toward
    // the east: cells whose lines miss the tile's prism are no-data.
    let sensors = r#"
  oblique:
    orthographic: {zenith: 40, azimuth: 90}
    resolution: 0.5
    footprint: [[498.5, 505.5], [1200, 1203]]
    spp: 2
"#;
    let wkt = r#"'PROJCS["WGS 84 / UTM zone 50N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",117],PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1]]'"#;
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path(), wkt, "open", sensors, "out");
    let out = dir.path().join("out");
    render_into(&exp, &out);
    let tif = out.join("oblique.tif");
    let fp = [[498.5, 505.5], [1200.0, 1203.0]];
    let info = check_against_exr(&tif, fp, 0.5);
    // The WKT case: GDAL reads the CRS from the citation (no sidecar).
    assert!(!out.join("oblique.tif.aux.xml").exists());
    let got = info["coordinateSystem"]["wkt"].as_str().unwrap();
    assert!(got.contains("WGS 84 / UTM zone 50N"), "{got}");
    assert!(got.contains("\"Transverse Mercator\""), "{got}");
    let img = exr::prelude::read_all_flat_layers_from_file(out.join("oblique.exr")).expect("EXR");
    let n = 14 * 6;
    let px = gdal_pixels(&tif, 4, n);
    for (b, name) in ["red", "red.stderr", "tir.bt", "tir.stderr"]
        .iter()
        .enumerate()
    {
        let e = exr_channel(&img, name);
        let nan: Vec<bool> = e.iter().map(|v| v.is_nan()).collect();
        let gdal_nan: Vec<bool> = px[b].iter().map(|v| v.is_nan()).collect();
        assert_eq!(
            nan, gdal_nan,
            "band {name}: no-data differs from the EXR's NaN"
        );
        let count = nan.iter().filter(|&&x| x).count();
        if b == 0 {
            assert!(count > 0 && count < n, "{count} of {n} pixels are no-data");
        }
    }
    let run = run_json(&out);
    assert_eq!(
        run["sensors"][0]["views"][0]["map"]["footprint"],
        serde_json::json!(fp)
    );
}

#[test]
fn geotiff_false_writes_no_geotiff() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(
        dir.path(),
        "EPSG:32650",
        "periodic",
        NADIR,
        "{dir: out, geotiff: false}",
    );
    assert!(!exp.geotiff);
    assert_eq!(exp.output, dir.path().join("out"));
    let out = dir.path().join("out");
    let report = render_into(&exp, &out);
    assert!(out.join("nadir.exr").exists());
    assert!(!out.join("nadir.tif").exists());
    assert!(report
        .outputs
        .files
        .iter()
        .all(|f| f.extension().is_none_or(|e| e != "tif")));
    let run = run_json(&out);
    let map = &run["sensors"][0]["views"][0]["map"];
    assert!(map.get("geotiff").is_none(), "{map}");
    assert_eq!(
        map["footprint"],
        serde_json::json!([[500.0, 504.0], [1200.0, 1203.0]])
    );
    // The map form's errors name the key.
    let file = dir.path().join("bad.yaml");
    let text = std::fs::read_to_string(dir.path().join("maps.yaml"))
        .unwrap()
        .replace("{dir: out, geotiff: false}", "{dir: out, geotif: false}");
    std::fs::write(&file, text).unwrap();
    let e = sylva_exp::load(&file).expect_err("unknown key").to_string();
    assert!(e.contains("geotif") && e.contains("geotiff"), "{e}");
    let text = std::fs::read_to_string(dir.path().join("maps.yaml"))
        .unwrap()
        .replace("{dir: out, geotiff: false}", "{dir: '', geotiff: false}");
    std::fs::write(&file, text).unwrap();
    let e = sylva_exp::load(&file).expect_err("empty dir").to_string();
    assert!(e.contains("output.dir: must not be empty"), "{e}");
    // Without `dir` the folder is the default one.
    let text = std::fs::read_to_string(dir.path().join("maps.yaml"))
        .unwrap()
        .replace("{dir: out, geotiff: false}", "{geotiff: false}");
    std::fs::write(&file, text).unwrap();
    let exp = sylva_exp::load(&file).expect("valid");
    assert_eq!(exp.output, dir.path().join("out").join("maps"));
    assert!(!exp.geotiff);
}

/// Encodes a 3 × 2 two-band GeoTIFF in `crs` and returns gdalinfo's view of it.
fn encoded(dir: &Path, name: &str, crs: &Crs) -> (PathBuf, serde_json::Value) {
    let grid = MapGrid {
        x: [10.0, 13.0],
        y: [45.0, 47.0],
        width: 3,
        height: 2,
        z_ref: 0.0,
    };
    let a = [0.5f32, 1.0, 1.5, 2.0, f32::NAN, 3.0];
    let b = [0.1f32; 6];
    let bands = [
        GeoBand {
            name: "red",
            unit: "1",
            wavelength_um: Some([0.62, 0.69]),
            values: &a,
        },
        GeoBand {
            name: "red.stderr",
            unit: "1",
            wavelength_um: Some([0.62, 0.69]),
            values: &b,
        },
    ];
    let enc = encode_geotiff(&grid, Some(crs), &bands).expect("encode");
    let tif = dir.join(format!("{name}.tif"));
    std::fs::write(&tif, &enc.tif).unwrap();
    if let Some(x) = &enc.aux_xml {
        std::fs::write(dir.join(format!("{name}.tif.aux.xml")), x).unwrap();
    }
    let info = gdalinfo(&tif);
    assert_eq!(
        info["geoTransform"],
        serde_json::json!([10.0, 1.0, 0.0, 47.0, 0.0, -1.0])
    );
    let px = gdal_pixels(&tif, 2, 6);
    assert!(same_bits(&px[0], &a) && same_bits(&px[1], &b), "{px:?}");
    // The tiff crate's decoder reads the same interleaved samples.
    let mut d = tiff::decoder::Decoder::new(std::io::Cursor::new(enc.tif)).expect("a TIFF");
    let tiff::decoder::DecodingResult::F32(v) = d.read_image().expect("pixels") else {
        panic!("not float32");
    };
    let interleaved: Vec<f32> = a.iter().zip(&b).flat_map(|(x, y)| [*x, *y]).collect();
    assert!(same_bits(&v, &interleaved), "{v:?}");
    (tif, info)
}

#[test]
fn every_kind_of_crs_is_read_back_by_gdal() {
    if !gdal_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    // EPSG codes: projected, geographic (also outside 4000..5000), a projected code inside
    // 4000..5000, and ones no 2D GeoKey names (geographic 3D: the sidecar).
    for code in [32650u32, 2056, 4326, 7844, 4026, 4979] {
        let (tif, info) = encoded(dir.path(), &format!("e{code}"), &Crs::Epsg(code));
        assert_eq!(
            info["stac"]["proj:epsg"], code,
            "EPSG:{code}: {}",
            info["coordinateSystem"]
        );
        let sidecar = PathBuf::from(format!("{}.aux.xml", tif.display()));
        assert_eq!(sidecar.exists(), code == 4979, "EPSG:{code} sidecar");
    }
    // WKT: a short WKT 2 with UTF-8 in the citation, a long one in the sidecar.
    let name = "Sylva test TM °";
    let wkt = |pad: usize| {
        format!(
            r#"PROJCRS["{name}{}",BASEGEOGCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563,LENGTHUNIT["metre",1]]],PRIMEM["Greenwich",0,ANGLEUNIT["degree",0.0174532925199433]]],CONVERSION["TM",METHOD["Transverse Mercator",ID["EPSG",9807]],PARAMETER["Latitude of natural origin",0,ANGLEUNIT["degree",0.0174532925199433]],PARAMETER["Longitude of natural origin",117.5,ANGLEUNIT["degree",0.0174532925199433]],PARAMETER["Scale factor at natural origin",0.9996,SCALEUNIT["unity",1]],PARAMETER["False easting",500000,LENGTHUNIT["metre",1]],PARAMETER["False northing",0,LENGTHUNIT["metre",1]]],CS[Cartesian,2],AXIS["easting",east,ORDER[1],LENGTHUNIT["metre",1]],AXIS["northing",north,ORDER[2],LENGTHUNIT["metre",1]]]"#,
            "x".repeat(pad)
        )
    };
    let short = wkt(0);
    assert!(short.len() <= CITATION_MAX_WKT);
    let long = wkt(CITATION_MAX_WKT);
    for (label, w, sidecar) in [("short", short, false), ("long", long, true)] {
        let crs = Crs::parse(&w).expect("WKT");
        let (tif, info) = encoded(dir.path(), label, &crs);
        let got = info["coordinateSystem"]["wkt"].as_str().unwrap_or("");
        assert!(got.contains(name), "{label}: {got}");
        assert!(got.contains("117.5"), "{label}: {got}");
        let aux = PathBuf::from(format!("{}.aux.xml", tif.display()));
        assert_eq!(aux.exists(), sidecar, "{label} sidecar");
    }
}
