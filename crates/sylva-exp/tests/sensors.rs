//! The camera, directional-BRF and target-error sensors of issue 9 in the YAML: every form
//! parses into the render spec it means, and every bad value is a diagnostic at its line and key.

use std::path::Path;
use sylva_exp::{from_str, Error, Experiment};
use sylva_render::{SensorKind, StderrTarget};

/// Lines 1–8; the sensors given to [`load`] start on line 9.
const HEAD: &str = "\
scene:
  extent: [[0, 10], [0, 10]]
  boundary: BOUNDARY
  ground: {material: soil}
materials: {soil: {optics: {red: {reflectance: 0.2}}}}
bands: {red: {direct_fraction: 0.8}}
illumination: {sun: {zenith: 30, azimuth: 120}}
sensors:
";

fn load_with(boundary: &str, sensors: &str) -> sylva_exp::Result<Experiment> {
    let text = HEAD.replace("BOUNDARY", boundary) + sensors;
    from_str(&text, Path::new("/nowhere/exp.yaml"))
}

fn load(sensors: &str) -> Experiment {
    match load_with("periodic", sensors) {
        Ok(e) => e,
        Err(e) => panic!("expected the sensors to load:\n{e}"),
    }
}

/// The diagnostics as `LINE: PATH: MESSAGE`.
fn errors_with(boundary: &str, sensors: &str) -> Vec<String> {
    match load_with(boundary, sensors) {
        Ok(_) => panic!("expected errors, but the file loaded:\n{sensors}"),
        Err(Error::Invalid(d)) => {
            d.0.iter()
                .map(|d| format!("{}: {}: {}", d.line, d.path, d.message))
                .collect()
        }
        Err(e) => panic!("expected diagnostics, got {e}"),
    }
}

fn errors(sensors: &str) -> Vec<String> {
    errors_with("periodic", sensors)
}

/// `got` has exactly one diagnostic per entry of `expected` (`LINE: PATH: TEXT`, TEXT within
/// the message), in order.
fn assert_errors(got: &[String], expected: &[&str]) {
    assert_eq!(
        got.len(),
        expected.len(),
        "expected {expected:#?}\ngot {got:#?}"
    );
    for (g, e) in got.iter().zip(expected) {
        let mut parts = e.splitn(3, ": ");
        let (line, path, text) = (
            parts.next().expect("line"),
            parts.next().expect("path"),
            parts.next().expect("text"),
        );
        let prefix = format!("{line}: {path}: ");
        assert!(
            g.starts_with(&prefix) && g[prefix.len()..].contains(text),
            "expected `{e}`, got `{g}`"
        );
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn perspective_with_position_and_look_at() {
    let exp = load(
        "  uav:
    perspective: {position: [5, 5, 100], look_at: [5, 5, 0], fov: 60, pixels: [64, 48]}
    spp: 8
",
    );
    let s = &exp.sensors[0];
    let SensorKind::Perspective {
        position,
        look,
        up,
        fov_deg,
        width,
        height,
    } = s.kind
    else {
        panic!("{:?}", s.kind)
    };
    assert_eq!(position, [5.0, 5.0, 100.0]);
    assert_eq!(look, [0.0, 0.0, -100.0]);
    assert_eq!(up, [0.0, 1.0, 0.0], "north up by default");
    assert_eq!((fov_deg, width, height), (60.0, 64, 48));
    assert_eq!(s.views.len(), 1);
    assert_eq!(s.views[0].label, "");
    assert!(close(s.views[0].zenith_deg, 0.0));
    assert_eq!((s.spp, s.stderr_target), (8, None));
}

/// The first sensor is a perspective camera with look [0, 1, −1] and up [0, 0, 1], so its view's
/// angles are those of the direction toward the camera: zenith 45, azimuth 180.
fn assert_looks_north_45_down(exp: &sylva_exp::Experiment) {
    let SensorKind::Perspective { look, up, .. } = exp.sensors[0].kind else {
        panic!()
    };
    assert_eq!((look, up), ([0.0, 1.0, -1.0], [0.0, 0.0, 1.0]));
    let v = &exp.sensors[0].views[0];
    assert!(
        close(v.zenith_deg, 45.0) && close(v.azimuth_deg, 180.0),
        "{v:?}"
    );
}

#[test]
fn perspective_with_look_and_up() {
    let exp = load(
        "  oblique:
    perspective:
      position: [0, 0, 50]
      look: [0, 1, -1]
      up: [0, 0, 1]
      fov: 40
      pixels: [10, 10]
    spp: 1
",
    );
    assert_looks_north_45_down(&exp);
}

#[test]
fn a_look_and_up_of_any_size_are_directions() {
    // 1e300 overflows f64 when squared and f32 when converted: the directions are scaled to a
    // largest component of 1 first, so they mean what [0, 1, -1] and [0, 0, 1] mean.
    let exp = load(
        "  oblique:
    perspective: {position: [0, 0, 50], look: [0, 1e300, -1e300], up: [0, 0, 1e-300], fov: 40, pixels: [10, 10]}
    spp: 1
",
    );
    assert_looks_north_45_down(&exp);
}

#[test]
fn perspective_from_a_target_distance_and_angles() {
    let exp = load(
        "  frame:
    perspective: {target: [5, 5, 0], distance: 1000, zenith: 30, azimuth: 90, up: [0, 0, 1], fov: 60, pixels: [30, 20]}
    spp: 2
",
    );
    let SensorKind::Perspective { position, look, .. } = exp.sensors[0].kind else {
        panic!()
    };
    // position = target + 1000 · (sin 30 sin 90, sin 30 cos 90, cos 30).
    let expect = [505.0, 5.0, 1000.0 * 30f64.to_radians().cos()];
    for i in 0..3 {
        assert!((position[i] - expect[i]).abs() < 1e-9, "{position:?}");
        assert!((look[i] + (expect[i] - [5.0, 5.0, 0.0][i]) / 1000.0).abs() < 1e-12);
    }
    let v = &exp.sensors[0].views[0];
    assert!(
        close(v.zenith_deg, 30.0) && close(v.azimuth_deg, 90.0),
        "{v:?}"
    );
}

#[test]
fn bad_perspective_cameras_are_errors_at_their_keys() {
    let got = errors(
        "  a:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], fov: 180, pixels: [4, 4]}
    spp: 1
  b:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], fov: 60, pixels: [0, 4]}
    spp: 1
  c:
    perspective: {position: [5, 5, -1], look: [0, 0, -1], fov: 60, pixels: [4, 4]}
    spp: 1
  d:
    perspective: {position: [5, 5, 10], look: [0, 1, 0], fov: 60, pixels: [4, 4]}
    spp: 1
  e:
    perspective: {position: [5, 5, 10], target: [5, 5, 0], fov: 60, pixels: [4, 4]}
    spp: 1
  f:
    perspective: {position: [5, 5, 10], fov: 60, pixels: [4, 4]}
    spp: 1
  g:
    perspective: {position: [5, 5, 10], look_at: [5, 5, 10], fov: 60, pixels: [4, 4]}
    spp: 1
  h:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], zenith: 30, fov: 60, pixels: [4, 4]}
    spp: 1
  i:
    perspective: {target: [5, 5, 0], distance: -3, zenith: 30, fov: 60, pixels: [4, 4]}
    spp: 1
  j:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], up: [0, 0, 2], fov: 60, pixels: [4, 4]}
    spp: 1
  k:
    perspective: {target: [5, 5, 0], distance: 10, zenith: 120, fov: 60, pixels: [4, 4]}
    spp: 1
  l:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], fov: 60, pixels: [4, 4]}
    resolution: 1
    spp: 1
",
    );
    assert_errors(
        &got,
        &[
            "10: sensors.a.perspective.fov: must be in (0, 180) degrees, not 180 (use a `fisheye`",
            "13: sensors.b.perspective.pixels: at least 1 × 1 pixels, not 0 × 4",
            "16: sensors.c.perspective.position: the camera at [5, 5, -1] is below the ground",
            "19: sensors.d.perspective: the default up direction (north, [0, 1, 0]) is parallel",
            "22: sensors.e.perspective: give `position`",
            "25: sensors.f.perspective: missing `look` (a direction) or `look_at`",
            "28: sensors.g.perspective.look_at: the point looked at is the camera's position",
            "31: sensors.h.perspective.zenith: `zenith` belongs to the `target` form",
            "34: sensors.i.perspective.distance: must be positive, not -3",
            "37: sensors.j.perspective.up: the up direction [0.0, 0.0, 2.0] is parallel",
            // Zenith 120 from a target at z = 0 puts the camera below the flat ground.
            "40: sensors.k.perspective: is below the ground",
            "44: sensors.l.resolution: `resolution` is for orthographic sensors",
        ],
    );
}

#[test]
fn unknown_and_mistyped_camera_keys_stop_at_their_line() {
    let got = errors(
        "  a:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], fvo: 60, pixels: [4, 4]}
    spp: 1
",
    );
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(
        got[0].starts_with("10: sensors.a.perspective: unknown field `fvo`"),
        "{got:?}"
    );
    assert!(got[0].contains("did you mean `fov`?"), "{got:?}");
    let got = errors(
        "  a:
    fisheye: {position: [5, 5, 1], direction: sideways, pixels: 8}
    spp: 1
",
    );
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(
        got[0].starts_with("10: sensors.a.fisheye.direction: unknown variant `sideways`"),
        "{got:?}"
    );
}

#[test]
fn fisheye_forms_and_defaults() {
    let exp = load(
        "  up:
    fisheye: {position: [5, 5, 0.05], direction: up, pixels: 64}
    spp: 4
  down:
    fisheye: {position: [5, 5, 30], looking: down, fov: 120, size: 32, rings: 4}
    spp: 4
",
    );
    assert_eq!(
        exp.sensors[0].kind,
        SensorKind::Fisheye {
            position: [5.0, 5.0, 0.05],
            looking_up: true,
            fov_deg: 180.0,
            size: 64,
            rings: 9,
        }
    );
    assert_eq!(exp.sensors[0].views[0].zenith_deg, 180.0);
    assert_eq!(
        exp.sensors[1].kind,
        SensorKind::Fisheye {
            position: [5.0, 5.0, 30.0],
            looking_up: false,
            fov_deg: 120.0,
            size: 32,
            rings: 4,
        }
    );
    assert_eq!(exp.sensors[1].views[0].zenith_deg, 0.0);
}

#[test]
fn bad_fisheyes_are_errors_at_their_keys() {
    let got = errors(
        "  a:
    fisheye: {position: [5, 5, 1], direction: up, fov: 200, pixels: 8}
    spp: 1
  b:
    fisheye: {position: [5, 5, 1], direction: up, pixels: 0, rings: 0}
    spp: 1
  c:
    fisheye: {position: [5, 5, 0], direction: up, pixels: 8}
    spp: 1
",
    );
    assert_errors(
        &got,
        &[
            "10: sensors.a.fisheye.fov: must be in (0, 180] degrees, not 200",
            "13: sensors.b.fisheye.pixels: at least 1 × 1 pixels, not 0",
            "13: sensors.b.fisheye.rings: must be from 1 to 1000, not 0",
            "16: sensors.c.fisheye.position: below the ground",
        ],
    );
}

#[test]
fn brf_directions_principal_plane_and_hemisphere() {
    let exp = load(
        "  list:
    brf: {cells: 16, directions: [[0, 45], [30, 122.8], [30, -60]]}
    spp: 4
  plane:
    brf: {principal_plane: {zeniths: [-75, 75, 5]}}
    paths: 1000000
  hemi:
    brf: {hemisphere: {step: 30}}
    spp: 1
  hemi2:
    brf: {hemisphere: {zenith_step: 10, azimuth_step: 90, max_zenith: 20}}
    spp: 1
",
    );
    let list = &exp.sensors[0];
    assert_eq!(list.kind, SensorKind::Brf { cells: 16 });
    let labels: Vec<&str> = list.views.iter().map(|v| v.label.as_str()).collect();
    assert_eq!(labels, ["vz0_va0", "vz30_va122.8", "vz30_va300"]);
    assert_eq!(list.views[2].azimuth_deg, 300.0);

    let plane = &exp.sensors[1];
    assert_eq!(plane.kind, SensorKind::Brf { cells: 128 });
    assert_eq!(plane.views.len(), 31);
    assert_eq!(plane.views[0].label, "vz-75");
    assert_eq!(plane.views[0].signed_zenith_deg, Some(-75.0));
    assert!(
        close(plane.views[0].azimuth_deg, 300.0),
        "the anti-solar side"
    );
    assert!(close(plane.views[30].azimuth_deg, 120.0));
    // paths / cells² = 1e6 / 16384 = 61.04 → 62 samples per cell.
    assert_eq!(plane.spp, 62);

    // Zeniths 0, 30, 60 (90 is excluded); 12 azimuths each but at the zenith.
    let hemi = &exp.sensors[2];
    assert_eq!(hemi.views.len(), 1 + 2 * 12);
    assert_eq!(hemi.views[1].label, "vz30_va0");
    assert!(hemi.views.iter().all(|v| v.zenith_deg < 90.0));
    let hemi2 = &exp.sensors[3];
    let dirs: Vec<(f64, f64)> = hemi2
        .views
        .iter()
        .map(|v| (v.zenith_deg, v.azimuth_deg))
        .collect();
    assert_eq!(
        dirs,
        [
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 90.0),
            (10.0, 180.0),
            (10.0, 270.0),
            (20.0, 0.0),
            (20.0, 90.0),
            (20.0, 180.0),
            (20.0, 270.0)
        ]
    );
}

#[test]
fn bad_brf_sensors_are_errors_at_their_keys() {
    let got = errors(
        "  a:
    brf: {cells: 0, directions: [[90, 0], [10, 20], [10, 380]]}
    spp: 1
  b:
    brf: {directions: [[0, 0]], hemisphere: {step: 10}}
    spp: 1
  c:
    brf: {directions: [[0, 0]]}
    spp: 4
    paths: 100
  d:
    orthographic: {resolution: 1}
    paths: 100
  e:
    brf: {hemisphere: {step: 10, zenith_step: 5}}
  f:
    brf: {directions: [[0, 0]]}
",
    );
    assert_errors(
        &got,
        &[
            "10: sensors.a.brf.cells: must be from 1 to 10000, not 0",
            "10: sensors.a.brf.directions[0][0]: must be in [0, 90), not 90",
            "10: sensors.a.brf.directions[2]: direction [10, 20] is given twice (also at [0])",
            "13: sensors.b.brf: give exactly one of `directions`, `principal_plane` or `hemisphere` (2 given)",
            "18: sensors.c.paths: give `spp` or `paths`, not both",
            "21: sensors.d.paths: `paths` is for `brf` sensors",
            "22: sensors.e: missing field `spp` (samples per start cell) or `paths`",
            "23: sensors.e.brf.hemisphere: give `step` or `zenith_step` and `azimuth_step`, not both",
            "24: sensors.f: missing field `spp`",
        ],
    );
    let open = errors_with(
        "open",
        "  a:
    brf: {directions: [[0, 0]]}
    spp: 1
",
    );
    assert_errors(
        &open,
        &["10: sensors.a.brf: needs `scene.boundary: periodic`"],
    );
}

#[test]
fn stderr_targets_in_both_forms() {
    let exp = load(
        "  scalar:
    orthographic: {resolution: 1}
    stderr_target: 0.0005
    spp: 4096
  full:
    perspective: {position: [5, 5, 10], look: [0, 0, -1], fov: 60, pixels: [4, 4]}
    stderr_target: {brf: 0.002, per_pixel: true}
    spp: 32
  capped:
    brf: {directions: [[0, 0]]}
    stderr_target: {brf: 0.01, max_spp: 100}
    spp: 10
  small:
    orthographic: {resolution: 1}
    stderr_target: 0.01
    spp: 4
",
    );
    let t = |i: usize| (exp.sensors[i].spp, exp.sensors[i].stderr_target);
    let target = |brf: f64, per_pixel, max_spp| {
        Some(StderrTarget {
            brf: Some(brf),
            bt_k: None,
            per_pixel,
            max_spp,
        })
    };
    // The scalar form: `spp` is the cap, the first round 16 spp (or spp when smaller).
    assert_eq!(t(0), (16, target(0.0005, false, 4096)));
    // The mapping form: spp is the first round, the cap 64 × spp by default.
    assert_eq!(t(1), (32, target(0.002, true, 2048)));
    assert_eq!(t(2), (10, target(0.01, false, 100)));
    assert_eq!(t(3), (4, target(0.01, false, 4)));
    // `--spp` sets the first round and raises the cap to it where needed.
    let spec = exp.render_spec(Some(200));
    assert_eq!(spec.sensors[0].stderr_target.unwrap().max_spp, 4096);
    assert_eq!(spec.sensors[2].stderr_target.unwrap().max_spp, 200);
    assert!(spec.sensors.iter().all(|s| s.spp == 200));
}

#[test]
fn bad_stderr_targets_are_errors_at_their_keys() {
    let got = errors(
        "  a:
    orthographic: {resolution: 1}
    stderr_target: {per_pixel: true}
    spp: 4
  b:
    orthographic: {resolution: 1}
    stderr_target: {brf: -1, bt: 0, max_spp: 2}
    spp: 4
  c:
    orthographic: {resolution: 1}
    stderr_target: 0
    spp: 4
  d:
    orthographic: {resolution: 1}
    stderr_target: {brf: 0.1, max_spp: 1000000}
    spp: 4
",
    );
    assert_errors(
        &got,
        &[
            "11: sensors.a.stderr_target: give a target: `brf` (BRF standard error) or `bt` (K), or both",
            "15: sensors.b.stderr_target.brf: must be positive, not -1",
            "15: sensors.b.stderr_target.bt: must be positive, not 0",
            "15: sensors.b.stderr_target.max_spp: must be from the first round's spp (4) to 65536, not 2",
            "19: sensors.c.stderr_target: must be positive, not 0",
            "23: sensors.d.stderr_target.max_spp: must be from the first round's spp (4) to 65536, not 1000000",
        ],
    );
    let got = errors(
        "  a:
    orthographic: {resolution: 1}
    stderr_target: {brf: 0.1, maxspp: 10}
    spp: 4
",
    );
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(
        got[0].starts_with("11: sensors.a.stderr_target: unknown field `maxspp`"),
        "{got:?}"
    );
}

#[test]
fn one_kind_per_sensor() {
    let got = errors(
        "  a:
    orthographic: {resolution: 1}
    fisheye: {position: [5, 5, 1], direction: up, pixels: 8}
    spp: 1
  b:
    spp: 1
",
    );
    assert_errors(
        &got,
        &[
            "9: sensors.a: not several (`orthographic` and `fisheye` given)",
            "13: sensors.b: missing `orthographic`, `principal_plane`, `zenith_sweep`, `perspective`, `fisheye` or `brf`",
        ],
    );
}

/// A camera below a DEM ground is found when the scene is built: `check_render` (which `run`
/// and `render` call) reports it at the camera's `position`.
#[test]
fn a_camera_below_a_dem_is_reported_at_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut asc = String::from(
        "ncols 5\nnrows 5\nxllcorner -5\nyllcorner -5\ncellsize 5\nNODATA_value -9999\n",
    );
    for _ in 0..5 {
        asc.push_str("10 10 10 10 10\n");
    }
    std::fs::write(dir.path().join("dem.asc"), asc).expect("write");
    let text = "\
scene:
  extent: [[0, 10], [0, 10]]
  boundary: open
  ground: {material: soil, dem: dem.asc}
materials: {soil: {optics: {red: {reflectance: 0.2}}}}
bands: {red: {direct_fraction: 0.8}}
illumination: {sun: {zenith: 30, azimuth: 120}}
sensors:
  ok:
    perspective: {position: [5, 5, 12], look: [0, 0, -1], fov: 60, pixels: [4, 4]}
    spp: 1
  low:
    fisheye:
      direction: up
      position: [5, 5, 5]
      pixels: 8
    spp: 1
";
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, text).expect("write");
    let exp = sylva_exp::load(&file).expect("a DEM height is not known before the build");
    let scene = exp.build_scene().expect("scene");
    match exp.check_render(&scene, None) {
        Err(Error::Invalid(d)) => {
            assert_eq!(d.0.len(), 1);
            let d = &d.0[0];
            assert_eq!(
                (d.line, d.path.as_str()),
                (15, "sensors.low.fisheye.position")
            );
            assert!(d.message.contains("below the ground"), "{d}");
            assert_eq!(d.file, file);
        }
        other => panic!("expected the camera below the DEM, got {other:?}"),
    }
}

/// A footprint beyond the reach of the scene's local origin is found when the spec is resolved
/// against the scene: the renderer's structured error names the sensor and its footprint, which
/// `check_render` reports at the `footprint` key (in the kind block or at the sensor's level).
#[test]
fn a_footprint_out_of_reach_is_reported_at_its_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = "\
scene:
  extent: [[0, 10], [0, 10]]
  boundary: open
  ground: {material: soil}
materials: {soil: {optics: {red: {reflectance: 0.2}}}}
bands: {red: {direct_fraction: 0.8}}
illumination: {sun: {zenith: 30, azimuth: 120}}
sensors:
  near:
    orthographic: {zenith: 0, azimuth: 0}
    resolution: 1
    spp: 1
  far:
    orthographic:
      zenith: 0
      azimuth: 0
      footprint: [[20000, 20010], [0, 10]]
    resolution: 1
    spp: 1
";
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, text).expect("write");
    let exp = sylva_exp::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let scene = exp.build_scene().expect("scene");
    match exp.check_render(&scene, None) {
        Err(Error::Invalid(d)) => {
            assert_eq!(d.0.len(), 1);
            let d = &d.0[0];
            assert_eq!(
                (d.line, d.path.as_str()),
                (17, "sensors.far.orthographic.footprint")
            );
            assert!(d.message.starts_with("the footprint"), "{d}");
            assert!(!d.message.contains("sensor `far`"), "the key names it: {d}");
        }
        other => panic!("expected the footprint out of reach, got {other:?}"),
    }
}

/// The issue-9 cases of the bad-input corpus (tests/bad_inputs/, run through the CLI by
/// tests/bad_inputs.rs) fail `load` with every expected line in the message and a line number.
#[test]
fn the_sensor_cases_of_the_bad_input_corpus_fail_validation() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad_inputs");
    for case in [
        "yaml-camera-fov-180",
        "yaml-camera-zero-pixels",
        "yaml-camera-below-ground",
        "yaml-fisheye-fov-200",
        "yaml-brf-open-boundary",
        "yaml-target-no-value",
    ] {
        let dir = corpus.join(case);
        let expected = std::fs::read_to_string(dir.join("expected.txt")).expect("expected.txt");
        let file = dir.join("experiment.yaml");
        let message = match sylva_exp::load(&file) {
            Ok(_) => panic!("{case}: loads"),
            Err(e) => e.to_string(),
        };
        assert!(
            message.starts_with(&format!("{}:", file.display())),
            "{case}: {message}"
        );
        let line: usize = message[file.display().to_string().len() + 1..]
            .split(':')
            .next()
            .and_then(|l| l.parse().ok())
            .unwrap_or(0);
        assert!(line > 0, "{case}: no line in {message}");
        for l in expected.lines() {
            if l.starts_with('#') || l.starts_with("command:") || l.starts_with("line:") {
                continue;
            }
            assert!(message.contains(l), "{case}: `{l}` not in {message}");
        }
    }
}

/// The periodic wrap budget (4096 side crossings per ray): crowns lifted 5000 m over a 2 m tile
/// need 4336 crossings for a shadow ray toward a sun at 60° and cut 43 % of the diffuse
/// directions, so the pass is refused at the sun's zenith and at the extent, with their lines;
/// the same crowns 1000 m over a 20 m tile need 87 and cut 0.03 %, and pass.
#[test]
fn a_prism_too_tall_for_the_wrap_budget_is_refused_at_the_sun_and_the_extent() {
    let yaml = |side: u32, lift: u32| {
        format!(
            "scene:
  extent: [[0, {side}], [0, {side}]]
  boundary: periodic
  ground: {{material: soil}}
  objects:
    - name: crown
      leaf_cloud:
        shape: {{sphere: {{radius: 0.5}}}}
        offset: [0, 0, {lift}]
        leaf: {{shape: disc, radius: 0.1, lad: spherical}}
        lai: 1
        material: soil
      placement: {{at: [[1, 1]]}}
materials: {{soil: {{optics: {{red: {{reflectance: 0.2, transmittance: 0.1}}}}}}}}
bands: {{red: {{direct_fraction: 0.8}}}}
illumination: {{sun: {{zenith: 60, azimuth: 0}}}}
sensors:
  nadir: {{orthographic: {{zenith: 0, resolution: 1}}, spp: 1}}
"
        )
    };
    let check = |side, lift| {
        let exp = from_str(&yaml(side, lift), Path::new("/nowhere/exp.yaml")).expect("valid");
        let scene = exp.build_scene().expect("scene");
        exp.check_render(&scene, None)
    };
    match check(2, 5000) {
        Err(Error::Invalid(d)) => {
            let got: Vec<(usize, &str)> = d.0.iter().map(|d| (d.line, d.path.as_str())).collect();
            assert_eq!(
                got,
                [(16, "illumination.sun.zenith"), (2, "scene.extent")],
                "{d:?}"
            );
            assert!(d.0[0].message.contains("cross its sides 433"), "{}", d.0[0]);
            assert!(
                d.0[1].message.contains("% of diffuse directions"),
                "{}",
                d.0[1]
            );
        }
        other => panic!("expected the wrap budget to refuse it, got {other:?}"),
    }
    assert!(check(20, 1000).is_ok());
}
