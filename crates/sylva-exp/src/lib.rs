//! Sylva experiments: the YAML experiment file (schema, validation with file/line/column/key
//! path for every problem), the scene it describes, the render spec, and the output files.
//!
//! Key design decision: parsing is two-layered. serde_yaml_ng deserialises the file into the
//! typed [`schema`] structs (unknown keys are errors with the closest known key suggested; syntax
//! and type errors carry their line and column), and a yaml-rust2 event pass builds a key-path →
//! position index ([`span::SpanIndex`]) so that the semantic checks done afterwards (ρ + τ > 1,
//! unknown materials, zero spp, NaN, missing files, ...) report every problem at once, each with
//! its file, line, column and key path. The validated [`Experiment`] then builds the scene with
//! `sylva-gen` and the [`sylva_render::RenderSpec`]; the renderer itself is passed in by the
//! caller ([`run::run`]), so this crate chooses no backend and knows neither clap nor anyhow.
//! Every output file is written atomically ([`atomic::write_atomic`]).
#![warn(missing_docs)]

pub mod atomic;
mod deflate;
mod epsg_codes;
mod error;
pub mod experiment;
pub mod exr_file;
pub mod georef;
pub mod geotiff;
pub mod limits;
pub mod metadata;
pub mod output;
mod provenance;
pub mod quicklook;
pub mod results;
pub mod run;
pub mod schema;
pub mod span;
pub mod spectral;
pub mod suggest;
pub mod summary;
pub mod tables;

pub use atomic::lock_output;
pub use atomic::write_atomic;
pub use error::{Diagnostic, Diagnostics, Error, Result};
pub use experiment::{
    from_str, load, Experiment, Geometry, ModelFormat, ModelGeometry, Object, ObjectReport,
    Placement, SceneCache, SceneReport, TreeList, Variants,
};
pub use exr_file::ExrCompression;
pub use limits::{Limits, LimitsDef};
pub use metadata::{Concurrent, RunInfo, RunMetadata};
pub use output::{write_outputs, write_outputs_to, OutputReport};
pub use results::{
    BandResult, Channel, ChannelKind, RunResult, SensorResult, SensorTable, ViewResult,
};
pub use run::{
    execute, output_dir, render_scene, render_scene_into, run, ExecuteOptions, RunOptions,
    RunReport,
};
pub use summary::{
    anisotropy_rows, band_mean_value, summary_rows, Quantity, SummaryRow, SUMMARY_COLUMNS,
};
