//! Where each key of a YAML file is: a key path → (line, column) index built from yaml-rust2's
//! marked event stream, so that semantic errors found after deserialisation can still name the
//! line and column of the offending key.

use std::collections::HashMap;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::Marker;

/// Key path → 1-based (line, column) of the key (for mapping entries) or of the item (for
/// sequence items). Paths look like `scene.objects[0].leaf_cloud.lai`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpanIndex {
    spans: HashMap<String, (usize, usize)>,
    duplicates: Vec<(String, (usize, usize))>,
}

impl SpanIndex {
    /// Indexes `text`; a file that does not parse gives an empty index (the syntax error itself
    /// is reported by the deserialiser).
    pub fn new(text: &str) -> SpanIndex {
        let mut b = Builder::default();
        let mut parser = Parser::new_from_str(text);
        if parser.load(&mut b, false).is_err() {
            return SpanIndex::default();
        }
        SpanIndex {
            spans: b.spans,
            duplicates: b.duplicates,
        }
    }

    /// Keys that appear twice in the same mapping: the key path and the position of the
    /// repetition (the first one is at [`SpanIndex::locate`]).
    pub fn duplicates(&self) -> &[(String, (usize, usize))] {
        &self.duplicates
    }

    /// The position of `path`, or of its nearest ancestor present in the file (a missing key is
    /// reported where its parent is); (1, 1) when nothing matches.
    pub fn locate(&self, path: &str) -> (usize, usize) {
        let mut p = path;
        loop {
            if let Some(&pos) = self.spans.get(p) {
                return pos;
            }
            if p.is_empty() {
                return (1, 1);
            }
            p = parent(p);
        }
    }

    /// Whether `path` itself is in the file.
    pub fn contains(&self, path: &str) -> bool {
        self.spans.contains_key(path)
    }
}

/// The parent of a key path: `a.b[2]` → `a.b`, `a.b` → `a`, `a` → ``.
pub fn parent(path: &str) -> &str {
    match path.rfind(['.', '[']) {
        Some(i) => &path[..i],
        None => "",
    }
}

enum Frame {
    Map {
        path: String,
        key: Option<String>,
        expect_key: bool,
        /// The map's own position is taken from its first key (a block mapping's start marker
        /// lies at its first `:`), or from its start when it is empty.
        start: Option<Marker>,
    },
    Seq {
        path: String,
        index: usize,
    },
    /// A mapping or sequence used as a mapping key: its content is not indexed.
    ComplexKey,
}

#[derive(Default)]
struct Builder {
    stack: Vec<Frame>,
    spans: HashMap<String, (usize, usize)>,
    duplicates: Vec<(String, (usize, usize))>,
}

fn join(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_string()
    } else {
        format!("{parent}.{key}")
    }
}

impl Builder {
    fn pos(m: Marker) -> (usize, usize) {
        // yaml-rust2 lines are 1-based and columns 0-based.
        (m.line(), m.col() + 1)
    }

    /// The path of the node that starts now, or `None` when it is a key or inside a complex key.
    fn node_path(&mut self, mark: Marker, scalar: Option<&str>) -> Option<String> {
        match self.stack.last_mut() {
            None => Some(String::new()),
            Some(Frame::ComplexKey) => None,
            Some(Frame::Map {
                path,
                key,
                expect_key,
                start,
            }) => {
                if *expect_key {
                    if start.take().is_some() {
                        self.spans.entry(path.clone()).or_insert(Self::pos(mark));
                    }
                    let mut k = scalar.unwrap_or("?").to_string();
                    let full = join(path, &k);
                    match self.spans.entry(full) {
                        std::collections::hash_map::Entry::Occupied(e) => {
                            self.duplicates.push((e.key().clone(), Self::pos(mark)));
                            // The repetition's content gets paths no lookup can match, so
                            // that it neither shadows the first entry nor is reported again.
                            k = format!("{k}\u{1}{}", self.duplicates.len());
                        }
                        std::collections::hash_map::Entry::Vacant(e) => {
                            e.insert(Self::pos(mark));
                        }
                    }
                    *key = Some(k);
                    None
                } else {
                    Some(join(path, key.as_deref().unwrap_or("?")))
                }
            }
            Some(Frame::Seq { path, index }) => Some(format!("{path}[{index}]")),
        }
    }

    /// A node of the parent has been completed.
    fn complete(&mut self) {
        match self.stack.last_mut() {
            Some(Frame::Map { expect_key, .. }) => *expect_key = !*expect_key,
            Some(Frame::Seq { index, .. }) => *index += 1,
            _ => {}
        }
    }

    fn is_key_position(&self) -> bool {
        matches!(
            self.stack.last(),
            Some(Frame::Map {
                expect_key: true,
                ..
            }) | Some(Frame::ComplexKey)
        )
    }

    fn open(&mut self, mark: Marker, map: bool) {
        if self.is_key_position() {
            self.stack.push(Frame::ComplexKey);
            return;
        }
        let path = self.node_path(mark, None).unwrap_or_default();
        self.stack.push(if map {
            Frame::Map {
                path,
                key: None,
                expect_key: true,
                start: Some(mark),
            }
        } else {
            self.spans.entry(path.clone()).or_insert(Self::pos(mark));
            Frame::Seq { path, index: 0 }
        });
    }
}

impl MarkedEventReceiver for Builder {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        match ev {
            Event::Scalar(ref s, ..) => {
                if let Some(p) = self.node_path(mark, Some(s)) {
                    self.spans.entry(p).or_insert(Self::pos(mark));
                }
                self.complete();
            }
            Event::Alias(_) => {
                if let Some(p) = self.node_path(mark, Some("*")) {
                    self.spans.entry(p).or_insert(Self::pos(mark));
                }
                self.complete();
            }
            Event::MappingStart(..) => self.open(mark, true),
            Event::SequenceStart(..) => self.open(mark, false),
            Event::MappingEnd | Event::SequenceEnd => {
                if let Some(Frame::Map {
                    path,
                    start: Some(m),
                    ..
                }) = self.stack.pop()
                {
                    self.spans.entry(path).or_insert(Self::pos(m));
                }
                self.complete();
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_and_flow_keys_are_located() {
        let text = "\
name: x
scene:
  objects:
    - name: a
      leaf_cloud: {lai: 5, shape: {sphere: {radius: 2}}}
    - name: b
materials:
  leaf:
    optics: {nir: {reflectance: 0.5,
                   transmittance: 0.6}}
";
        let ix = SpanIndex::new(text);
        assert_eq!(ix.locate("name"), (1, 1));
        assert_eq!(ix.locate("scene.objects"), (3, 3));
        assert_eq!(ix.locate("scene.objects[0]"), (4, 7));
        assert_eq!(ix.locate("scene.objects[0].name"), (4, 7));
        assert_eq!(ix.locate("scene.objects[0].leaf_cloud.lai"), (5, 20));
        assert_eq!(
            ix.locate("scene.objects[0].leaf_cloud.shape.sphere.radius"),
            (5, 45)
        );
        assert_eq!(ix.locate("scene.objects[1].name"), (6, 7));
        assert_eq!(
            ix.locate("materials.leaf.optics.nir.transmittance"),
            (10, 20)
        );
        // A missing key is reported at its nearest ancestor.
        assert_eq!(ix.locate("scene.objects[1].placement.random"), (6, 7));
        assert_eq!(ix.locate("nothing.here"), (1, 1));
    }

    #[test]
    fn malformed_yaml_gives_an_empty_index() {
        let ix = SpanIndex::new("a: [1, 2\nb: }");
        assert!(!ix.contains("a"));
        assert_eq!(ix.locate("a"), (1, 1));
    }

    #[test]
    fn parent_strips_one_segment() {
        assert_eq!(parent("a.b[2]"), "a.b");
        assert_eq!(parent("a.b"), "a");
        assert_eq!(parent("a"), "");
    }
}
