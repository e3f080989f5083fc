//! Figures 4 and 6: a quantity against signed view zenith, one panel per quantity, one line per
//! backend, with the agreement of the second series against the first printed in each panel.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::font::FAMILY;
use crate::plot::{
    agreement_lines, draw_text_box, finite_range, pad_range, render, Figure, Fonts, Layout,
    TickFormat, PALETTE, TICKS,
};
use crate::stats::{agreement, Agreement};

/// The usual x-axis label of a principal-plane panel.
pub const VIEW_ZENITH_LABEL: &str = "Signed view zenith (°)";

/// One line of a panel: values of one backend (or of a measurement) at a set of view angles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend entry, e.g. `Vulkan` or `CPU`.
    pub label: String,
    /// Signed view zenith in degrees (negative on the side away from the sun, by the caller's
    /// convention; the figure only plots it).
    pub x: Vec<f64>,
    /// The quantity at each `x` (BRF, or BT in K, or BT anisotropy in K). NaN leaves a gap.
    pub y: Vec<f64>,
    /// Optional standard error of each `y`, drawn as ±1 stderr bars; NaN or ≤ 0 draws none.
    pub stderr: Option<Vec<f64>>,
}

/// One panel of a principal-plane figure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PpPanel {
    /// Panel title, e.g. `Red BRF`.
    pub title: String,
    /// x-axis label, usually [`VIEW_ZENITH_LABEL`].
    pub x_label: String,
    /// y-axis label, e.g. `BRF` or `BT − BT(nadir) (K)`.
    pub y_label: String,
    /// Unit appended to RMSE and bias in the annotation (`""` for BRF, `K` for temperatures).
    pub unit: String,
    /// The lines; the first is the reference, and when there are two or more the panel prints
    /// the agreement of the second against the first ([`series_agreement`]).
    pub series: Vec<Series>,
}

/// The agreement of `test` against `reference`, pairing points with the same view zenith
/// (equal within 1e-6 degrees); points of `test` without a partner are left out, as are pairs
/// with a NaN.
pub fn series_agreement(reference: &Series, test: &Series) -> Agreement {
    let mut a = Vec::with_capacity(test.x.len());
    let mut b = Vec::with_capacity(test.x.len());
    for (&xt, &yt) in test.x.iter().zip(&test.y) {
        let partner = reference
            .x
            .iter()
            .zip(&reference.y)
            .find(|(&xr, _)| (xr - xt).abs() <= 1e-6);
        if let Some((_, &yr)) = partner {
            a.push(yr);
            b.push(yt);
        }
    }
    agreement(&a, &b)
}

/// Draws a principal-plane figure (Figure 4 or 6) with the [default layout](Layout::default)
/// into `out_stem.png` and `out_stem.svg`.
///
/// See [`principal_plane_figure_with`].
///
/// # Errors
/// As [`principal_plane_figure_with`].
pub fn principal_plane_figure(panels: &[PpPanel], out_stem: &Path) -> Result<Vec<PathBuf>> {
    principal_plane_figure_with(panels, out_stem, &Layout::default())
}

/// Draws a principal-plane figure with `layout` into `out_stem.png` and `out_stem.svg` (the
/// suffixes are appended to the stem; parent directories are created; each file is written to a
/// temporary file and renamed into place) and returns the two paths, PNG first.
///
/// Each panel shows every series as a line with markers (circles, triangles, alternating) and
/// optional ±1 stderr bars, a legend in the upper right, and in the upper left the RMSE, bias and
/// R² of series 2 against series 1 over the view zeniths they share. The y range is stretched
/// upwards so that legend and annotation sit above the data.
///
/// # Errors
/// [`Error::Input`] when there are no panels, a panel has no series or no finite point, or a
/// series' `y` or `stderr` length differs from its `x`; [`Error::Input`] for a bad layout;
/// [`Error::Plot`], [`Error::Png`] or [`Error::Io`] when drawing or writing fails.
pub fn principal_plane_figure_with(
    panels: &[PpPanel],
    out_stem: &Path,
    layout: &Layout,
) -> Result<Vec<PathBuf>> {
    if panels.is_empty() {
        return Err(Error::Input {
            what: "principal-plane figure".into(),
            message: "no panels".into(),
        });
    }
    for (i, p) in panels.iter().enumerate() {
        validate(i, p)?;
    }
    let size = layout.image_size(panels.len())?;
    render(
        &PpFigure {
            panels,
            layout: *layout,
        },
        size,
        out_stem,
    )
}

fn validate(i: usize, p: &PpPanel) -> Result<()> {
    let what = |s: Option<&Series>| match s {
        None => format!("panel {} \"{}\"", i + 1, p.title),
        Some(s) => format!("panel {} \"{}\", series \"{}\"", i + 1, p.title, s.label),
    };
    if p.series.is_empty() {
        return Err(Error::Input {
            what: what(None),
            message: "no series".into(),
        });
    }
    for s in &p.series {
        if s.y.len() != s.x.len() {
            return Err(Error::Input {
                what: what(Some(s)),
                message: format!("x has {} values but y has {}", s.x.len(), s.y.len()),
            });
        }
        if let Some(e) = &s.stderr {
            if e.len() != s.x.len() {
                return Err(Error::Input {
                    what: what(Some(s)),
                    message: format!("x has {} values but stderr has {}", s.x.len(), e.len()),
                });
            }
        }
    }
    if p.series.iter().all(|s| finite_points(s).next().is_none()) {
        return Err(Error::Input {
            what: what(None),
            message: "no point with finite x and y".into(),
        });
    }
    Ok(())
}

fn finite_points(s: &Series) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
    s.x.iter()
        .zip(&s.y)
        .enumerate()
        .map(|(i, (&x, &y))| (i, x, y))
        .filter(|(_, x, y)| x.is_finite() && y.is_finite())
}

/// Runs of consecutive finite points, so a NaN breaks the line instead of being bridged.
fn runs(s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut last = None;
    for (i, x, y) in finite_points(s) {
        match (out.last_mut(), last) {
            (Some(run), Some(j)) if j + 1 == i => run.push((x, y)),
            _ => out.push(vec![(x, y)]),
        }
        last = Some(i);
    }
    out
}

fn stderr_at(s: &Series, i: usize) -> Option<f64> {
    s.stderr
        .as_ref()
        .map(|e| e[i])
        .filter(|e| e.is_finite() && *e > 0.0)
}

struct PpFigure<'a> {
    panels: &'a [PpPanel],
    layout: Layout,
}

impl Figure for PpFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let areas = root.split_evenly(self.layout.grid(self.panels.len()));
        for (area, panel) in areas.iter().zip(self.panels) {
            draw_panel(area, panel, &self.layout)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &PpPanel,
    layout: &Layout,
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let fonts = Fonts::new(layout);

    let x_range = finite_range(
        panel
            .series
            .iter()
            .flat_map(|s| finite_points(s).map(|(_, x, _)| x)),
    )
    .ok_or("no finite point")?;
    let y_range = finite_range(panel.series.iter().flat_map(|s| {
        finite_points(s).flat_map(move |(i, _, y)| {
            let se = stderr_at(s, i).unwrap_or(0.0);
            [y - se, y + se]
        })
    }))
    .ok_or("no finite point")?;
    let (x0, x1) = pad_range(x_range, 0.04);
    let (y0, mut y1) = pad_range(y_range, 0.06);

    // Reserve the top of the plot for the legend and the agreement box.
    let compare = panel.series.len() >= 2;
    let caption_px = (fonts.title * 1.4) as i32;
    let margin = 8;
    let x_area = (fonts.tick * 2.0 + fonts.axis * 1.6) as i32;
    let plot_h = area.dim_in_pixel().1 as i32 - caption_px - x_area - 2 * margin;
    let lines = if compare { 4 } else { 0 }.max(panel.series.len()) as i32;
    let reserve = lines * fonts.line_px() + 20;
    let frac = (reserve as f64 / plot_h.max(1) as f64).min(0.6);
    y1 = y0 + (y1 - y0) / (1.0 - frac);
    let (fx, fy) = (TickFormat::new(x0, x1), TickFormat::new(y0, y1));
    let y_area = fy.max_width(area, y0, y1, fonts.tick) as i32 + (fonts.axis * 1.6) as i32 + 8;

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FAMILY, fonts.title))
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_label_formatter(&|v| fx.format(*v))
        .y_label_formatter(&|v| fy.format(*v))
        .label_style((FAMILY, fonts.tick))
        .axis_desc_style((FAMILY, fonts.axis))
        .light_line_style(BLACK.mix(0.05))
        .bold_line_style(BLACK.mix(0.15))
        .draw()
        .map_err(e)?;

    for (k, s) in panel.series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let line = color.stroke_width(2);
        for run in runs(s) {
            chart.draw_series(LineSeries::new(run, line)).map_err(e)?;
        }
        let bars = finite_points(s).filter_map(|(i, x, y)| {
            stderr_at(s, i).map(|se| ErrorBar::new_vertical(x, y - se, y, y + se, color, 6))
        });
        chart.draw_series(bars).map_err(e)?;
        let pts: Vec<(f64, f64)> = finite_points(s).map(|(_, x, y)| (x, y)).collect();
        let r = (fonts.tick / 4.0).max(2.0) as u32;
        let label = s.label.as_str();
        let path = move || PathElement::new(vec![(0, 0), (20, 0)], color.stroke_width(2));
        if k % 2 == 0 {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, r, color.filled())))
                .map_err(e)?
                .label(label)
                .legend(move |c| {
                    EmptyElement::at(c) + path() + Circle::new((10, 0), r, color.filled())
                });
        } else {
            chart
                .draw_series(
                    pts.iter()
                        .map(|&p| TriangleMarker::new(p, r + 1, color.filled())),
                )
                .map_err(e)?
                .label(label)
                .legend(move |c| {
                    EmptyElement::at(c)
                        + path()
                        + TriangleMarker::new((10, 0), r + 1, color.filled())
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, fonts.tick))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(e)?;

    if compare {
        let (a, b) = (&panel.series[0], &panel.series[1]);
        let stats = series_agreement(a, b);
        let header = format!("{} vs {}", b.label, a.label);
        let lines = agreement_lines(&stats, &header, &panel.unit);
        draw_text_box(&chart.plotting_area().strip_coord_spec(), &lines, &fonts)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(label: &str, x: &[f64], y: &[f64]) -> Series {
        Series {
            label: label.into(),
            x: x.to_vec(),
            y: y.to_vec(),
            stderr: None,
        }
    }

    #[test]
    fn agreement_pairs_by_view_zenith() {
        // The test series has its points in another order, one angle the reference lacks,
        // and a NaN; only the three shared finite angles count.
        let cpu = series("CPU", &[-10.0, 0.0, 10.0, 20.0], &[1.0, 2.0, 3.0, 4.0]);
        let vk = series(
            "Vulkan",
            &[20.0, 10.0, 0.0, -10.0, 30.0],
            &[f64::NAN, 2.5, 2.0, 1.5, 9.0],
        );
        let s = series_agreement(&cpu, &vk);
        assert_eq!(s, agreement(&[3.0, 2.0, 1.0], &[2.5, 2.0, 1.5]));
        assert_eq!(s.n, 3);
    }

    #[test]
    fn nan_breaks_the_line() {
        let s = series(
            "a",
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            &[1.0, 1.0, f64::NAN, 1.0, 1.0],
        );
        assert_eq!(
            runs(&s),
            vec![vec![(0.0, 1.0), (1.0, 1.0)], vec![(3.0, 1.0), (4.0, 1.0)]]
        );
    }

    #[test]
    fn bad_input_names_panel_and_series() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("f");
        let mut p = PpPanel {
            title: "NIR BRF".into(),
            series: vec![series("CPU", &[0.0, 1.0], &[0.3])],
            ..Default::default()
        };
        let err = principal_plane_figure(&[p.clone()], &stem).unwrap_err();
        assert_eq!(
            err.to_string(),
            "panel 1 \"NIR BRF\", series \"CPU\": x has 2 values but y has 1"
        );
        p.series = vec![series("CPU", &[0.0], &[f64::NAN])];
        let err = principal_plane_figure(&[p.clone()], &stem).unwrap_err();
        assert_eq!(
            err.to_string(),
            "panel 1 \"NIR BRF\": no point with finite x and y"
        );
        p.series[0].y = vec![0.3];
        p.series[0].stderr = Some(vec![]);
        assert!(principal_plane_figure(&[p], &stem).is_err());
        assert!(principal_plane_figure(&[], &stem).is_err());
        assert!(!stem.with_extension("png").exists());
    }
}
