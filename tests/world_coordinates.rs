//! World coordinates (issue 14, item 1): an experiment translated by a vector of whole metres,
//! with its DEM and tree list translated alike, renders the same images and summary.csv as the
//! untranslated one: bit for bit on the CPU, within noise on Vulkan. A layout f32 cannot hold
//! (a camera 10⁷ m away) is refused at its line, not rendered wrong.

mod util;

use std::path::Path;
use sylva_exp::{ExecuteOptions, Experiment};
use sylva_render::Renderer;
use sylva_render::{NoProgress, Render};
use util::{renderers, Backend};

/// The offsets tried: none, the issue's UTM tile corner at 1500 m, 10⁶ m in x and y, and a
/// large negative height.
const OFFSETS: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [412_000.0, 4_312_000.0, 1500.0],
    [1_000_000.0, 1_000_000.0, 0.0],
    [0.0, 0.0, -9000.0],
];

/// Writes the DEM, the tree list and the experiment of the plot translated by `d` into `dir`,
/// and loads it. Every coordinate is a multiple of 1/64 m, so the translated inputs are exact
/// in f64 and the local coordinates equal the untranslated ones exactly.
fn translated(dir: &Path, d: [f64; 3]) -> Experiment {
    let [dx, dy, dz] = d;
    // A 21 × 21 grid of cell centres 1 m apart over the 20 m tile: a periodic bump field whose
    // opposite edges match, heights rounded to 1/64 m.
    let mut asc = format!(
        "ncols 21\nnrows 21\nxllcenter {dx}\nyllcenter {dy}\ncellsize 1\nnodata_value -9999\n"
    );
    for r in 0..21 {
        let y = (20 - r) as f64;
        let row: Vec<String> = (0..21)
            .map(|c| {
                let x = c as f64;
                let t = std::f64::consts::TAU / 20.0;
                let h = 1.5 * (t * x).sin() * (t * y).sin() + 0.5 * (t * x).cos() * (t * y).cos();
                format!("{}", dz + 3.0 + (h * 64.0).round() / 64.0)
            })
            .collect();
        asc.push_str(&row.join(" "));
        asc.push('\n');
    }
    std::fs::write(dir.join("dem.asc"), asc).unwrap();
    let mut csv = String::from("x,y,rotation,scale\n");
    for (x, y, rot, s) in [
        (5.25, 6.5, 10.0, 1.0),
        (14.75, 4.125, 200.0, 0.875),
        (9.5, 15.0, 0.0, 1.25),
        (19.5, 18.25, 45.0, 1.0),
    ] {
        csv.push_str(&format!("{},{},{rot},{s}\n", dx + x, dy + y));
    }
    std::fs::write(dir.join("trees.csv"), csv).unwrap();
    let yaml = format!(
        r#"
seed: 7
scene:
  extent: [[{x0}, {x1}], [{y0}, {y1}]]
  ground: {{material: soil, dem: dem.asc}}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {{sphere: {{radius: 1.5}}}}
        offset: [0, 0, 2.5]
        leaf: {{shape: square, size: 0.12, lad: spherical}}
        lai: 2
        material: leaf
      placement: {{file: trees.csv}}
    - name: marker
      leaf_cloud:
        shape: {{sphere: {{radius: 0.75}}}}
        offset: [0, 0, 1]
        leaf: {{shape: square, size: 0.1, lad: spherical}}
        lai: 1.5
        material: leaf
      placement: {{at: [[{mx}, {my}], [{nx}, {ny}, {nz}]]}}
materials:
  soil: {{optics: {{red: {{reflectance: 0.1}}, nir: {{reflectance: 0.3}}}}}}
  leaf: {{optics: {{red: {{reflectance: 0.08, transmittance: 0.05}}, nir: {{reflectance: 0.45, transmittance: 0.4}}}}}}
bands:
  red: {{range_um: [0.6, 0.7], direct_fraction: 0.8}}
  nir: {{range_um: [0.8, 0.9], direct_fraction: 0.85}}
illumination:
  sun: {{zenith: 35, azimuth: 120}}
sensors:
  nadir:
    orthographic: {{zenith: 0, azimuth: 0, resolution: 1}}
    spp: 6
  patch:
    orthographic: {{zenith: 30, azimuth: 90, resolution: 0.5, footprint: [[{px0}, {px1}], [{py0}, {py1}]], z_ref: {zr}}}
    spp: 4
  drone:
    perspective: {{position: [{cx}, {cy}, {cz}], look_at: [{tx}, {ty}, {tz}], fov: 60, pixels: [24, 16]}}
    spp: 4
output: out
"#,
        x0 = dx,
        x1 = dx + 20.0,
        y0 = dy,
        y1 = dy + 20.0,
        mx = dx + 2.5,
        my = dy + 17.5,
        nx = dx + 12.0,
        ny = dy + 10.0,
        nz = dz + 4.5,
        px0 = dx + 5.0,
        px1 = dx + 15.0,
        py0 = dy + 5.0,
        py1 = dy + 15.0,
        zr = dz + 3.25,
        cx = dx + 3.0,
        cy = dy - 6.0,
        cz = dz + 25.0,
        tx = dx + 10.0,
        ty = dy + 10.0,
        tz = dz + 3.0,
    );
    let path = dir.join("experiment.yaml");
    std::fs::write(&path, yaml).unwrap();
    sylva_exp::load(&path).unwrap_or_else(|e| panic!("offset {d:?}: {e}"))
}

/// The CPU render of `exp`, and the summary.csv and run.json that `render_scene` writes for it
/// into `dir/out`.
fn render_and_write(exp: &Experiment, dir: &Path) -> (Render, String, String) {
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let scene = exp.build_scene().unwrap();
    let out = dir.join("out");
    let opts = sylva_exp::RunOptions {
        output: Some(out.clone()),
        execute: ExecuteOptions::new(&NoProgress),
    };
    sylva_exp::render_scene(exp, &scene, &mut cpu, &opts).unwrap();
    let render = cpu
        .resolve_and_render(&scene, &exp.render_spec(None), &NoProgress)
        .unwrap();
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    (render, read("summary.csv"), read("run.json"))
}

/// The origin recorded in run.json.
fn origin_of(run_json: &str) -> Vec<f64> {
    let v: serde_json::Value = serde_json::from_str(run_json).unwrap();
    v["origin"]
        .as_array()
        .expect("run.json has origin")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn translated_experiments_render_alike_on_the_cpu_bit_for_bit() {
    let dirs: Vec<tempfile::TempDir> = OFFSETS
        .iter()
        .map(|_| tempfile::tempdir().unwrap())
        .collect();
    let base_exp = translated(dirs[0].path(), OFFSETS[0]);
    let base_scene = base_exp.build_scene().unwrap();
    let leaves: usize = base_scene.meshes.iter().map(|m| m.triangles.len()).sum();
    assert!(
        leaves > 1000,
        "a scene of {leaves} triangles is too small to show anything"
    );
    let (base, base_csv, base_json) = render_and_write(&base_exp, dirs[0].path());
    // The origin sits at the floor of the ground's lowest point, a whole number of metres.
    let ground_min = origin_of(&base_json)[2];
    assert!(
        ground_min.fract() == 0.0 && (0.0..3.0).contains(&ground_min),
        "{ground_min}"
    );
    assert_eq!(origin_of(&base_json), [0.0, 0.0, ground_min]);
    assert!(base
        .views
        .iter()
        .all(|v| v.nodata == 0 || v.sensor == "drone"));
    for (d, dir) in OFFSETS.iter().zip(&dirs).skip(1) {
        let exp = translated(dir.path(), *d);
        let scene = exp.build_scene().unwrap();
        assert_eq!(
            scene.origin,
            [d[0], d[1], d[2] + ground_min],
            "offset {d:?}"
        );
        // The local scene is the same scene: same geometry, tile and ground.
        assert_eq!(scene.meshes, base_scene.meshes, "offset {d:?}");
        assert_eq!(scene.instances, base_scene.instances, "offset {d:?}");
        assert_eq!(scene.tile, base_scene.tile, "offset {d:?}");
        let (r, csv, json) = render_and_write(&exp, dir.path());
        assert_eq!(origin_of(&json), scene.origin.to_vec(), "offset {d:?}");
        assert_eq!(csv, base_csv, "summary.csv at offset {d:?}");
        assert_eq!(r.views.len(), base.views.len());
        for (a, b) in r.views.iter().zip(&base.views) {
            assert_eq!((a.width, a.height, a.nodata), (b.width, b.height, b.nodata));
            for (ba, bb) in a.bands.iter().zip(&b.bands) {
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(
                    bits(&ba.mean) == bits(&bb.mean) && bits(&ba.stderr) == bits(&bb.stderr),
                    "sensor {} differs at offset {d:?}",
                    a.sensor
                );
            }
        }
    }
}

#[test]
fn translated_experiments_render_alike_on_vulkan_within_noise() {
    let Some((_, mut vk)) = renderers(&[Backend::Vulkan]).pop() else {
        return;
    };
    let dirs: Vec<tempfile::TempDir> = OFFSETS
        .iter()
        .map(|_| tempfile::tempdir().unwrap())
        .collect();
    let renders: Vec<Render> = OFFSETS
        .iter()
        .zip(&dirs)
        .map(|(d, dir)| util::render(&translated(dir.path(), *d), vk.as_mut()))
        .collect();
    let base = &renders[0];
    for (d, r) in OFFSETS.iter().zip(&renders).skip(1) {
        for (v, (a, b)) in r.views.iter().zip(&base.views).enumerate() {
            assert_eq!(a.nodata, b.nodata, "sensor {} at offset {d:?}", a.sensor);
            for band in 0..a.bands.len() {
                let (ma, sa) = util::brf(r, v, band);
                let (mb, sb) = util::brf(base, v, band);
                assert!(mb > 0.01, "sensor {} band {band}: BRF {mb}", a.sensor);
                let se = (sa * sa + sb * sb).sqrt();
                util::assert_close(
                    &format!("vulkan sensor {} band {band} at offset {d:?}", a.sensor),
                    ma,
                    se,
                    mb,
                    4.0,
                    1e-6,
                );
            }
        }
    }
    // And the Vulkan renders agree with the CPU's at the UTM offset (within noise).
    let exp = translated(dirs[1].path(), OFFSETS[1]);
    let cpu = util::render(&exp, &mut sylva_cpu::CpuRenderer::new(None));
    for v in 0..cpu.views.len() {
        for band in 0..cpu.views[v].bands.len() {
            let (mc, sc) = util::brf(&cpu, v, band);
            let (mv, sv) = util::brf(&renders[1], v, band);
            util::assert_close(
                &format!("cpu vs vulkan, sensor {} band {band}", cpu.views[v].sensor),
                mv,
                (sc * sc + sv * sv).sqrt(),
                mc,
                4.0,
                1e-6,
            );
        }
    }
}

#[test]
fn a_camera_ten_thousand_kilometres_away_is_refused_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    translated(dir.path(), OFFSETS[1]);
    let path = dir.path().join("experiment.yaml");
    let yaml = std::fs::read_to_string(&path).unwrap();
    let far = yaml.replace(
        "position: [412003, 4311994, 1525]",
        "position: [412003, 4311994, 10001500]",
    );
    assert_ne!(far, yaml, "the camera line was found");
    std::fs::write(&path, far).unwrap();
    let exp = sylva_exp::load(&path).unwrap();
    let scene = exp.build_scene().unwrap();
    let e = exp.check_render(&scene, None).unwrap_err().to_string();
    assert!(e.contains("sensors.drone.perspective.position"), "{e}");
    assert!(e.contains("from the scene's local origin"), "{e}");
    assert!(e.contains("experiment.yaml:"), "{e}");
    // The same through the CLI: `sylva validate` refuses it.
    let out = util::sylva(&["validate", path.to_str().unwrap()]);
    assert!(!out.status.success());
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(text.contains("local origin"), "{text}");
}
