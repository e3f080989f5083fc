//! The Sylva paper's figures and table, drawn from plain data: series of numbers and labels in,
//! PNG and SVG files (and Markdown and CSV strings) out.
//!
//! Key design decision: this crate knows no scene, renderer or experiment file. Its inputs are
//! plain structs ([`PpPanel`], [`ScatterPanel`], [`RunTimeRow`]) that the experiment layer fills
//! from its outputs, so the figures can be tested on hand-made numbers and reused for any pair of
//! backends. Each figure is drawn by one routine run on both plotters backends (bitmap → PNG via
//! the `png` crate, SVG), so the two files cannot drift apart. Text uses DejaVu Sans embedded
//! with `include_bytes!` through plotters' `ab_glyph` backend, so figures render identically on
//! machines without system fonts (CI); the SVG names the family `sans-serif`. Output files are
//! written atomically (temporary file + rename).
//!
//! # The figures
//! - **Figure 4** ([`principal_plane_figure`]): the forest385 scene in the solar principal plane.
//!   One panel each for red BRF, NIR BRF and TIR brightness-temperature anisotropy
//!   (BT − BT at nadir, K), x = signed view zenith −75…75° (the caller's sign convention), one
//!   line with markers and ±1 stderr bars per backend (CPU first as the reference, then Vulkan),
//!   and in each panel the RMSE, bias and R² of Vulkan against CPU over the shared angles
//!   ([`series_agreement`]).
//! - **Figure 5** ([`scatter_figure`]): per-pixel scatter of the Vulkan image (y) against the
//!   CPU image (x) of forest385 at nadir, for red BRF, NIR BRF and BT, at 0.2 m (top row) and
//!   1.0 m (bottom row), with the 1:1 line and the RMSE, bias and R² of all pixels (the paper
//!   reports RMSE < 0.004, 0.017 and 0.365 K). At most [`Layout::max_points`] points per panel
//!   are drawn, a fixed-seed random subset.
//! - **Figure 6** ([`principal_plane_figure`] again): the oasis scene at view azimuth 120°,
//!   view zenith 0…50°, red and NIR BRF and BT anisotropy, simulated only (the measured series
//!   is not public); with a single series a panel shows no agreement text.
//! - **Table 1** ([`table`]): run time per scene, backend, device and spp, split into
//!   generation, acceleration-structure build, render and write, as Markdown and CSV.
//!
//! The statistics ([`stats::agreement`]) define R² as the squared Pearson correlation.
//!
//! Deliberately absent: reading experiment outputs (EXR, `summary.csv`, `run.json`), choosing
//! which data make a figure, and any CLI; those belong to the binary (`sylva figures`, module
//! `figures_cmd` of the `sylva` crate).
#![warn(missing_docs)]

mod error;
mod font;
mod io;
mod plot;
pub mod principal_plane;
pub mod scatter;
pub mod stats;
pub mod table;

pub use error::{Error, Result};
pub use io::write_atomic;
pub use plot::Layout;
pub use principal_plane::{
    principal_plane_figure, principal_plane_figure_with, series_agreement, PpPanel, Series,
    VIEW_ZENITH_LABEL,
};
pub use scatter::{scatter_figure, scatter_figure_with, ScatterPanel, SUBSAMPLE_SEED};
pub use stats::{agreement, Agreement};
pub use table::{
    runtime_csv, runtime_markdown, write_runtime_csv, write_runtime_markdown, RunTimeRow,
};
