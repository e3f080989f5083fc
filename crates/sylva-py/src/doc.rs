//! An experiment as Python edits it: the YAML document, edited by sweep key paths
//! ([`sylva_sweep::KeyPath`]) and validated again after every edit with
//! [`sylva_exp::from_str`], exactly as a sweep point is; diagnostics are moved back to the
//! lines and columns of the file the experiment was read from ([`relocate`]), so that an
//! edit's message is the one `sylva validate` prints for the file with the value written in.

use serde_yaml_ng::Value;
use std::path::{Path, PathBuf};
use sylva_exp::span::SpanIndex;
use sylva_exp::{Diagnostic, Diagnostics, Experiment};
use sylva_sweep::KeyPath;

/// A validated experiment and the document it came from.
#[derive(Clone, Debug)]
pub struct Doc {
    file: PathBuf,
    doc: Value,
    /// Key positions in the text the experiment was read from.
    spans: SpanIndex,
    /// The text the experiment was read from.
    original: String,
    /// Whether the document was edited since.
    edited: bool,
    /// The validated experiment of `doc`.
    pub exp: Experiment,
}

/// An error of reading or editing an experiment, as the CLI prints it.
pub type Error = sylva_exp::Error;

fn whole_file(file: &Path, message: String) -> Error {
    Error::Invalid(Diagnostics(vec![Diagnostic {
        file: file.to_path_buf(),
        line: 0,
        column: 0,
        path: String::new(),
        message,
    }]))
}

impl Doc {
    /// Reads and validates the experiment file at `path`.
    ///
    /// # Errors
    /// As [`sylva_exp::load`].
    pub fn load(path: &Path) -> Result<Doc, Error> {
        // The CLI's reading (a file that is not UTF-8 gets its line), then the text again.
        sylva_exp::load(path)?;
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Doc::from_text(text, path)
    }

    /// Validates experiment `text` as if read from `file` (relative paths in it are relative to
    /// `file`'s folder).
    ///
    /// # Errors
    /// As [`sylva_exp::from_str`].
    pub fn from_text(text: String, file: &Path) -> Result<Doc, Error> {
        let exp = sylva_exp::from_str(&text, file)?;
        let doc: Value = serde_yaml_ng::from_str(&text)
            .map_err(|e| whole_file(file, format!("not a YAML mapping: {e}")))?;
        Ok(Doc {
            file: file.to_path_buf(),
            doc,
            spans: SpanIndex::new(&text),
            original: text,
            edited: false,
            exp,
        })
    }

    /// The file the experiment was read from (or stands for).
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The experiment as YAML text: the file's text until the first edit, then the edited
    /// document (comments dropped).
    pub fn yaml(&self) -> String {
        if self.edited {
            serde_yaml_ng::to_string(&self.doc).expect("a YAML value serialises")
        } else {
            self.original.clone()
        }
    }

    /// The document.
    pub fn value(&self) -> &Value {
        &self.doc
    }

    fn path(&self, key: &str) -> Result<KeyPath, Error> {
        KeyPath::parse(key).map_err(|m| whole_file(&self.file, m))
    }

    /// The value at key path `key`.
    ///
    /// # Errors
    /// The key path's message when it is malformed or the document lacks it.
    pub fn get(&self, key: &str) -> Result<&Value, Error> {
        let p = self.path(key)?;
        p.get(&self.doc).map_err(|m| whole_file(&self.file, m))
    }

    /// Sets every `(key, value)` of `edits` and validates the result once; on any error nothing
    /// changes.
    ///
    /// # Errors
    /// The key path's message for a malformed or missing key; the experiment's diagnostics
    /// (at the file's lines) when the edited experiment is invalid.
    pub fn set(&mut self, edits: &[(String, Value)]) -> Result<(), Error> {
        let mut doc = self.doc.clone();
        for (key, value) in edits {
            let p = self.path(key)?;
            *p.get_mut(&mut doc).map_err(|m| whole_file(&self.file, m))? = value.clone();
        }
        let text = serde_yaml_ng::to_string(&doc).expect("a YAML value serialises");
        let exp = sylva_exp::from_str(&text, &self.file)
            .map_err(|e| relocate(e, &text, &self.original, &self.spans))?;
        self.doc = doc;
        self.exp = exp;
        self.edited = true;
        Ok(())
    }
}

/// The column (1-based) of the value of the key at `(line, column)` of `text`: after the key,
/// the `:` and any spaces. `None` when the line does not read `key: value` there.
fn value_column(text: &str, (line, column): (usize, usize)) -> Option<usize> {
    let l = text.split('\n').nth(line.checked_sub(1)?)?;
    let from = l.char_indices().nth(column.checked_sub(1)?)?.0;
    let rest = &l[from..];
    let colon = rest.find(':')?;
    let after = &rest[colon + 1..];
    let value = after.len() - after.trim_start_matches([' ', '\t']).len();
    Some(column + rest[..colon + 1 + value].chars().count())
}

/// Moves the diagnostics of `e`, found in the generated text `generated`, to the file's
/// `original` text (key positions `spans`): a diagnostic at a key goes to that key's line and
/// column in the file; one at the key's value (a type error) to the value's.
fn relocate(e: Error, generated: &str, original: &str, spans: &SpanIndex) -> Error {
    let gen_spans = SpanIndex::new(generated);
    let fix = |mut d: Diagnostic| {
        if d.path.is_empty() || d.line == 0 {
            return d;
        }
        let key_gen = gen_spans.locate(&d.path);
        let key = spans.locate(&d.path);
        let at_value = d.line == key_gen.0
            && d.column != key_gen.1
            && value_column(generated, key_gen) == Some(d.column);
        (d.line, d.column) = match (at_value, value_column(original, key)) {
            (true, Some(c)) => (key.0, c),
            _ => key,
        };
        d
    };
    match e {
        Error::Invalid(Diagnostics(v)) => {
            Error::Invalid(Diagnostics(v.into_iter().map(fix).collect()))
        }
        Error::Generate { object, diagnostic } => Error::Generate {
            object,
            diagnostic: fix(diagnostic),
        },
        other => other,
    }
}
