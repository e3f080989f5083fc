//! Reading an experiment file: [`load`] and [`from_str`] parse it (serde_yaml_ng into the
//! [`crate::schema`] types, with a key-path span index) and hand it to the validator.

use crate::error::{Diagnostic, Diagnostics, Error, Result};
use crate::schema::ExperimentFile;
use crate::span::SpanIndex;
use crate::suggest;
use std::path::Path;

use super::{Experiment, Validator};

/// Parses and validates the experiment file at `path`.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::Invalid`] with every problem found
/// (malformed YAML and type errors stop at the first one; semantic problems are all reported).
pub fn load(path: &Path) -> Result<Experiment> {
    let bytes = sylva_scene::input::read_capped(path, sylva_scene::input::MAX_YAML_BYTES).map_err(
        |source| Error::Io {
            path: path.to_path_buf(),
            source,
        },
    )?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            // Where the first byte that is not UTF-8 sits (1-based line and byte column).
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            return Err(Error::Invalid(Diagnostics(vec![Diagnostic {
                file: path.to_path_buf(),
                line: 1 + good.iter().filter(|&&b| b == b'\n').count(),
                column: 1 + good.len() - line_start,
                path: String::new(),
                message: format!("not UTF-8 text: {}", e.utf8_error()),
            }])));
        }
    };
    from_str(&text, path)
}

/// Parses and validates experiment `text` as if read from `path` (relative paths in it are
/// relative to `path`'s folder).
///
/// # Errors
/// As [`load`], except that the file itself is not read.
pub fn from_str(text: &str, path: &Path) -> Result<Experiment> {
    // A UTF-8 byte-order mark (as some Windows editors write) is not part of the YAML; the
    // hash below still covers the file's bytes.
    let whole = text;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Some((line, column)) = crate::span::too_deep(text, crate::span::MAX_YAML_DEPTH) {
        return Err(Error::Invalid(Diagnostics(vec![Diagnostic {
            file: path.to_path_buf(),
            line,
            column,
            path: String::new(),
            message: format!(
                "the YAML is nested more than {} levels deep (`[`, `{{` or indentation); an \
                 experiment needs a few",
                crate::span::MAX_YAML_DEPTH
            ),
        }])));
    }
    let spans = SpanIndex::new(text);
    let source: ExperimentFile = match serde_yaml_ng::from_str(text) {
        Ok(s) => s,
        Err(e) => {
            return Err(Error::Invalid(Diagnostics(vec![serde_diagnostic(
                &e, path, &spans,
            )])))
        }
    };
    let hash = blake3::hash(whole.as_bytes()).to_hex().to_string();
    Validator {
        file: path,
        dir: path.parent().unwrap_or(Path::new("")),
        spans: &spans,
        diags: Vec::new(),
    }
    .run(source, hash, spans.clone())
}

/// A diagnostic from a serde_yaml_ng error: its location, the key path serde reports, and the
/// message with a suggestion for unknown keys and variants.
fn serde_diagnostic(e: &serde_yaml_ng::Error, file: &Path, spans: &SpanIndex) -> Diagnostic {
    let (line, column) = e.location().map_or((0, 0), |l| (l.line(), l.column()));
    let mut msg = e.to_string();
    if let Some(i) = msg.rfind(" at line ") {
        if e.location().is_some() {
            msg.truncate(i);
        }
    }
    let (path, message) = match msg.split_once(": ") {
        Some((p, m))
            if !p.is_empty()
                && p.chars()
                    .all(|c| c.is_alphanumeric() || "_-.[]".contains(c)) =>
        {
            (p.to_string(), m.to_string())
        }
        _ => (String::new(), msg.clone()),
    };
    // A conversion error about a child key (`@shape: ...`, see `schema::one_of`).
    if let Some(rest) = message.strip_prefix('@') {
        if let Some((child, m)) = rest.split_once(": ") {
            let child_path = if path.is_empty() {
                child.to_string()
            } else {
                format!("{path}.{child}")
            };
            let (line, column) = if spans.contains(&child_path) {
                spans.locate(&child_path)
            } else {
                (line, column)
            };
            return Diagnostic {
                file: file.to_path_buf(),
                line,
                column,
                path: child_path,
                message: m.to_string(),
            };
        }
    }
    Diagnostic {
        file: file.to_path_buf(),
        line,
        column,
        path,
        message: suggest::improve_serde_message(&message),
    }
}
