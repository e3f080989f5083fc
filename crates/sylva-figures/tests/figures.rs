//! The figure functions write decodable PNGs of the right size and SVGs with the expected
//! titles, axis labels, legend entries and agreement text, reproducibly.

use std::path::{Path, PathBuf};

use sylva_figures::*;

/// Small panels keep each test well under a second.
const LAYOUT: Layout = Layout {
    panel_width_px: 240,
    panel_height_px: 200,
    columns: 3,
    max_points: 500,
    font_px: 10,
};

/// Decodes a PNG: (width, height, RGB bytes).
fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Number of dark pixels (text, axes) in rows `y0..y1` and columns `x0..x1`.
fn dark_pixels(rgb: &[u8], w: u32, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = 3 * (y * w + x) as usize;
            if rgb[i..i + 3].iter().all(|&c| c < 100) {
                n += 1;
            }
        }
    }
    n
}

/// The visible strings of an SVG (plotters writes each `<text>`'s content on its own line).
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            Some(body.trim().replace("&amp;", "&"))
        })
        .collect()
}

fn pp_panels() -> Vec<PpPanel> {
    let x = vec![-10.0, 0.0, 10.0];
    let s = |label: &str, y: Vec<f64>, se: Option<Vec<f64>>| Series {
        label: label.into(),
        x: x.clone(),
        y,
        stderr: se,
    };
    vec![
        PpPanel {
            title: "Red BRF".into(),
            x_label: VIEW_ZENITH_LABEL.into(),
            y_label: "BRF (red)".into(),
            unit: String::new(),
            // d = (0, 0, 0.1): RMSE = 0.1/√3 = 0.0577, bias = +0.0333, R² = 27/28 = 0.9643.
            series: vec![
                s("CPU", vec![0.1, 0.2, 0.3], Some(vec![0.01, f64::NAN, 0.02])),
                s("Vulkan", vec![0.1, 0.2, 0.4], None),
            ],
        },
        PpPanel {
            title: "NIR BRF".into(),
            x_label: VIEW_ZENITH_LABEL.into(),
            y_label: "BRF (NIR)".into(),
            unit: String::new(),
            series: vec![
                s("CPU", vec![0.3, 0.25, 0.35], None),
                s("Vulkan", vec![0.31, f64::NAN, 0.34], None),
            ],
        },
        PpPanel {
            title: "TIR BT anisotropy".into(),
            x_label: VIEW_ZENITH_LABEL.into(),
            y_label: "BT − BT(nadir) (K)".into(),
            unit: "K".into(),
            // d = (−0.5, 0, 0.5): RMSE = √(1/6) = 0.408 K, bias = 0.
            series: vec![
                s("CPU", vec![1.0, 0.0, 2.0], None),
                s("Vulkan", vec![0.5, 0.0, 2.5], None),
            ],
        },
    ]
}

#[test]
fn principal_plane_figure_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("out/figure4");
    let panels = pp_panels();
    let files = principal_plane_figure_with(&panels, &stem, &LAYOUT).unwrap();
    let (png_path, svg_path) = (
        dir.path().join("out/figure4.png"),
        dir.path().join("out/figure4.svg"),
    );
    assert_eq!(files, vec![png_path.clone(), svg_path.clone()]);

    let (w, h, rgb) = decode_png(&png_path);
    assert_eq!((w, h), (3 * 240, 200));
    // Each panel's title strip holds glyphs, so the embedded font rendered in the bitmap.
    for p in 0..3 {
        let n = dark_pixels(&rgb, w, (p * 240 + 60, p * 240 + 180), (0, 24));
        assert!(n > 20, "panel {p}: {n} dark pixels in the title");
    }
    // Both series colours appear (lines and markers).
    for c in [[0x1f, 0x77, 0xb4], [0xff, 0x7f, 0x0e]] {
        assert!(
            rgb.chunks(3).filter(|px| *px == c).count() > 50,
            "colour {c:?}"
        );
    }

    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains(r#"width="720" height="200""#));
    let texts = svg_texts(&svg);
    for want in [
        "Red BRF",
        "NIR BRF",
        "TIR BT anisotropy",
        VIEW_ZENITH_LABEL,
        "BRF (red)",
        "BRF (NIR)",
        "BT − BT(nadir) (K)",
        "CPU",
        "Vulkan",
        "Vulkan vs CPU (n = 3)",
        "Vulkan vs CPU (n = 2)",
        "RMSE = 0.0577",
        "bias = +0.0333",
        "R² = 0.9643",
        "RMSE = 0.408 K",
        "bias = 0 K",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no text {want:?} in {texts:?}"
        );
    }
    assert_eq!(texts.iter().filter(|t| t.starts_with("RMSE")).count(), 3);
    assert_eq!(texts.iter().filter(|t| t.starts_with("bias")).count(), 3);
    assert_eq!(texts.iter().filter(|t| t.starts_with("R²")).count(), 3);
    // The x ticks share the step's decimals.
    assert!(texts.iter().any(|t| t == "-10") && !texts.iter().any(|t| t == "-10.0"));

    // A rerun gives the same bytes.
    let png1 = std::fs::read(&png_path).unwrap();
    principal_plane_figure_with(&panels, &stem, &LAYOUT).unwrap();
    assert_eq!(std::fs::read(&png_path).unwrap(), png1);
    assert_eq!(std::fs::read_to_string(&svg_path).unwrap(), svg);
}

#[test]
fn single_series_panel_has_no_agreement_text() {
    let dir = tempfile::tempdir().unwrap();
    let mut p = pp_panels().remove(0);
    p.series.truncate(1);
    let files = principal_plane_figure_with(&[p], &dir.path().join("one"), &LAYOUT).unwrap();
    let (w, h, _) = decode_png(&files[0]);
    assert_eq!((w, h), (240, 200));
    let texts = svg_texts(&std::fs::read_to_string(&files[1]).unwrap());
    assert!(texts.iter().any(|t| t == "Red BRF"));
    assert!(!texts.iter().any(|t| t.starts_with("RMSE")), "{texts:?}");
}

fn scatter_panels() -> Vec<ScatterPanel> {
    let mut out = Vec::new();
    for (res, n) in [("0.2 m", 2500usize), ("1.0 m", 100)] {
        for (band, unit, base) in [
            ("Red BRF", "", 0.05),
            ("NIR BRF", "", 0.3),
            ("BT", "K", 300.0),
        ] {
            let reference: Vec<f64> = (0..n)
                .map(|i| base * (1.0 + (i % 37) as f64 / 37.0))
                .collect();
            // Test = reference + 0.001·(−1, 0, +1 cycling): bias 0 up to the cycle remainder.
            let test: Vec<f64> = reference
                .iter()
                .enumerate()
                .map(|(i, r)| r + 0.001 * ((i % 3) as f64 - 1.0))
                .collect();
            out.push(ScatterPanel {
                title: format!("{band}, {res}"),
                x_label: format!("CPU {band}"),
                y_label: format!("Vulkan {band}"),
                unit: unit.into(),
                names: ("Vulkan".into(), "CPU".into()),
                reference,
                test,
            });
        }
    }
    out
}

#[test]
fn scatter_figure_writes_a_two_by_three_grid() {
    let dir = tempfile::tempdir().unwrap();
    let panels = scatter_panels();
    let stem = dir.path().join("figure5");
    let files = scatter_figure_with(&panels, &stem, &LAYOUT).unwrap();
    assert_eq!(
        files,
        vec![
            PathBuf::from(format!("{}.png", stem.display())),
            PathBuf::from(format!("{}.svg", stem.display()))
        ]
    );
    let (w, h, rgb) = decode_png(&files[0]);
    assert_eq!((w, h), (3 * 240, 2 * 200));
    for row in 0..2 {
        for col in 0..3 {
            let n = dark_pixels(
                &rgb,
                w,
                (col * 240 + 40, col * 240 + 200),
                (row * 200, row * 200 + 24),
            );
            assert!(n > 20, "panel ({row}, {col}): {n} dark pixels in the title");
        }
    }

    let svg = std::fs::read_to_string(&files[1]).unwrap();
    let texts = svg_texts(&svg);
    for p in &panels {
        for want in [&p.title, &p.x_label, &p.y_label] {
            assert!(texts.iter().any(|t| t == want), "no text {want:?}");
        }
    }
    // d = test − reference cycles −0.001, 0, +0.001 from pixel 0. With 100 pixels the counts
    // are 34, 33, 33: RMSE = 0.001·√0.67 = 8.19e-4, bias = −0.001/100 = −1.00e-5. With 2500
    // they are 834, 833, 833: RMSE = 0.001·√(1667/2500) = 8.17e-4, bias = −4.00e-7.
    let count = |want: &str| texts.iter().filter(|t| *t == want).count();
    assert_eq!(count("RMSE = 8.19e-4"), 2);
    assert_eq!(count("RMSE = 8.19e-4 K"), 1);
    assert_eq!(count("bias = -1.00e-5"), 2);
    assert_eq!(count("bias = -1.00e-5 K"), 1);
    assert_eq!(count("RMSE = 8.17e-4"), 2);
    assert_eq!(count("bias = -4.00e-7 K"), 1);
    assert_eq!(
        texts
            .iter()
            .filter(|t| *t == "Vulkan vs CPU (n = 2500)")
            .count(),
        3
    );
    assert_eq!(
        texts
            .iter()
            .filter(|t| *t == "Vulkan vs CPU (n = 100)")
            .count(),
        3
    );
    assert_eq!(texts.iter().filter(|t| t.starts_with("bias = ")).count(), 6);
    assert_eq!(texts.iter().filter(|t| t.starts_with("R² = ")).count(), 6);
    // 2500 pixels are thinned to 500 drawn; 100 are all drawn.
    assert_eq!(
        texts
            .iter()
            .filter(|t| *t == "500 of 2500 points drawn")
            .count(),
        3
    );
    assert_eq!(svg.matches("<circle").count(), 3 * 500 + 3 * 100);
}

#[test]
fn default_layout_figures_are_the_documented_size() {
    // One tiny panel each at the default 480 × 400 px.
    let dir = tempfile::tempdir().unwrap();
    let pp = principal_plane_figure(&pp_panels()[..1], &dir.path().join("pp")).unwrap();
    assert_eq!(decode_png(&pp[0]).0, 480);
    let sc = scatter_figure(&scatter_panels()[3..4], &dir.path().join("sc")).unwrap();
    let (w, h, _) = decode_png(&sc[0]);
    assert_eq!((w, h), (480, 400));
}
