//! The `output:` options. `exr_compression`: every compression writes EXR files that the exr
//! crate reads back with every pixel bit-identical to the data (NaN, infinities, subnormals and
//! −0 included), says its compression in the header and in `run.json`, and validates its name.
//! `quicklooks: false` writes no PNG and lists none.

use std::collections::BTreeMap;
use std::path::Path;
use sylva_exp::exr_file::encode_exr;
use sylva_exp::{execute, ExecuteOptions, Experiment, ExrCompression, RunInfo, RunResult};
use sylva_render::NoProgress;

const ALL: [ExrCompression; 5] = [
    ExrCompression::None,
    ExrCompression::Rle,
    ExrCompression::Zips,
    ExrCompression::Zip,
    ExrCompression::Piz,
];

/// The exr crate's name of each compression.
fn exr_name(c: ExrCompression) -> exr::prelude::Compression {
    use exr::prelude::Compression::*;
    match c {
        ExrCompression::None => Uncompressed,
        ExrCompression::Rle => RLE,
        ExrCompression::Zips => ZIP1,
        ExrCompression::Zip => ZIP16,
        ExrCompression::Piz => PIZ,
    }
}

/// An EXR read back: its compression, its text attributes, its channels as bits by name.
struct ReadBack {
    compression: exr::prelude::Compression,
    size: (usize, usize),
    attributes: BTreeMap<String, String>,
    channels: BTreeMap<String, Vec<u32>>,
}

fn read_back(bytes: &[u8]) -> ReadBack {
    use exr::prelude::traits::*;
    // The exr crate's reader, strict about the file's structure.
    let img = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .pedantic()
        .from_buffered(std::io::Cursor::new(bytes))
        .expect("a readable EXR");
    assert_eq!(img.layer_data.len(), 1);
    let layer = &img.layer_data[0];
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let exr::prelude::FlatSamples::F32(v) = &c.sample_data else {
                panic!("{}: not f32", c.name);
            };
            (c.name.to_string(), v.iter().map(|x| x.to_bits()).collect())
        })
        .collect();
    let attributes = layer
        .attributes
        .other
        .iter()
        .map(|(k, v)| {
            let exr::meta::attribute::AttributeValue::Text(t) = v else {
                panic!("{k}: not text");
            };
            let utf8 = String::from_utf8(t.bytes().to_vec()).expect("UTF-8 text");
            (k.to_string(), utf8)
        })
        .collect();
    ReadBack {
        compression: layer.encoding.compression,
        size: (layer.size.x(), layer.size.y()),
        attributes,
        channels,
    }
}

/// `n` values from a 64-bit LCG: noise of every magnitude, with the special values of f32
/// (NaN with payloads, ±∞, ±0, subnormals, the extremes) sprinkled in.
fn awkward(seed: u64, n: usize) -> Vec<f32> {
    let special = [
        f32::NAN,
        f32::from_bits(0x7fc0_1234),
        f32::from_bits(0xffc0_0001),
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.0,
        -0.0,
        f32::from_bits(1),
        f32::from_bits(0x0040_0000),
        f32::MAX,
        f32::MIN,
        f32::MIN_POSITIVE,
    ];
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    (0..n)
        .map(|i| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            if i % 97 == 0 {
                special[(s >> 60) as usize % special.len()]
            } else {
                // A smooth part (compressible) plus noise in the low bits.
                let smooth = 0.3 + 0.2 * ((i % 517) as f32 / 517.0);
                smooth + ((s >> 40) as f32 / (1u64 << 24) as f32) * 1e-3
            }
        })
        .collect()
}

#[test]
fn every_compression_reads_back_bit_identical() {
    // 517 × 263: odd width, and a height that is no multiple of the 16- and 32-line blocks.
    let (w, h) = (517u32, 263u32);
    let n = (w * h) as usize;
    let owned: Vec<(String, Vec<f32>)> = vec![
        ("red".into(), awkward(1, n)),
        ("red.stderr".into(), vec![0.0; n]),
        ("nir".into(), awkward(2, n)),
        (
            "tir.bt".into(),
            (0..n).map(|i| 290.0 + i as f32 * 1e-4).collect(),
        ),
    ];
    let channels: Vec<(&str, &[f32])> = owned
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let attribute = ("sylva.georef", "{\"crs\": \"EPSG:32650\", \"unit\": \"°\"}");
    let mut sizes = BTreeMap::new();
    for c in ALL {
        let bytes = encode_exr(w, h, &channels, &[attribute], c).expect("encodes");
        let back = read_back(&bytes);
        assert_eq!(back.compression, exr_name(c), "{c:?}");
        assert_eq!(back.size, (w as usize, h as usize), "{c:?}");
        assert_eq!(back.attributes.len(), 1, "{c:?}");
        assert_eq!(back.attributes[attribute.0], attribute.1, "{c:?}");
        assert_eq!(back.channels.len(), owned.len(), "{c:?}");
        for (name, values) in &owned {
            let bits: Vec<u32> = values.iter().map(|v| v.to_bits()).collect();
            assert!(back.channels[name] == bits, "{c:?}: channel {name} differs");
        }
        sizes.insert(c.as_str(), bytes.len());
    }
    // Uncompressed holds every sample; the Deflate ones shrink this image.
    let raw = n * owned.len() * 4;
    assert!(sizes["none"] > raw, "{sizes:?}");
    assert!(sizes["zips"] < raw * 3 / 4, "{sizes:?}");
    assert!(sizes["zip"] < raw * 3 / 4, "{sizes:?}");
}

#[test]
fn an_incompressible_block_is_stored_and_still_reads_back() {
    // Pure noise in every bit: Deflate cannot shrink a line, which is then stored raw.
    let (w, h) = (64u32, 40u32);
    let mut s = 7u64;
    let noise: Vec<f32> = (0..w * h)
        .map(|_| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            f32::from_bits((s >> 32) as u32)
        })
        .collect();
    for c in [ExrCompression::Zips, ExrCompression::Zip] {
        let bytes = encode_exr(w, h, &[("a", &noise)], &[], c).expect("encodes");
        let back = read_back(&bytes);
        let bits: Vec<u32> = noise.iter().map(|v| v.to_bits()).collect();
        assert!(back.channels["a"] == bits, "{c:?}");
    }
}

const EXP: &str = r#"
name: compression
seed: 5
scene:
  extent: [[0, 6], [0, 5]]
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {sphere: {radius: 1.2}}
        offset: [0, 0, 2]
        leaf: {shape: square, size: 0.2, lad: spherical}
        lai: 2
        material: leaf
      placement: {at: [[3, 2.5]]}
materials:
  soil:
    optics: {red: {reflectance: 0.2}, tir: {emissivity: 0.95}}
    temperature: 300
  leaf:
    optics: {red: {reflectance: 0.05, transmittance: 0.04}, tir: {reflectance: 0.02}}
    temperature: 295
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 250}}
illumination: {sun: {zenith: 30, azimuth: 120}}
sensors:
  n:
    orthographic: {resolution: 0.1}
    spp: 2
OUTPUT
"#;

fn experiment(dir: &Path, output: &str) -> Experiment {
    let file = dir.join("exp.yaml");
    std::fs::write(&file, EXP.replace("OUTPUT", output)).expect("write");
    sylva_exp::load(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn cpu_result(exp: &Experiment) -> RunResult {
    let scene = exp.build_scene().unwrap_or_else(|e| panic!("{e}"));
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    let opts = ExecuteOptions {
        spp: None,
        progress: &NoProgress,
        info: RunInfo::default(),
    };
    execute(exp, &scene, &mut cpu, &opts).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_experiment_chooses_the_compression_and_run_json_records_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path(), "output: {dir: out, exr_compression: piz}");
    assert_eq!(exp.exr_compression, ExrCompression::Piz);
    let default = experiment(dir.path(), "output: out");
    assert_eq!(default.exr_compression, ExrCompression::Zips);
    let map = experiment(dir.path(), "output: {geotiff: false}");
    assert_eq!(map.exr_compression, ExrCompression::Zips);

    // One render, written once per compression: every file holds the result's pixels.
    let mut result = cpu_result(&exp);
    let view = &result.sensors[0].views[0];
    let expected: BTreeMap<String, Vec<u32>> = view
        .channels()
        .map(|(_, c)| {
            (
                c.name.clone(),
                c.values.iter().map(|v| v.to_bits()).collect(),
            )
        })
        .collect();
    assert!(expected.len() >= 6, "{:?}", expected.keys());
    // A noisy render: the crown and the soil, sampled twice per pixel.
    let distinct: std::collections::BTreeSet<u32> = expected["red"].iter().copied().collect();
    assert!(distinct.len() > 100, "{}", distinct.len());
    for c in ALL {
        result.metadata.output.exr_compression = c;
        let out = dir.path().join(format!("out-{}", c.as_str()));
        result.write(&out).unwrap_or_else(|e| panic!("{c:?}: {e}"));
        let back = read_back(&std::fs::read(out.join("n.exr")).expect("n.exr"));
        assert_eq!(back.compression, exr_name(c), "{c:?}");
        assert!(back.channels == expected, "{c:?}: channels differ");
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("run.json")).expect("run.json"))
                .expect("JSON");
        assert_eq!(json["output"]["exr_compression"], c.as_str(), "{c:?}");
        assert_eq!(json["output"]["geotiff"], true, "{c:?}");
        // The GeoTIFF and the quick looks do not depend on it.
        assert!(out.join("n.tif").is_file() && out.join("n.png").is_file());
    }
}

#[test]
fn an_unknown_compression_is_refused_with_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("exp.yaml");
    let yaml = EXP.replace("OUTPUT", "output:\n  dir: out\n  exr_compression: zip2");
    std::fs::write(&file, &yaml).expect("write");
    let line = yaml
        .lines()
        .position(|l| l.contains("zip2"))
        .expect("the line")
        + 1;
    let e = sylva_exp::load(&file).expect_err("refused").to_string();
    assert!(e.contains(&format!("exp.yaml:{line}:")), "{e}");
    assert!(e.contains("zip2"), "{e}");
    assert!(e.contains("output.exr_compression"), "{e}");
    assert!(e.contains("did you mean `zips`"), "{e}");
    for name in ["none", "rle", "zips", "zip", "piz"] {
        assert!(e.contains(&format!("`{name}`")), "{e}");
    }
}

#[test]
fn quicklooks_false_writes_no_png_and_lists_none() {
    let dir = tempfile::tempdir().expect("temp dir");
    let on = experiment(dir.path(), "output: {dir: out}");
    assert!(on.quicklooks);
    let exp = experiment(dir.path(), "output: {dir: out, quicklooks: false}");
    assert!(!exp.quicklooks);
    let result = cpu_result(&exp);
    let out = dir.path().join("out");
    let report = result.write(&out).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("out")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.ends_with(".png")), "{names:?}");
    for f in ["n.exr", "n.tif", "summary.csv", "run.json"] {
        assert!(names.iter().any(|n| n == f), "{f} missing: {names:?}");
    }
    assert_eq!(report.files.len(), 4, "{:?}", report.files);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).expect("run.json"))
            .expect("JSON");
    assert_eq!(json["output"]["quicklooks"], false);
    assert_eq!(json["quicklooks"], serde_json::json!([]));
    // The other files are those of a run with quick looks.
    let with = cpu_result(&on);
    let out_on = dir.path().join("on");
    with.write(&out_on).unwrap_or_else(|e| panic!("{e}"));
    for f in ["n.exr", "n.tif", "summary.csv"] {
        let a = std::fs::read(out.join(f)).expect("file");
        let b = std::fs::read(out_on.join(f)).expect("file");
        assert!(a == b, "{f} differs");
    }
    assert!(out_on.join("n.png").is_file() && out_on.join("n.tir.png").is_file());
}
