//! Python values as YAML values, for `Experiment.from_dict` and edits by key path: dicts with
//! text keys, lists and tuples, text, numbers (numpy's too), booleans and None. Anything else
//! is refused at its key path. NaN and infinities pass through, so that the experiment's own
//! check reports them as it reports `.nan` in a file.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_yaml_ng::{Mapping, Value};

/// Why a Python value is not an experiment value.
#[derive(Debug)]
pub struct NotAValue {
    /// Key path of the value (`scene.objects[0].lai`).
    pub path: String,
    /// What is wrong.
    pub message: String,
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// `obj`, found at key path `path`, as a YAML value.
///
/// # Errors
/// [`NotAValue`] at the key path of the first value that is not text, a number, a boolean,
/// None, a list or a dict with text keys (or a numpy value of one).
pub fn to_yaml(obj: &Bound<'_, PyAny>, path: &str) -> Result<Value, NotAValue> {
    let fail = |path: &str, message: String| NotAValue {
        path: path.to_string(),
        message,
    };
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::Number(i.into()));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::Number(u.into()));
        }
        return Err(fail(path, format!("the integer {obj} is too large")));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(Value::Number(f.value().into()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = Mapping::with_capacity(d.len());
        for (k, v) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(fail(
                    path,
                    format!(
                        "the key {} is a Python {}: keys are text",
                        k.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
                        type_name(&k)
                    ),
                ));
            };
            let key = key.to_string();
            let value = to_yaml(&v, &join(path, &key))?;
            m.insert(Value::String(key), value);
        }
        return Ok(Value::Mapping(m));
    }
    let items: Option<Vec<Bound<'_, PyAny>>> = if let Ok(l) = obj.cast::<PyList>() {
        Some(l.iter().collect())
    } else if let Ok(t) = obj.cast::<PyTuple>() {
        Some(t.iter().collect())
    } else {
        None
    };
    if let Some(items) = items {
        return items
            .iter()
            .enumerate()
            .map(|(i, v)| to_yaml(v, &format!("{path}[{i}]")))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Sequence);
    }
    // numpy scalars and arrays: their Python equivalents.
    if obj.hasattr("tolist").unwrap_or(false) {
        if let Ok(plain) = obj.call_method0("tolist") {
            if !plain.get_type().is(obj.get_type()) {
                return to_yaml(&plain, path);
            }
        }
    }
    Err(fail(
        path,
        format!(
            "cannot be a Python {}: an experiment holds dicts with text keys, lists, text, \
             numbers, booleans and None",
            type_name(obj)
        ),
    ))
}
