//! `sylva figures` end to end: tiny versions of forest385, oasis and a perf scene rendered on
//! the CPU by `sylva run` (and a tiny `sylva bench`), then every figure command on their output
//! folders; plus the error paths on hand-made folders (missing folder, malformed files).
//!
//! The "Vulkan" folder of forest385 is a second CPU run at another spp (same scene, different
//! noise), so the agreement statistics exist without a GPU; the legend then says
//! `Vulkan (cpu run)`.

mod util;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use util::*;

fn failed(out: &Output) -> String {
    assert!(
        !out.status.success(),
        "sylva should have failed:\n{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(out.status.code(), Some(1), "an error, not a panic");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// `text` with each (from, to) replaced; each `from` must occur exactly once, so the test
/// fails loudly when the real experiment file changes shape.
fn edit(text: &str, edits: &[(&str, &str)]) -> String {
    let mut t = text.to_string();
    for (from, to) in edits {
        assert_eq!(
            t.matches(from).count(),
            1,
            "`{from}` is not in the file once"
        );
        t = t.replace(from, to);
    }
    t
}

/// Writes a tiny version of `scenes/REL` into `dir` and returns its path.
fn tiny(dir: &Path, rel: &str, edits: &[(&str, &str)]) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenes").join(rel)).expect("scene file");
    let path = dir.join(Path::new(rel).file_name().expect("name"));
    std::fs::write(&path, edit(&text, edits)).expect("write tiny scene");
    path
}

fn run_cpu(exp: &Path, spp: &str, out: &Path) {
    ok(&sylva(&[
        "run",
        s(exp),
        "--backend",
        "cpu",
        "--spp",
        spp,
        "-q",
        "--output",
        s(out),
    ]));
}

/// The visible strings of an SVG (plotters writes each `<text>`'s content on its own line).
fn svg_texts(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            Some(body.trim().replace("&amp;", "&"))
        })
        .collect()
}

fn has(texts: &[String], want: &str) -> bool {
    texts.iter().any(|t| t.contains(want))
}

fn count(texts: &[String], want: &str) -> usize {
    texts.iter().filter(|t| t.contains(want)).count()
}

/// Asserts the PNG decodes to a non-blank image.
fn check_png(path: &Path) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a frame");
    assert!(info.width >= 400 && info.height >= 300, "{info:?}");
    let dark = buf[..info.buffer_size()]
        .iter()
        .filter(|&&c| c < 100)
        .count();
    assert!(
        dark > 1000,
        "{}: almost blank ({dark} dark bytes)",
        path.display()
    );
}

#[test]
fn figure_commands_draw_tiny_experiments() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();

    // forest385 at test size: 12 trees on a 20 m tile, 5 principal-plane views at 2 m pixels.
    let forest = tiny(
        d,
        "forest385.yaml",
        &[
            ("extent: [[0, 100], [0, 100]]", "extent: [[0, 20], [0, 20]]"),
            ("count: 385", "count: 12"),
            ("zeniths: [-75, 75, 5]", "zeniths: [-60, 60, 30]"),
            ("\n    resolution: 1.0\n", "\n    resolution: 2.0\n"),
        ],
    );
    let (cpu, vk) = (d.join("f-cpu"), d.join("f-vk"));
    run_cpu(&forest, "2", &cpu);
    run_cpu(&forest, "3", &vk);

    // oasis at test size: 3 view zeniths, 5 m pixels (the corn rows and belts unchanged).
    let data = root().join("scenes/data");
    let dem = format!("dem: {}}}", s(&data.join("oasis-dem.asc")));
    let trees = format!("file: {},", s(&data.join("oasis-trees.csv")));
    let oasis = tiny(
        d,
        "oasis.yaml",
        &[
            ("dem: data/oasis-dem.asc}", &dem),
            ("file: data/oasis-trees.csv,", &trees),
            ("zeniths: [0, 50, 5]", "zeniths: [0, 50, 25]"),
            ("resolution: 0.5", "resolution: 5"),
            ("resolution: 0.1,", "resolution: 5,"),
        ],
    );
    let oasis_out = d.join("oasis");
    run_cpu(&oasis, "1", &oasis_out);

    // One perf scene at test size, and a tiny bench.
    let perf = tiny(
        d,
        "perf/trees-50k.yaml",
        &[
            (
                "extent: [[0, 1000], [0, 1000]]",
                "extent: [[0, 40], [0, 40]]",
            ),
            ("count: 50000", "count: 80"),
            ("resolution: 1}", "resolution: 4}"),
        ],
    );
    run_cpu(&perf, "1", &d.join("perf/trees-50k-cpu"));
    let bench = d.join("bench.json");
    ok(&sylva(&[
        "bench",
        "--trees",
        "20",
        "--backend",
        "cpu",
        "--pixels",
        "8",
        "--spp",
        "1",
        "--output",
        s(&bench),
    ]));

    let figs = d.join("figs");
    let text = ok(&sylva(&[
        "figures",
        "all",
        "--cpu",
        s(&cpu),
        "--vulkan",
        s(&vk),
        "--oasis",
        s(&oasis_out),
        "--perf",
        s(&d.join("perf")),
        "--bench",
        s(&bench),
        "--max-points",
        "2000",
        "--output",
        s(&figs),
    ]));
    for f in [
        "fig4.png",
        "fig4.svg",
        "fig5.png",
        "fig5.svg",
        "fig6.png",
        "fig6.svg",
        "table1.md",
        "table1.csv",
    ] {
        let p = figs.join(f);
        assert!(text.contains(s(&p)), "{f} not reported:\n{text}");
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 100, "{f}: {len} bytes");
        if f.ends_with(".png") {
            check_png(&p);
        }
    }

    // Figure 4: three panels, both series, agreement text in each panel.
    let t = svg_texts(&figs.join("fig4.svg"));
    for want in [
        "Red BRF",
        "NIR BRF",
        "TIR BT anisotropy",
        "Signed view zenith (°)",
        "BT − BT(nadir) (K)",
        "CPU",
        "Vulkan (cpu run)",
    ] {
        assert!(has(&t, want), "fig4 lacks `{want}`: {t:?}");
    }
    for want in [
        "Vulkan (cpu run) vs CPU (n = 5)",
        "RMSE = ",
        "bias = ",
        "R² = ",
    ] {
        assert_eq!(
            count(&t, want),
            3,
            "fig4: `{want}` not in each panel: {t:?}"
        );
    }
    assert!(has(&t, " K"), "fig4: BT statistics without unit: {t:?}");

    // Figure 5: 2 resolutions × 3 bands, titled with the sensor's resolution.
    let t = svg_texts(&figs.join("fig5.svg"));
    for want in [
        "Red BRF, 0.2 m",
        "NIR BRF, 0.2 m",
        "TIR BT, 0.2 m",
        "Red BRF, 1.0 m",
        "NIR BRF, 1.0 m",
        "TIR BT, 1.0 m",
        "CPU BRF",
        "Vulkan (cpu run) BRF",
        "CPU BT (K)",
        "Vulkan (cpu run) BT (K)",
    ] {
        assert!(has(&t, want), "fig5 lacks `{want}`: {t:?}");
    }
    // 100 × 100 pixels at 0.2 m (2000 of 10000 drawn), 20 × 20 at 1 m.
    assert_eq!(count(&t, "(n = 10000)"), 3, "{t:?}");
    assert_eq!(count(&t, "(n = 400)"), 3, "{t:?}");
    assert_eq!(count(&t, "2000 of 10000 points drawn"), 3, "{t:?}");
    for want in ["RMSE = ", "bias = ", "R² = "] {
        assert_eq!(
            count(&t, want),
            6,
            "fig5: `{want}` not in each panel: {t:?}"
        );
    }

    // Figure 6: one simulated series at view azimuth 120°, so no agreement text.
    let t = svg_texts(&figs.join("fig6.svg"));
    for want in [
        "Red BRF",
        "NIR BRF",
        "TIR BT anisotropy",
        "View zenith (°), view azimuth 120°",
        "Sylva, cpu (simulated)",
    ] {
        assert!(has(&t, want), "fig6 lacks `{want}`: {t:?}");
    }
    assert!(!has(&t, "RMSE"), "fig6 has one series: {t:?}");

    // Table 1: the perf run and the bench, with their devices and the stage columns.
    let md = std::fs::read_to_string(figs.join("table1.md")).expect("table1.md");
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("perf/trees-50k-cpu/run.json")).expect("run.json"),
    )
    .expect("JSON");
    let device = run["device"].as_str().expect("device");
    assert!(md.contains("| AS build (s) |"), "{md}");
    let lines: Vec<&str> = md.lines().collect();
    assert_eq!(lines.len(), 4, "{md}");
    assert!(
        lines[2].starts_with("| bench ") && lines[2].contains(" instances (red + NIR) | cpu | "),
        "{md}"
    );
    assert!(
        lines[3].starts_with(&format!("| trees-50k | cpu | {device} | 1 | ")),
        "{md}"
    );
    let csv = std::fs::read_to_string(figs.join("table1.csv")).expect("table1.csv");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    // The row's total is the sum of run.json's top-level stages, to CSV precision.
    let total = run["stages_seconds"].as_f64().expect("stages_seconds");
    let row_total: f64 = csv
        .lines()
        .nth(2)
        .unwrap()
        .rsplit(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((row_total - total).abs() < 1e-9, "{row_total} vs {total}");

    // fig5 needs both folders and names the missing one.
    let missing = d.join("no-such-vulkan");
    let err = failed(&sylva(&[
        "figures",
        "fig5",
        "--cpu",
        s(&cpu),
        "--vulkan",
        s(&missing),
        "--output",
        s(&d.join("one")),
    ]));
    assert!(
        err.contains("fig5 needs both") && err.contains(s(&missing)),
        "{err}"
    );
}

/// A hand-made run folder with a 3-view principal plane in red and TIR.
fn fake_run(dir: &Path, backend: &str) {
    std::fs::create_dir_all(dir).unwrap();
    let view = |label: &str, sz: f64, z: f64, a: f64| {
        format!(
            r#"{{"label":"{label}","signed_zenith":{sz},"zenith":{z},"azimuth":{a},"nodata_pixels":0,"exr":"pp_{label}.exr"}}"#
        )
    };
    let run = format!(
        r#"{{"experiment":{{"name":"forest385","file":"none.yaml","hash":"h"}},"backend":"{backend}","device":"test device",
"sensors":[{{"name":"principal_plane","spp":4,"width":2,"height":2,"views":[{},{},{}]}}],
"timings":[{{"stage":"generate","seconds":1.0}},{{"stage":"render","seconds":2.0}}]}}"#,
        view("vz-30", -30.0, 30.0, 302.8),
        view("vz+00", 0.0, 0.0, 122.8),
        view("vz+30", 30.0, 30.0, 122.8),
    );
    std::fs::write(dir.join("run.json"), run).unwrap();
    std::fs::write(
        dir.join("summary.csv"),
        "sensor,view_zenith,view_azimuth,band,quantity,value,stderr\n\
         principal_plane,30,302.8,red,brf,0.04,0.001\n\
         principal_plane,30,302.8,tir,bt,300.5,0.05\n\
         principal_plane,0,122.8,red,brf,0.05,0.001\n\
         principal_plane,0,122.8,tir,bt,301,0.05\n\
         principal_plane,30,122.8,red,brf,0.07,0.001\n\
         principal_plane,30,122.8,tir,bt,303,0.05\n",
    )
    .unwrap();
}

fn sylva_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the sylva binary runs")
}

#[test]
fn default_folders_one_backend_and_bad_inputs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    fake_run(&d.join("out/forest385-cpu"), "cpu");

    // Defaults: out/forest385-cpu exists, out/forest385-vulkan does not.
    let text = ok(&sylva_in(d, &["figures", "fig4"]));
    assert!(
        text.contains("only the CPU series") && text.contains("out/forest385-vulkan"),
        "{text}"
    );
    let t = svg_texts(&d.join("out/figures/fig4.svg"));
    assert!(has(&t, "Red BRF") && has(&t, "TIR BT anisotropy"), "{t:?}");
    assert!(!has(&t, "RMSE") && !has(&t, "Vulkan"), "{t:?}");
    let err = failed(&sylva_in(d, &["figures", "fig5"]));
    assert!(
        err.contains("fig5 needs both") && err.contains("out/forest385-vulkan does not exist"),
        "{err}"
    );
    // `all` makes what it can and says what it skipped.
    let text = ok(&sylva_in(d, &["figures", "all", "-o", "figs"]));
    assert!(
        text.contains("fig5: skipped") && text.contains("fig6: skipped"),
        "{text}"
    );
    assert!(d.join("figs/fig4.svg").is_file());
    // With nothing at all, `all` is an error.
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let err = failed(&sylva_in(&empty, &["figures", "all"]));
    assert!(err.contains("no figure made"), "{err}");
    // An explicit folder that does not exist is an error naming it.
    let err = failed(&sylva_in(d, &["figures", "fig4", "--vulkan", "nope"]));
    assert!(err.contains("--vulkan folder nope does not exist"), "{err}");

    // Malformed summary.csv: the error names the file and the line.
    let bad = d.join("bad");
    fake_run(&bad, "vulkan");
    let csv = std::fs::read_to_string(bad.join("summary.csv")).unwrap();
    std::fs::write(bad.join("summary.csv"), csv.replace("303,", "hot,")).unwrap();
    let err = failed(&sylva_in(d, &["figures", "fig4", "--vulkan", "bad"]));
    assert!(
        err.contains("bad/summary.csv:7: column `value`: `hot` is not a number"),
        "{err}"
    );
    // Malformed run.json: the error names the file and the key.
    std::fs::write(bad.join("summary.csv"), csv).unwrap();
    let run = std::fs::read_to_string(bad.join("run.json")).unwrap();
    std::fs::write(bad.join("run.json"), run.replace(r#""zenith":0,"#, "")).unwrap();
    let err = failed(&sylva_in(d, &["figures", "fig4", "--vulkan", "bad"]));
    assert!(
        err.contains("bad/run.json: `sensors[0].views[1].zenith` is missing"),
        "{err}"
    );
    // A sweep without a nadir view cannot give the BT anisotropy.
    std::fs::write(
        bad.join("run.json"),
        run.replace(r#""signed_zenith":0"#, r#""signed_zenith":5"#),
    )
    .unwrap();
    let err = failed(&sylva_in(d, &["figures", "fig4", "--vulkan", "bad"]));
    assert!(err.contains("no nadir view"), "{err}");
    // No run.json at all: not a finished run.
    std::fs::remove_file(bad.join("run.json")).unwrap();
    let err = failed(&sylva_in(d, &["figures", "fig4", "--vulkan", "bad"]));
    assert!(err.contains("no run.json"), "{err}");
    // Table 1 from a perf folder without runs, and a bench file that is not JSON.
    let err = failed(&sylva_in(d, &["figures", "table1", "--perf", "empty"]));
    assert!(err.contains("perf folder empty: no run.json"), "{err}");
    std::fs::write(d.join("b.json"), "{").unwrap();
    let err = failed(&sylva_in(
        d,
        &[
            "figures",
            "table1",
            "--perf",
            "out/forest385-cpu",
            "--bench",
            "b.json",
        ],
    ));
    assert!(
        err.contains("b.json:1:") && err.contains("not valid JSON"),
        "{err}"
    );
    // The fake run as a perf row: generate 1, render 2, total 3.
    ok(&sylva_in(
        d,
        &[
            "figures",
            "table1",
            "--perf",
            "out/forest385-cpu",
            "-o",
            "t",
        ],
    ));
    let md = std::fs::read_to_string(d.join("t/table1.md")).unwrap();
    assert!(
        md.contains("| forest385 | cpu | test device | 4 | 1.000 | – | 2.000 | – | 3.000 |"),
        "{md}"
    );
}
