//! `sylva._sylva`, the native module of the Python package `sylva` (python/sylva): experiments
//! edited by key path and validated as the CLI validates them ([`doc`]), sessions whose render
//! thread keeps the renderer and the scene cache across runs ([`worker`], [`engine`]), and the
//! in-memory results of a run ([`arrays`]).
//!
//! Key design decisions:
//! - **Values cross as plain Python objects and raw bytes.** Dicts, lists, text and numbers
//!   become YAML values in Rust ([`pyvalue`], naming the key path of one it cannot take);
//!   images come back as little-endian `f32` bytes that numpy views without a parser
//!   ([`arrays`]). The module needs no numpy headers and stays one abi3 wheel.
//! - **The render runs on the session's own thread.** The Python thread waits without the GIL
//!   and checks for signals every 50 ms; Ctrl-C sets the cancel flag that renderers check
//!   between tiles (CPU) and launches (Vulkan), and raises KeyboardInterrupt once the render
//!   has stopped.
//! - **No panic crosses into Python.** Every entry point catches panics and raises
//!   `sylva.InternalError`; the render thread makes its engine afresh after one.
#![warn(missing_docs)]

pub mod arrays;
pub mod doc;
pub mod engine;
pub mod pyvalue;
pub mod worker;

use doc::{Doc, Source};
use engine::{Backend, EngineOptions, Outcome, SUMMARY_COLUMNS};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use serde_yaml_ng::Value;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use sylva_exp::tables::Cells;
use sylva_render::View;
use worker::{CallError, Worker};

create_exception!(
    _sylva,
    ValidationError,
    PyValueError,
    "An invalid experiment or edit: the message is the CLI's (file:line:column: key: problem)."
);
create_exception!(
    _sylva,
    SylvaError,
    PyRuntimeError,
    "A run failed: the renderer, a device, or a file."
);
create_exception!(
    _sylva,
    InternalError,
    PyRuntimeError,
    "A bug in Sylva (a Rust panic, caught at the boundary)."
);

/// The Python exception of a Sylva error: [`ValidationError`] for the experiment's problems
/// (with the CLI's message), [`SylvaError`] for the rest.
fn to_py(e: sylva_exp::Error) -> PyErr {
    match e {
        sylva_exp::Error::Invalid(_) | sylva_exp::Error::Generate { .. } => {
            ValidationError::new_err(e.to_string())
        }
        other => SylvaError::new_err(other.to_string()),
    }
}

fn internal(message: &str) -> PyErr {
    InternalError::new_err(format!(
        "internal error: {message}\nthis is a bug in sylva {}; please report it with the \
         experiment file and this message",
        env!("CARGO_PKG_VERSION")
    ))
}

/// Runs `f`, turning a panic into [`InternalError`].
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".into());
            Err(internal(&what))
        }
    }
}

fn from_call<R>(r: Result<R, CallError<sylva_exp::Error>>) -> PyResult<R> {
    match r {
        Ok(v) => Ok(v),
        Err(CallError::Job(e)) => Err(to_py(e)),
        Err(CallError::Panic(m)) => Err(internal(&m)),
        Err(CallError::Interrupted(e)) => Err(e),
    }
}

/// A run's result, its errors placed as the diagnostics of experiment `doc` are
/// ([`Doc::locate`]).
fn from_call_of<R>(r: Result<R, CallError<sylva_exp::Error>>, doc: &Doc) -> PyResult<R> {
    from_call(r.map_err(|e| match e {
        CallError::Job(e) => CallError::Job(doc.locate(e)),
        other => other,
    }))
}

/// Python value `obj` at key path `path` of the experiment `file` as a YAML value; a value
/// that is none raises [`ValidationError`] naming its key path.
fn yaml_value(obj: &Bound<'_, PyAny>, path: &str, file: &std::path::Path) -> PyResult<Value> {
    pyvalue::to_yaml(obj, path).map_err(|e| {
        to_py(sylva_exp::Error::Invalid(sylva_exp::Diagnostics(vec![
            sylva_exp::Diagnostic {
                file: file.to_path_buf(),
                line: 0,
                column: 0,
                path: e.path,
                message: e.message,
            },
        ])))
    })
}

/// A validated experiment (the Python `sylva.Experiment` wraps it).
#[pyclass(module = "sylva._sylva", name = "Experiment")]
#[derive(Clone)]
struct PyExperiment {
    doc: Doc,
}

#[pymethods]
impl PyExperiment {
    /// Reads and validates an experiment file.
    #[staticmethod]
    fn from_yaml(path: PathBuf) -> PyResult<Self> {
        guarded(|| {
            Ok(PyExperiment {
                doc: Doc::load(&path).map_err(to_py)?,
            })
        })
    }

    /// Validates the experiment `d` (a dict of the YAML file's structure) as if read from
    /// `file`; messages name key paths, not lines.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>, file: PathBuf) -> PyResult<Self> {
        guarded(|| {
            let value = yaml_value(d, "", &file)?;
            Ok(PyExperiment {
                doc: Doc::from_dict(value, &file).map_err(to_py)?,
            })
        })
    }

    /// Validates experiment YAML (or JSON) `text` as if read from `file`.
    #[staticmethod]
    fn from_text(text: String, file: PathBuf) -> PyResult<Self> {
        guarded(|| {
            Ok(PyExperiment {
                doc: Doc::from_text(text, &file).map_err(to_py)?,
            })
        })
    }

    /// The value at a key path, as JSON text.
    fn get_json(&self, key: &str) -> PyResult<String> {
        guarded(|| {
            let v = self.doc.get(key).map_err(to_py)?;
            serde_json::to_string(v).map_err(|e| SylvaError::new_err(e.to_string()))
        })
    }

    /// Sets `(key path, value)` pairs and validates the result once; nothing changes on
    /// error.
    fn set(&mut self, edits: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<()> {
        guarded(|| {
            let edits = edits
                .into_iter()
                .map(|(k, v)| Ok((k.clone(), yaml_value(&v, &k, self.doc.file())?)))
                .collect::<PyResult<Vec<_>>>()?;
            self.doc.set(&edits).map_err(to_py)
        })
    }

    /// The whole document as JSON text.
    fn to_json(&self) -> PyResult<String> {
        guarded(|| {
            serde_json::to_string(self.doc.value()).map_err(|e| SylvaError::new_err(e.to_string()))
        })
    }

    /// The experiment as YAML text.
    fn yaml(&self) -> String {
        self.doc.yaml()
    }

    /// The experiment file (relative paths in it are relative to its folder).
    #[getter]
    fn file(&self) -> PathBuf {
        self.doc.file().to_path_buf()
    }

    /// Whether it was given as a dict (its messages name key paths, not lines).
    #[getter]
    fn given_as_dict(&self) -> bool {
        self.doc.source() == Source::Dict
    }

    /// `(given_as_dict, original text, file, edited document as YAML or None)`: what
    /// [`PyExperiment::restore`] makes the same experiment from, its messages at the same
    /// lines or keys (pickling, Dask).
    fn state(&self) -> (bool, String, PathBuf, Option<String>) {
        let (source, original, edited) = self.doc.state();
        (
            source == Source::Dict,
            original.to_string(),
            self.doc.file().to_path_buf(),
            edited,
        )
    }

    /// The experiment of a [`PyExperiment::state`].
    #[staticmethod]
    #[pyo3(signature = (given_as_dict, original, file, edited = None))]
    fn restore(
        given_as_dict: bool,
        original: String,
        file: PathBuf,
        edited: Option<String>,
    ) -> PyResult<Self> {
        guarded(|| {
            let source = if given_as_dict {
                Source::Dict
            } else {
                Source::Text
            };
            Ok(PyExperiment {
                doc: Doc::restore(source, original, &file, edited.as_deref()).map_err(to_py)?,
            })
        })
    }

    /// The experiment's name.
    #[getter]
    fn name(&self) -> String {
        self.doc.exp.name.clone()
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }
}

/// A render thread with its renderer and scene cache, kept across runs.
#[pyclass(module = "sylva._sylva", name = "Session")]
struct PySession {
    worker: Worker,
    options: EngineOptions,
}

/// One sweep point's rows: values and standard errors.
type PointRows = (Vec<f64>, Vec<f64>);

#[pymethods]
impl PySession {
    /// A session on `backend` (`auto`, `vulkan`, `cpu`), Vulkan `device`, CPU `threads`.
    #[new]
    #[pyo3(signature = (backend = "auto", device = None, threads = None))]
    fn new(backend: &str, device: Option<String>, threads: Option<usize>) -> PyResult<Self> {
        guarded(|| {
            let backend = Backend::parse(backend).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "backend `{backend}`: expected `auto`, `vulkan` or `cpu`"
                ))
            })?;
            let options = EngineOptions {
                backend,
                device,
                threads,
            };
            let worker = Worker::start(options.clone())
                .map_err(|e| SylvaError::new_err(format!("cannot start a render thread: {e}")))?;
            Ok(PySession { worker, options })
        })
    }

    /// Runs `exp` with every sensor's `spp`, or `spp` for all.
    #[pyo3(signature = (exp, spp = None))]
    fn run(&self, py: Python<'_>, exp: &PyExperiment, spp: Option<u32>) -> PyResult<PyRunOutput> {
        guarded(|| {
            let doc = &exp.doc;
            let exp = doc.exp.clone();
            let r = self
                .worker
                .call(py, move |engine, cancel| engine.run(&exp, spp, cancel));
            Ok(PyRunOutput {
                outcome: from_call_of(r, doc)?,
            })
        })
    }

    /// Runs the points of a sweep: each point (a list of Python values, one per key) sets the
    /// key paths `keys` to its values in a copy of `exp`. Returns the row keys `(sensor,
    /// label, view_zenith, view_azimuth, band, quantity)` of the first point and each point's
    /// values and standard errors.
    #[pyo3(signature = (exp, keys, points, spp = None))]
    #[allow(clippy::type_complexity)]
    fn run_points(
        &self,
        py: Python<'_>,
        exp: &PyExperiment,
        keys: Vec<String>,
        points: Vec<Vec<Bound<'_, PyAny>>>,
        spp: Option<u32>,
    ) -> PyResult<(
        Vec<(String, String, f64, f64, String, String)>,
        Vec<PointRows>,
    )> {
        guarded(|| {
            // Converted as edits are (NaN reaches the experiment's own check), each value at
            // its parameter's key path.
            let points: Vec<Vec<Value>> = points
                .iter()
                .map(|values| {
                    if values.len() != keys.len() {
                        return Err(PyValueError::new_err(format!(
                            "a point has {} values for {} parameters",
                            values.len(),
                            keys.len()
                        )));
                    }
                    keys.iter()
                        .zip(values)
                        .map(|(k, v)| yaml_value(v, k, exp.doc.file()))
                        .collect()
                })
                .collect::<PyResult<_>>()?;
            let mut doc = exp.doc.clone();
            let r = self.worker.call(py, move |engine, cancel| {
                let mut keys_of_rows = None;
                let mut out = Vec::with_capacity(points.len());
                for values in points {
                    let edits: Vec<(String, Value)> = keys.iter().cloned().zip(values).collect();
                    doc.set(&edits)?;
                    let summary = engine
                        .run_summary(&doc.exp, spp, cancel)
                        .map_err(|e| doc.locate(e))?;
                    let row_keys: Vec<_> = summary
                        .iter()
                        .map(|r| {
                            (
                                r.sensor.clone(),
                                r.label.clone(),
                                r.view_zenith,
                                r.view_azimuth,
                                r.band.clone(),
                                r.quantity.as_str().to_string(),
                            )
                        })
                        .collect();
                    let same = |k: &Vec<(String, String, f64, f64, String, String)>| {
                        k.len() == row_keys.len()
                            && k.iter()
                                .zip(&row_keys)
                                .all(|(a, b)| (&a.0, &a.1, &a.4, &a.5) == (&b.0, &b.1, &b.4, &b.5))
                    };
                    match &keys_of_rows {
                        None => keys_of_rows = Some(row_keys),
                        Some(k) if same(k) => {}
                        Some(_) => {
                            return Err(sylva_exp::Error::Output {
                                path: doc.file().to_path_buf(),
                                message: "sweep points give different summary rows (a sweep \
                                          may not change the sensors, views or bands)"
                                    .into(),
                            })
                        }
                    }
                    out.push((
                        summary.iter().map(|r| r.value).collect(),
                        summary.iter().map(|r| r.stderr).collect(),
                    ));
                }
                Ok((keys_of_rows.unwrap_or_default(), out))
            });
            from_call(r)
        })
    }

    /// `(scene_builds, renders, accel_builds)` of this session so far.
    fn counts(&self, py: Python<'_>) -> PyResult<(usize, usize, usize)> {
        guarded(|| {
            let r = self
                .worker
                .call(py, |engine, _| Ok::<_, sylva_exp::Error>(engine.counts()));
            from_call(r)
        })
    }

    /// The backend asked for.
    #[getter]
    fn backend(&self) -> &'static str {
        self.options.backend.name()
    }
}

/// The in-memory result of a run.
#[pyclass(module = "sylva._sylva", name = "RunOutput")]
struct PyRunOutput {
    outcome: Outcome,
}

#[pymethods]
impl PyRunOutput {
    /// The summary rows as columns: `{column: list}` in `summary.csv`'s column order.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let rows = &self.outcome.result.summary;
            let d = PyDict::new(py);
            for c in SUMMARY_COLUMNS {
                let col = match c {
                    "sensor" => PyList::new(py, rows.iter().map(|r| r.sensor.as_str()))?,
                    "view_zenith" => PyList::new(py, rows.iter().map(|r| r.view_zenith))?,
                    "view_azimuth" => PyList::new(py, rows.iter().map(|r| r.view_azimuth))?,
                    "band" => PyList::new(py, rows.iter().map(|r| r.band.as_str()))?,
                    "quantity" => PyList::new(py, rows.iter().map(|r| r.quantity.as_str()))?,
                    "value" => PyList::new(py, rows.iter().map(|r| r.value))?,
                    "stderr" => PyList::new(py, rows.iter().map(|r| r.stderr))?,
                    other => return Err(internal(&format!("unknown summary column {other}"))),
                };
                d.set_item(c, col)?;
            }
            Ok(d)
        })
    }

    /// Per image sensor, a dict: name, kind, width, height, views (label, zenith, azimuth,
    /// signed_zenith), bands, quantities, wavelength ranges, `variables` (per channel kind:
    /// name, per_band, units, little-endian f32 bytes laid out view × band × row × column, or
    /// view × row × column), `map` (orthographic: x and y edges, z_ref, geotransform), `pose`
    /// (cameras, JSON), `crs`, `origin`.
    fn images<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        guarded(|| {
            let result = &self.outcome.result;
            let list = PyList::empty(py);
            for s in arrays::sensor_images(result) {
                let d = PyDict::new(py);
                d.set_item("name", &s.name)?;
                d.set_item("kind", s.kind)?;
                d.set_item("width", s.width)?;
                d.set_item("height", s.height)?;
                d.set_item("views", views(py, &s.views)?)?;
                d.set_item("bands", &s.bands)?;
                d.set_item("quantities", &s.quantities)?;
                d.set_item("wavelength_um", &s.ranges_um)?;
                let vars = PyList::empty(py);
                for v in &s.variables {
                    let vd = PyDict::new(py);
                    vd.set_item("name", v.name)?;
                    vd.set_item("per_band", v.per_band)?;
                    vd.set_item("units", &v.units)?;
                    vd.set_item("data", PyBytes::new(py, bytemuck::cast_slice(&v.data)))?;
                    vars.append(vd)?;
                }
                d.set_item("variables", vars)?;
                if let Some(m) = &s.map {
                    let md = PyDict::new(py);
                    md.set_item("x", m.x)?;
                    md.set_item("y", m.y)?;
                    md.set_item("z_ref", m.z_ref)?;
                    md.set_item("geotransform", m.geotransform())?;
                    d.set_item("map", md)?;
                }
                if let Some(p) = &s.pose {
                    let text =
                        serde_json::to_string(p).map_err(|e| SylvaError::new_err(e.to_string()))?;
                    d.set_item("pose", text)?;
                }
                set_world_frame(&d, result)?;
                list.append(d)?;
            }
            Ok(list)
        })
    }

    /// Per `brf` sensor, a dict: name, views (label, zenith, azimuth, signed_zenith), bands,
    /// quantities, units, `value` and `stderr` (lists, direction-major), `crs`, `origin`.
    fn brf<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        guarded(|| {
            let result = &self.outcome.result;
            let list = PyList::empty(py);
            for s in arrays::brf_directions(result) {
                let d = PyDict::new(py);
                d.set_item("name", &s.name)?;
                d.set_item("views", views(py, &s.views)?)?;
                d.set_item("bands", &s.bands)?;
                d.set_item("quantities", &s.quantities)?;
                d.set_item("units", &s.units)?;
                d.set_item("value", &s.value)?;
                d.set_item("stderr", &s.stderr)?;
                set_world_frame(&d, result)?;
                list.append(d)?;
            }
            Ok(list)
        })
    }

    /// Every sensor's table as `(sensor, file, columns)`, each column `(name, kind, cells)`
    /// in the CSV file's order; kind `text`, `number`, `optional_number` (None for an empty
    /// cell) or `count`.
    fn tables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        guarded(|| {
            let list = PyList::empty(py);
            for (sensor, file, columns) in arrays::tables(&self.outcome.result) {
                let cols = PyList::empty(py);
                for c in columns {
                    let (kind, cells) = match c.cells {
                        Cells::Text(v) => ("text", PyList::new(py, v)?),
                        Cells::Number(v) => ("number", PyList::new(py, v)?),
                        Cells::OptionalNumber(v) => ("optional_number", PyList::new(py, v)?),
                        Cells::Count(v) => ("count", PyList::new(py, v)?),
                    };
                    cols.append((c.name, kind, cells))?;
                }
                list.append((sensor, file, cols))?;
            }
            Ok(list)
        })
    }

    /// The run's metadata as JSON text.
    fn metadata_json(&self) -> PyResult<String> {
        guarded(|| {
            serde_json::to_string(&self.outcome.metadata)
                .map_err(|e| SylvaError::new_err(e.to_string()))
        })
    }

    /// Writes the files `sylva run` writes into `dir`; returns their paths.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Vec<PathBuf>> {
        guarded(|| py.detach(|| self.outcome.write(&dir)).map_err(to_py))
    }
}

/// A sensor dict's `crs` (text, or None) and `origin` (the scene's local origin in world
/// coordinates), the run's.
fn set_world_frame(d: &Bound<'_, PyDict>, result: &sylva_exp::RunResult) -> PyResult<()> {
    d.set_item("crs", result.crs.as_ref().map(|c| c.to_string()))?;
    d.set_item("origin", result.origin)
}

/// The views as `(label, zenith, azimuth, signed_zenith)` tuples.
fn views<'py>(py: Python<'py>, views: &[View]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for v in views {
        list.append((&v.label, v.zenith_deg, v.azimuth_deg, v.signed_zenith_deg))?;
    }
    Ok(list)
}

/// Writes `data` to `path` atomically (a temporary file beside it, then a rename), as every
/// Sylva output is written.
#[pyfunction]
fn write_atomic(py: Python<'_>, path: PathBuf, data: Vec<u8>) -> PyResult<()> {
    guarded(|| {
        py.detach(|| sylva_exp::write_atomic(&path, &data))
            .map_err(to_py)
    })
}

/// Panics (tests check that no panic crosses into Python).
#[pyfunction]
fn _panic_for_tests() -> PyResult<()> {
    guarded(|| panic!("a panic on purpose"))
}

/// The native module.
#[pymodule]
fn _sylva(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyExperiment>()?;
    m.add_class::<PySession>()?;
    m.add_class::<PyRunOutput>()?;
    m.add_function(wrap_pyfunction!(write_atomic, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add("ValidationError", m.py().get_type::<ValidationError>())?;
    m.add("SylvaError", m.py().get_type::<SylvaError>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add("SUMMARY_COLUMNS", SUMMARY_COLUMNS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
