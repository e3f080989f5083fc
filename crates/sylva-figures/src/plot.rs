//! What every figure shares: the layout, one drawing routine run on both backends, the colours,
//! number formatting and the agreement text box.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::font::{self, FAMILY};
use crate::io::{with_suffix, write_atomic};
use crate::stats::Agreement;

/// Size and arrangement of a multi-panel figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Width of one panel in pixels (at least 160).
    pub panel_width_px: u32,
    /// Height of one panel in pixels (at least 120).
    pub panel_height_px: u32,
    /// Panels per row; `0` puts all panels in one row. Panels fill rows left to right.
    pub columns: usize,
    /// Scatter figures: the most points drawn per panel (statistics always use all points).
    pub max_points: usize,
    /// Size of tick labels and annotations in pixels; titles are 1.3× and axis labels 1.1×.
    pub font_px: u32,
}

impl Default for Layout {
    /// 480 × 400 px panels, three per row, 10,000 scatter points per panel (about 0.7 MB of SVG per panel), 15 px text.
    fn default() -> Self {
        Self {
            panel_width_px: 480,
            panel_height_px: 400,
            columns: 3,
            max_points: 10_000,
            font_px: 15,
        }
    }
}

impl Layout {
    /// Rows and columns for `n` panels.
    pub(crate) fn grid(&self, n: usize) -> (usize, usize) {
        let cols = if self.columns == 0 {
            n
        } else {
            self.columns.min(n)
        }
        .max(1);
        (n.div_ceil(cols), cols)
    }

    /// The whole image size for `n` panels, checked.
    pub(crate) fn image_size(&self, n: usize) -> Result<(u32, u32)> {
        let bad = |message: String| Error::Input {
            what: "layout".into(),
            message,
        };
        if self.panel_width_px < 160 || self.panel_height_px < 120 {
            return Err(bad(format!(
                "panels of {} × {} px are too small (at least 160 × 120)",
                self.panel_width_px, self.panel_height_px
            )));
        }
        if !(6..=200).contains(&self.font_px) {
            return Err(bad(format!("font_px {} is outside 6..=200", self.font_px)));
        }
        let (rows, cols) = self.grid(n);
        let w = cols as u64 * self.panel_width_px as u64;
        let h = rows as u64 * self.panel_height_px as u64;
        if w > 16_384 || h > 16_384 {
            return Err(bad(format!(
                "the figure would be {w} × {h} px (at most 16384 on a side)"
            )));
        }
        Ok((w as u32, h as u32))
    }
}

/// A figure that can draw itself on any plotters backend, so PNG and SVG come from one code path.
pub(crate) trait Figure {
    /// Draws the figure on `root`, already filled white.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

/// Draws `fig` at `size` into `out_stem.png` and `out_stem.svg`, each written atomically, and
/// returns the two paths (PNG first).
pub(crate) fn render<F: Figure>(
    fig: &F,
    size: (u32, u32),
    out_stem: &Path,
) -> Result<Vec<PathBuf>> {
    font::ensure_registered()?;
    let png_path = with_suffix(out_stem, "png");
    let svg_path = with_suffix(out_stem, "svg");
    let plot_err = |path: &Path| {
        let path = path.to_path_buf();
        move |message: String| Error::Plot { path, message }
    };

    let (w, h) = size;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_on(fig, &root).map_err(plot_err(&png_path))?;
    }
    let png_bytes = encode_png(&rgb, size).map_err(|source| Error::Png {
        path: png_path.clone(),
        source,
    })?;

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_on(fig, &root).map_err(plot_err(&svg_path))?;
    }

    write_atomic(&png_path, &png_bytes)?;
    write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png_path, svg_path])
}

fn draw_on<F: Figure, DB: DrawingBackend>(
    fig: &F,
    root: &DrawingArea<DB, Shift>,
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    fig.draw(root)?;
    root.present().map_err(|e| e.to_string())
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> std::result::Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    // Plots are flat colour with thin lines: adaptive filtering and the strongest deflate make
    // them several times smaller than the defaults, at a cost of milliseconds.
    enc.set_compression(png::Compression::Best);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

/// Series colours (the matplotlib "tab10" start): blue, orange, green, red, purple, brown.
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
];

/// Text styles derived from the layout's `font_px`.
pub(crate) struct Fonts {
    pub title: f64,
    pub axis: f64,
    pub tick: f64,
}

impl Fonts {
    pub fn new(layout: &Layout) -> Self {
        let px = layout.font_px as f64;
        Self {
            title: 1.3 * px,
            axis: 1.1 * px,
            tick: px,
        }
    }

    /// Line height of annotation text in pixels.
    pub fn line_px(&self) -> i32 {
        (self.tick * 1.25).ceil() as i32
    }
}

/// Formats `v` with about three significant digits (plain decimals between 1e-3 and 1e5,
/// scientific outside), `n/a` for NaN.
pub(crate) fn fmt_sig(v: f64) -> String {
    if v.is_nan() {
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.2e}");
    }
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// The lines of an agreement annotation: which series against which, then RMSE, bias and R².
pub(crate) fn agreement_lines(s: &Agreement, header: &str, unit: &str) -> Vec<String> {
    let u = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let bias = if s.bias.is_nan() {
        "n/a".to_string()
    } else if s.bias > 0.0 {
        format!("+{}{u}", fmt_sig(s.bias))
    } else {
        format!("{}{u}", fmt_sig(s.bias))
    };
    let rmse = if s.rmse.is_nan() {
        "n/a".to_string()
    } else {
        format!("{}{u}", fmt_sig(s.rmse))
    };
    let r2 = if s.r2.is_nan() {
        "n/a".to_string()
    } else {
        format!("{:.4}", s.r2)
    };
    vec![
        format!("{header} (n = {})", s.n),
        format!("RMSE = {rmse}"),
        format!("bias = {bias}"),
        format!("R² = {r2}"),
    ]
}

/// Draws `lines` in a translucent white box whose upper-left corner is `(inset, inset)` pixels
/// inside the upper-left corner of `area` (a chart's plotting area, in pixel coordinates).
pub(crate) fn draw_text_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lines: &[String],
    fonts: &Fonts,
) -> std::result::Result<(), String> {
    let style: TextStyle = (FAMILY, fonts.tick).into_font().color(&BLACK);
    let pad = 4;
    let inset = 6;
    let lh = fonts.line_px();
    let mut width = 0;
    for l in lines {
        let (w, _) = area
            .estimate_text_size(l, &style)
            .map_err(|e| e.to_string())?;
        width = width.max(w as i32);
    }
    let height = lh * lines.len() as i32;
    area.draw(&Rectangle::new(
        [
            (inset, inset),
            (inset + width + 2 * pad, inset + height + 2 * pad),
        ],
        ShapeStyle::from(&WHITE.mix(0.85)).filled(),
    ))
    .map_err(|e| e.to_string())?;
    for (i, l) in lines.iter().enumerate() {
        area.draw(&Text::new(
            l.clone(),
            (inset + pad, inset + pad + i as i32 * lh),
            style.clone(),
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Tick labels per axis; plotters places at most this many at steps of 1, 2 or 5 × 10ᵏ.
pub(crate) const TICKS: usize = 10;

/// Tick-label formatting for an axis over `lo..hi`: all labels get the decimals of the tick
/// step plotters will choose, so they read `0.030 0.035 0.040` and `-80 -60`, not `0.03 0.035`
/// or `-80.0`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TickFormat {
    decimals: usize,
}

impl TickFormat {
    pub fn new(lo: f64, hi: f64) -> Self {
        use plotters::coord::ranged1d::Ranged;
        let ticks = plotters::coord::types::RangedCoordf64::from(lo..hi).key_points(TICKS);
        let decimals = match ticks.as_slice() {
            [a, b, ..] if b > a => (-((b - a).log10() + 1e-9).floor()).max(0.0) as usize,
            _ => 3,
        };
        Self {
            decimals: decimals.min(12),
        }
    }

    pub fn format(&self, v: f64) -> String {
        let s = format!("{:.*}", self.decimals, v);
        // A tick at zero can come out as "-0.00" from rounding a tiny negative value.
        if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
            s[1..].to_string()
        } else {
            s
        }
    }

    /// Pixel width of the widest label on `lo..hi`, for sizing the y label area.
    pub fn max_width<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        lo: f64,
        hi: f64,
        size: f64,
    ) -> u32 {
        use plotters::coord::ranged1d::Ranged;
        let style: TextStyle = (FAMILY, size).into_font().into();
        plotters::coord::types::RangedCoordf64::from(lo..hi)
            .key_points(TICKS)
            .into_iter()
            .filter_map(|v| area.estimate_text_size(&self.format(v), &style).ok())
            .map(|(w, _)| w)
            .max()
            .unwrap_or(0)
    }
}

/// `(lo, hi)` of the finite values, or `None` when there are none.
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens `(lo, hi)` by `frac` of its span on each side; a zero span becomes ±5 % of the value
/// (or ±0.5 around zero) so the axis is never empty.
pub(crate) fn pad_range((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= f64::EPSILON * lo.abs().max(hi.abs()) {
        let half = if lo == 0.0 { 0.5 } else { 0.05 * lo.abs() };
        return (lo - half, hi + half);
    }
    (lo - frac * span, hi + frac * span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digit_formatting() {
        assert_eq!(fmt_sig(0.0012345), "0.00123");
        assert_eq!(fmt_sig(0.017), "0.0170");
        assert_eq!(fmt_sig(0.365), "0.365");
        assert_eq!(fmt_sig(-2.5), "-2.50");
        assert_eq!(fmt_sig(300.26), "300");
        assert_eq!(fmt_sig(3.0e-5), "3.00e-5");
        assert_eq!(fmt_sig(f64::NAN), "n/a");
        assert_eq!(fmt_sig(0.0), "0");
    }

    #[test]
    fn agreement_lines_show_units_and_signed_bias() {
        let s = crate::stats::agreement(&[300.0, 301.0, 302.0], &[300.5, 301.0, 302.9]);
        let l = agreement_lines(&s, "Vulkan vs CPU", "K");
        assert_eq!(
            l,
            vec![
                "Vulkan vs CPU (n = 3)".to_string(),
                format!("RMSE = {} K", fmt_sig(s.rmse)),
                "bias = +0.467 K".to_string(),
                format!("R² = {:.4}", s.r2),
            ]
        );
        let zero = crate::stats::agreement(&[1.0, 2.0], &[2.0, 1.0]);
        assert_eq!(agreement_lines(&zero, "b vs a", "K")[2], "bias = 0 K");
        let nan = crate::stats::agreement(&[], &[]);
        let l = agreement_lines(&nan, "b vs a", "");
        assert_eq!(l[1..], ["RMSE = n/a", "bias = n/a", "R² = n/a"]);
    }

    #[test]
    fn grid_and_size_checks() {
        let l = Layout::default();
        assert_eq!(l.grid(6), (2, 3));
        assert_eq!(l.grid(3), (1, 3));
        assert_eq!(l.grid(2), (1, 2));
        assert_eq!(l.grid(4), (2, 3));
        assert_eq!(Layout { columns: 0, ..l }.grid(4), (1, 4));
        assert_eq!(l.image_size(6).unwrap(), (1440, 800));
        let tiny = Layout {
            panel_width_px: 100,
            ..l
        };
        assert!(tiny.image_size(1).is_err());
        let huge = Layout { columns: 0, ..l };
        assert!(huge.image_size(100).is_err());
    }

    #[test]
    fn tick_labels_share_the_step_decimals() {
        let t = TickFormat::new(0.027, 0.063);
        // 0.027..0.063 has steps of 0.005 (8 ticks); 0.027..0.083 steps of 0.01 (6 ticks).
        assert_eq!(TickFormat::new(0.027, 0.083).format(0.03), "0.03");
        assert_eq!(
            (t.format(0.03), t.format(0.035)),
            ("0.030".into(), "0.035".into())
        );
        let t = TickFormat::new(-81.0, 81.0);
        assert_eq!((t.format(-80.0), t.format(0.0)), ("-80".into(), "0".into()));
        let t = TickFormat::new(-0.6, 2.6);
        assert_eq!(t.format(-1e-17), "0.0");
        assert_eq!(t.format(0.5), "0.5");
    }

    #[test]
    fn ranges() {
        assert_eq!(
            finite_range([f64::NAN, 2.0, -1.0, f64::INFINITY]),
            Some((-1.0, 2.0))
        );
        assert_eq!(finite_range([f64::NAN]), None);
        assert_eq!(pad_range((0.0, 10.0), 0.1), (-1.0, 11.0));
        assert_eq!(pad_range((300.0, 300.0), 0.1), (285.0, 315.0));
        assert_eq!(pad_range((0.0, 0.0), 0.1), (-0.5, 0.5));
    }
}
