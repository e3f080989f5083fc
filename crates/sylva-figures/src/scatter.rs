//! Figure 5: per-pixel scatter of one backend against the other, one panel per band and
//! resolution, with the 1:1 line and the agreement of all pixels.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::font::FAMILY;
use crate::plot::{
    agreement_lines, draw_text_box, finite_range, pad_range, render, Figure, Fonts, Layout,
    TickFormat, PALETTE, TICKS,
};
use crate::stats::agreement;

/// The fixed seed of the point subsample, so a figure is the same file on every run.
pub const SUBSAMPLE_SEED: u64 = 0x5157_4c56_4146_4947;

/// One scatter panel: the same pixels from a reference (x) and a test (y) image.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScatterPanel {
    /// Panel title, e.g. `Red BRF, 0.2 m`.
    pub title: String,
    /// x-axis label, e.g. `CPU BRF`.
    pub x_label: String,
    /// y-axis label, e.g. `Vulkan BRF`.
    pub y_label: String,
    /// Unit appended to RMSE and bias in the annotation (`""` for BRF, `K` for BT).
    pub unit: String,
    /// Legend names of the test and reference for the annotation header (`Vulkan vs CPU`);
    /// empty names give the header `test vs reference`.
    pub names: (String, String),
    /// Reference values per pixel (x axis), e.g. the CPU image in row-major order.
    pub reference: Vec<f64>,
    /// Test values of the same pixels (y axis), e.g. the Vulkan image.
    pub test: Vec<f64>,
}

/// Draws a scatter figure (Figure 5) with the [default layout](Layout::default) into
/// `out_stem.png` and `out_stem.svg`.
///
/// See [`scatter_figure_with`].
///
/// # Errors
/// As [`scatter_figure_with`].
pub fn scatter_figure(panels: &[ScatterPanel], out_stem: &Path) -> Result<Vec<PathBuf>> {
    scatter_figure_with(panels, out_stem, &Layout::default())
}

/// Draws a scatter figure with `layout` into `out_stem.png` and `out_stem.svg` (written
/// atomically, parents created) and returns the two paths, PNG first.
///
/// Each panel plots `test` against `reference` on equal x and y ranges, with the 1:1 line and
/// the RMSE, bias and R² of *all* finite pairs in the upper left. Only
/// [`Layout::max_points`] pairs are drawn: a uniform random subset chosen with
/// [`SUBSAMPLE_SEED`] (so the files are reproducible) and drawn in pixel order. Panels fill
/// rows of [`Layout::columns`]; for Figure 5 pass red, NIR and BT at 0.2 m, then at 1.0 m.
///
/// # Errors
/// [`Error::Input`] when there are no panels, or a panel's `reference` and `test` differ in
/// length or share no finite pair, or the layout is bad; [`Error::Plot`], [`Error::Png`] or
/// [`Error::Io`] when drawing or writing fails.
pub fn scatter_figure_with(
    panels: &[ScatterPanel],
    out_stem: &Path,
    layout: &Layout,
) -> Result<Vec<PathBuf>> {
    if panels.is_empty() {
        return Err(Error::Input {
            what: "scatter figure".into(),
            message: "no panels".into(),
        });
    }
    let mut prepared = Vec::with_capacity(panels.len());
    for (i, p) in panels.iter().enumerate() {
        let what = || format!("panel {} \"{}\"", i + 1, p.title);
        if p.reference.len() != p.test.len() {
            return Err(Error::Input {
                what: what(),
                message: format!(
                    "reference has {} values but test has {}",
                    p.reference.len(),
                    p.test.len()
                ),
            });
        }
        let valid: Vec<usize> = (0..p.reference.len())
            .filter(|&j| p.reference[j].is_finite() && p.test[j].is_finite())
            .collect();
        if valid.is_empty() {
            return Err(Error::Input {
                what: what(),
                message: "no pixel with finite reference and test values".into(),
            });
        }
        let drawn = subsample(valid.len(), layout.max_points, SUBSAMPLE_SEED)
            .into_iter()
            .map(|k| valid[k])
            .collect();
        prepared.push(Prepared { panel: p, drawn });
    }
    let size = layout.image_size(panels.len())?;
    render(
        &ScatterFigure {
            panels: prepared,
            layout: *layout,
        },
        size,
        out_stem,
    )
}

/// `min(k, n)` distinct indices below `n`, a uniform random subset for the seed, ascending.
pub(crate) fn subsample(n: usize, k: usize, seed: u64) -> Vec<usize> {
    if k >= n {
        return (0..n).collect();
    }
    // Partial Fisher–Yates: the first k slots end up a uniform k-subset.
    let mut idx: Vec<usize> = (0..n).collect();
    let mut state = seed;
    for i in 0..k {
        let r = splitmix64(&mut state);
        let j = i + ((r as u128 * (n - i) as u128) >> 64) as usize;
        idx.swap(i, j);
    }
    idx.truncate(k);
    idx.sort_unstable();
    idx
}

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

struct Prepared<'a> {
    panel: &'a ScatterPanel,
    /// Indices of the pixels to draw.
    drawn: Vec<usize>,
}

struct ScatterFigure<'a> {
    panels: Vec<Prepared<'a>>,
    layout: Layout,
}

impl Figure for ScatterFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let areas = root.split_evenly(self.layout.grid(self.panels.len()));
        for (area, p) in areas.iter().zip(&self.panels) {
            draw_panel(area, p, &self.layout)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Prepared<'_>,
    layout: &Layout,
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let fonts = Fonts::new(layout);
    let panel = p.panel;
    let stats = agreement(&panel.reference, &panel.test);

    // One range for both axes, so the 1:1 line is the diagonal.
    let finite = |v: &[f64]| finite_range(v.iter().copied());
    let (ra, rb) = (
        finite(&panel.reference).ok_or("no finite value")?,
        finite(&panel.test).ok_or("no finite value")?,
    );
    let (lo, hi) = pad_range((ra.0.min(rb.0), ra.1.max(rb.1)), 0.04);

    let f = TickFormat::new(lo, hi);
    let y_area = f.max_width(area, lo, hi, fonts.tick) as i32 + (fonts.axis * 1.6) as i32 + 8;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FAMILY, fonts.title))
        .margin(8)
        .x_label_area_size((fonts.tick * 2.0 + fonts.axis * 1.6) as i32)
        .y_label_area_size(y_area)
        .build_cartesian_2d(lo..hi, lo..hi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_label_formatter(&|v| f.format(*v))
        .y_label_formatter(&|v| f.format(*v))
        .label_style((FAMILY, fonts.tick))
        .axis_desc_style((FAMILY, fonts.axis))
        .light_line_style(BLACK.mix(0.05))
        .bold_line_style(BLACK.mix(0.15))
        .draw()
        .map_err(e)?;

    // Translucent points show density where they pile up.
    let alpha = if p.drawn.len() > 2000 { 0.25 } else { 0.6 };
    let style = PALETTE[0].mix(alpha).filled();
    chart
        .draw_series(
            p.drawn
                .iter()
                .map(|&j| Circle::new((panel.reference[j], panel.test[j]), 1, style)),
        )
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            [(lo, lo), (hi, hi)],
            BLACK.mix(0.7).stroke_width(1),
        ))
        .map_err(e)?;

    let (test_name, ref_name) = &panel.names;
    let header = format!(
        "{} vs {}",
        if test_name.is_empty() {
            "test"
        } else {
            test_name
        },
        if ref_name.is_empty() {
            "reference"
        } else {
            ref_name
        }
    );
    let mut lines = agreement_lines(&stats, &header, &panel.unit);
    if p.drawn.len() < stats.n {
        lines.push(format!("{} of {} points drawn", p.drawn.len(), stats.n));
    }
    draw_text_box(&chart.plotting_area().strip_coord_spec(), &lines, &fonts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsample_is_a_reproducible_uniform_subset() {
        let a = subsample(1000, 100, 7);
        assert_eq!(a, subsample(1000, 100, 7));
        assert_ne!(a, subsample(1000, 100, 8));
        assert_eq!(a.len(), 100);
        assert!(a.windows(2).all(|w| w[0] < w[1]) && *a.last().unwrap() < 1000);
        assert_eq!(subsample(5, 10, 7), vec![0, 1, 2, 3, 4]);
        // Uniformity: over many seeds each index is drawn with probability k/n = 0.1;
        // 2000 draws per index give mean 200 with sd sqrt(2000·0.1·0.9) ≈ 13.4, so every
        // count of the 50 indices lies in 200 ± 4.5 sd (a false failure chance below 1e-4).
        let mut counts = [0u32; 50];
        for seed in 0..2000 {
            for i in subsample(50, 5, seed) {
                counts[i] += 1;
            }
        }
        for (i, &c) in counts.iter().enumerate() {
            assert!((140..=260).contains(&c), "index {i} drawn {c} times");
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("s");
        let mut p = ScatterPanel {
            title: "BT, 1.0 m".into(),
            reference: vec![1.0, 2.0],
            test: vec![1.0],
            ..Default::default()
        };
        let err = scatter_figure(&[p.clone()], &stem).unwrap_err();
        assert_eq!(
            err.to_string(),
            "panel 1 \"BT, 1.0 m\": reference has 2 values but test has 1"
        );
        p.test = vec![f64::NAN, 1.0];
        p.reference = vec![1.0, f64::NAN];
        assert!(scatter_figure(&[p], &stem).is_err());
        assert!(scatter_figure(&[], &stem).is_err());
    }
}
