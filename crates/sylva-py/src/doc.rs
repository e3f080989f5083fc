//! An experiment as Python edits it: the YAML document, edited by sweep key paths
//! ([`sylva_sweep::KeyPath`]) and validated again after every edit with
//! [`sylva_exp::from_str`], exactly as a sweep point is. Diagnostics are placed where the
//! caller can find them ([`Doc::locate`]): for an experiment read from a file, at the lines and
//! columns of that file ([`relocate`]), so that an edit's message is the one `sylva validate`
//! prints for the file with the value written in; for one given as a dict, whose text Sylva
//! generated, at the key path alone.

use serde_yaml_ng::Value;
use std::path::{Path, PathBuf};
use sylva_exp::span::SpanIndex;
use sylva_exp::{Diagnostic, Diagnostics, Experiment};
use sylva_sweep::KeyPath;

/// Where an experiment's text came from, which says what its diagnostics point at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// A file's text (or text standing for one): diagnostics at its lines and columns.
    Text,
    /// A dict (a YAML value): the text is generated, so diagnostics name the key path only.
    Dict,
}

/// A validated experiment and the document it came from.
#[derive(Clone, Debug)]
pub struct Doc {
    file: PathBuf,
    source: Source,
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
            source: Source::Text,
            doc,
            spans: SpanIndex::new(&text),
            original: text,
            edited: false,
            exp,
        })
    }

    /// Validates the experiment `doc` (the YAML file's structure) as if read from `file`
    /// (relative paths in it are relative to `file`'s folder); its diagnostics name the key
    /// path, not a line of the text generated from it.
    ///
    /// # Errors
    /// As [`sylva_exp::from_str`], without lines and columns.
    pub fn from_dict(doc: Value, file: &Path) -> Result<Doc, Error> {
        let text = serde_yaml_ng::to_string(&doc).expect("a YAML value serialises");
        let exp = sylva_exp::from_str(&text, file).map_err(key_paths_only)?;
        Ok(Doc {
            file: file.to_path_buf(),
            source: Source::Dict,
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

    /// Where its text came from.
    pub fn source(&self) -> Source {
        self.source
    }

    /// `e`, an error of this experiment found in `generated` (the text its experiment was
    /// parsed from), with its diagnostics placed for the caller: at the file's lines, or at the
    /// key path alone for a dict.
    fn place(&self, e: Error, generated: &str) -> Error {
        match self.source {
            Source::Dict => key_paths_only(e),
            Source::Text if generated == self.original => e,
            Source::Text => relocate(e, generated, &self.original, &self.spans),
        }
    }

    /// `e`, an error of this experiment found after validation (generating or rendering it:
    /// a generator's failure, a camera below the ground), placed as the validation's
    /// diagnostics are.
    pub fn locate(&self, e: Error) -> Error {
        if e.diagnostics().is_empty() {
            return e;
        }
        let generated = if self.edited {
            serde_yaml_ng::to_string(&self.doc).expect("a YAML value serialises")
        } else {
            self.original.clone()
        };
        self.place(e, &generated)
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
        self.replace(doc)
    }

    /// Makes `doc` the document, validated; on error nothing changes.
    fn replace(&mut self, doc: Value) -> Result<(), Error> {
        let text = serde_yaml_ng::to_string(&doc).expect("a YAML value serialises");
        let exp = sylva_exp::from_str(&text, &self.file).map_err(|e| self.place(e, &text))?;
        self.doc = doc;
        self.exp = exp;
        self.edited = true;
        Ok(())
    }

    /// What [`Doc::restore`] needs to make this document again elsewhere (a pickle, a Dask
    /// worker): where it came from, the text it was read from, and the edited document, if
    /// edited (as YAML text), so that messages keep pointing at the caller's lines or keys.
    pub fn state(&self) -> (Source, &str, Option<String>) {
        let edited = self
            .edited
            .then(|| serde_yaml_ng::to_string(&self.doc).expect("a YAML value serialises"));
        (self.source, &self.original, edited)
    }

    /// The document of [`Doc::state`] `(source, original, edited)` for `file`.
    ///
    /// # Errors
    /// As [`Doc::from_text`], [`Doc::from_dict`] and [`Doc::set`].
    pub fn restore(
        source: Source,
        original: String,
        file: &Path,
        edited: Option<&str>,
    ) -> Result<Doc, Error> {
        let yaml = |text: &str| {
            serde_yaml_ng::from_str::<Value>(text)
                .map_err(|e| whole_file(file, format!("not a YAML mapping: {e}")))
        };
        let mut doc = match source {
            Source::Text => Doc::from_text(original, file)?,
            Source::Dict => Doc::from_dict(yaml(&original)?, file)?,
        };
        if let Some(text) = edited {
            doc.replace(yaml(text)?)?;
        }
        Ok(doc)
    }
}

/// Applies `fix` to every diagnostic of `e`.
fn map_diagnostics(e: Error, fix: impl Fn(Diagnostic) -> Diagnostic) -> Error {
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

/// `e` with no lines or columns: its diagnostics read `FILE: KEY PATH: problem`.
fn key_paths_only(e: Error) -> Error {
    map_diagnostics(e, |mut d| {
        (d.line, d.column) = (0, 0);
        d
    })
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
    map_diagnostics(e, fix)
}
