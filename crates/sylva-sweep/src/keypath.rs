//! Key paths into a YAML document: `materials.leaf.optics.nir.reflectance`,
//! `scene.objects[0].leaf_cloud.lai`, `sensors.pp.principal_plane.zeniths[1]`.
//!
//! A path is keys separated by `.`, each key made of letters, digits, `_` and `-`, and followed
//! by any number of `[i]` list indices (0-based). A sweep sets existing keys only: walking a
//! path that the document does not have is an error naming the first missing step.

use serde_yaml_ng::Value;
use std::fmt;

/// One step of a key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// A mapping key.
    Key(String),
    /// A list index (0-based).
    Index(usize),
}

/// A parsed key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPath {
    /// The text as written.
    pub text: String,
    /// Its steps, first to last.
    pub steps: Vec<Step>,
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

fn key_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-'
}

/// The text of the first `n` steps of `steps` (`scene.objects[0]`).
fn prefix_text(steps: &[Step]) -> String {
    let mut s = String::new();
    for st in steps {
        match st {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

impl KeyPath {
    /// Parses `text`.
    ///
    /// # Errors
    /// A message saying what is malformed (empty key, bad index, stray character).
    pub fn parse(text: &str) -> Result<KeyPath, String> {
        let mut steps = Vec::new();
        if text.trim().is_empty() {
            return Err("the key path is empty".into());
        }
        for part in text.split('.') {
            let key_end = part.find('[').unwrap_or(part.len());
            let key = &part[..key_end];
            if key.is_empty() || !key.chars().all(key_char) {
                return Err(format!(
                    "malformed key path `{text}`: `{part}` is not a key (letters, digits, `_` \
                     and `-`, then optional `[i]` indices; keys separated by `.`)"
                ));
            }
            steps.push(Step::Key(key.to_string()));
            let mut rest = &part[key_end..];
            while !rest.is_empty() {
                let close = match (rest.strip_prefix('['), rest.find(']')) {
                    (Some(_), Some(c)) => c,
                    _ => {
                        return Err(format!(
                            "malformed key path `{text}`: expected `[index]` after `{key}`, \
                             found `{rest}`"
                        ))
                    }
                };
                let idx = &rest[1..close];
                let i: usize = idx.parse().map_err(|_| {
                    format!(
                        "malformed key path `{text}`: list index `{idx}` is not a whole number \
                         ≥ 0"
                    )
                })?;
                steps.push(Step::Index(i));
                rest = &rest[close + 1..];
            }
        }
        Ok(KeyPath {
            text: text.to_string(),
            steps,
        })
    }

    /// The first key (`scene`, `materials`, `seed`, ...).
    pub fn root(&self) -> &str {
        match self.steps.first() {
            Some(Step::Key(k)) => k,
            _ => "",
        }
    }

    /// The value at this path in `doc`.
    ///
    /// # Errors
    /// A message naming the first step that `doc` lacks: a missing key (with the closest
    /// existing key suggested), an index past the end of a list, or a key into a list or an
    /// index into a mapping.
    pub fn get<'a>(&self, doc: &'a Value) -> Result<&'a Value, String> {
        let mut v = untag(doc);
        for (n, st) in self.steps.iter().enumerate() {
            v = step(v, st).map_err(|(why, hint)| self.missing(n, &why, &hint))?;
        }
        Ok(v)
    }

    /// The value at this path in `doc`, mutably; errors as [`KeyPath::get`].
    ///
    /// # Errors
    /// As [`KeyPath::get`].
    pub fn get_mut<'a>(&self, doc: &'a mut Value) -> Result<&'a mut Value, String> {
        // Check first (immutably), so that the error can describe the document.
        self.get(doc)?;
        let mut v = untag_mut(doc);
        for st in &self.steps {
            let next = match (st, v) {
                (Step::Key(k), Value::Mapping(m)) => m.get_mut(Value::String(k.clone())),
                (Step::Index(i), Value::Sequence(s)) => s.get_mut(*i),
                _ => None,
            };
            v = untag_mut(next.expect("the path was checked by get"));
        }
        Ok(v)
    }

    fn missing(&self, n: usize, why: &str, hint: &str) -> String {
        let parent = prefix_text(&self.steps[..n]);
        let at = if parent.is_empty() {
            "at the top level".to_string()
        } else {
            format!("under `{parent}`")
        };
        format!(
            "`{}` is not in the experiment file: {why} {at}{hint} (a sweep sets keys that the \
             file gives; write the key with a base value first)",
            self.text
        )
    }
}

/// The value below any YAML tags (`!tag value`), which the experiment schema never uses but a
/// document may contain.
fn untag(v: &Value) -> &Value {
    match v {
        Value::Tagged(t) => untag(&t.value),
        v => v,
    }
}

fn untag_mut(v: &mut Value) -> &mut Value {
    match v {
        Value::Tagged(t) => untag_mut(&mut t.value),
        v => v,
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "empty",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Sequence(_) => "a list",
        Value::Mapping(_) => "a mapping",
        Value::Tagged(_) => "a tagged value",
    }
}

/// One step down; the error is (what is missing, a hint).
fn step<'a>(v: &'a Value, st: &Step) -> Result<&'a Value, (String, String)> {
    match (st, v) {
        (Step::Key(k), Value::Mapping(m)) => m.get(Value::String(k.clone())).ok_or_else(|| {
            let keys: Vec<&str> = m.keys().filter_map(Value::as_str).collect();
            let hint = match sylva_exp::suggest::closest(k, keys.iter().copied()) {
                Some(c) => format!("; did you mean `{c}`?"),
                None if keys.is_empty() => String::new(),
                None => format!(" (keys there: {})", keys.join(", ")),
            };
            (format!("no key `{k}`"), hint)
        }),
        (Step::Index(i), Value::Sequence(s)) => s.get(*i).ok_or_else(|| {
            (
                format!(
                    "index [{i}] is past the end of a list of {} item{}",
                    s.len(),
                    if s.len() == 1 { "" } else { "s" }
                ),
                String::new(),
            )
        }),
        (Step::Key(k), other) => Err((
            format!("no key `{k}`"),
            format!(": the value there is {}", kind(other)),
        )),
        (Step::Index(i), other) => Err((
            format!("no item [{i}]"),
            format!(": the value there is {}", kind(other)),
        )),
    }
    .map(untag)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> Value {
        serde_yaml_ng::from_str(
            "materials:\n  leaf:\n    optics: {nir: {reflectance: 0.45}}\n\
             scene:\n  objects:\n    - name: a\n      leaf_cloud: {lai: 3}\n",
        )
        .expect("yaml")
    }

    #[test]
    fn paths_parse_into_keys_and_indices() {
        let p = KeyPath::parse("scene.objects[0].leaf_cloud.lai").expect("parses");
        assert_eq!(
            p.steps,
            [
                Step::Key("scene".into()),
                Step::Key("objects".into()),
                Step::Index(0),
                Step::Key("leaf_cloud".into()),
                Step::Key("lai".into())
            ]
        );
        assert_eq!(p.root(), "scene");
        let q = KeyPath::parse("a.b[1][2]").expect("parses");
        assert_eq!(
            q.steps[1..],
            [Step::Key("b".into()), Step::Index(1), Step::Index(2)]
        );
        for bad in [
            "", "a..b", "a.b[", "a.b[x]", "a.b[-1]", "a b", "a.[0]", "a.b]",
        ] {
            assert!(KeyPath::parse(bad).is_err(), "{bad:?} should not parse");
        }
    }

    #[test]
    fn existing_paths_are_found_and_set() {
        let mut d = doc();
        let p = KeyPath::parse("materials.leaf.optics.nir.reflectance").expect("parses");
        assert_eq!(p.get(&d).expect("found").as_f64(), Some(0.45));
        *p.get_mut(&mut d).expect("found") = Value::from(0.5);
        assert_eq!(p.get(&d).expect("found").as_f64(), Some(0.5));
        let q = KeyPath::parse("scene.objects[0].leaf_cloud.lai").expect("parses");
        assert_eq!(q.get(&d).expect("found").as_i64(), Some(3));
    }

    #[test]
    fn missing_steps_are_named() {
        let d = doc();
        let e = KeyPath::parse("materials.leaf.optics.nir.reflectanse")
            .expect("parses")
            .get(&d)
            .expect_err("missing");
        assert!(
            e.contains(
                "no key `reflectanse` under `materials.leaf.optics.nir`; did you mean \
                 `reflectance`?"
            ),
            "{e}"
        );
        let e = KeyPath::parse("scene.objects[2].leaf_cloud.lai")
            .expect("parses")
            .get(&d)
            .expect_err("past the end");
        assert!(
            e.contains("index [2] is past the end of a list of 1 item under `scene.objects`"),
            "{e}"
        );
        let e = KeyPath::parse("scene.objects.lai")
            .expect("parses")
            .get(&d)
            .expect_err("not a mapping");
        assert!(
            e.contains("no key `lai` under `scene.objects`: the value there is a list"),
            "{e}"
        );
        let e = KeyPath::parse("sun.zenith")
            .expect("parses")
            .get(&d)
            .expect_err("missing root");
        assert!(e.contains("at the top level"), "{e}");
    }
}
