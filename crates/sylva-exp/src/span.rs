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

/// Deepest YAML nesting an experiment may have (flow `[`/`{` plus block indentation levels).
pub const MAX_YAML_DEPTH: usize = 64;

/// A cheap, linear pre-scan for nesting deeper than `max`: flow collections (`[`, `{`) and
/// block levels (increasing indentation, compact `- - -`), outside quoted scalars, comments and
/// block scalars. Returns the 1-based (line, column) where the depth first exceeds `max`.
///
/// It runs before the YAML parsers, whose scanners are quadratic in the flow depth (150000
/// nested `[` take minutes) and recursive. It may over-count a `[` inside a plain scalar,
/// which only matters past `max` of them.
pub fn too_deep(text: &str, max: usize) -> Option<(usize, usize)> {
    let mut flow = 0usize;
    // Indentation of each open block level.
    let mut indents: Vec<usize> = Vec::new();
    // Open quoted scalar: its quote character.
    let mut quote: Option<char> = None;
    // Inside a block scalar (`|`, `>`) whose parent line had this indentation.
    let mut block_scalar: Option<usize> = None;
    for (i, line) in text.lines().enumerate() {
        let indent = line.len() - line.trim_start_matches(' ').len();
        let rest = line.trim_start();
        if let Some(parent) = block_scalar {
            if rest.is_empty() || indent > parent {
                continue;
            }
            block_scalar = None;
        }
        let mut block = indents.len();
        if quote.is_none() && flow == 0 && !rest.is_empty() && !rest.starts_with('#') {
            while indents.last().is_some_and(|&top| top > indent) {
                indents.pop();
            }
            if indents.last().is_none_or(|&top| top < indent) {
                indents.push(indent);
            }
            // Compact nested sequences `- - - x` open one level per dash.
            let dashes = rest
                .split(' ')
                .take_while(|t| t.is_empty() || *t == "-")
                .filter(|t| *t == "-")
                .count();
            block = indents.len() + dashes.saturating_sub(1);
            if block > max {
                return Some((i + 1, indent + 1));
            }
        }
        let mut prev: Option<char> = None; // previous non-space character of the line
        let mut chars = line.char_indices().peekable();
        while let Some((at, c)) = chars.next() {
            if let Some(q) = quote {
                if q == '"' && c == '\\' {
                    chars.next();
                } else if c == q {
                    if q == '\'' && chars.peek().is_some_and(|&(_, n)| n == '\'') {
                        chars.next();
                    } else {
                        quote = None;
                        prev = Some(c);
                    }
                }
                continue;
            }
            if c == ' ' || c == '\t' {
                continue;
            }
            let starts_value = prev.is_none_or(|p| ":-?[{,".contains(p));
            match c {
                '#' if prev.is_none() || line[..at].ends_with([' ', '\t']) => break,
                '"' | '\'' if starts_value => quote = Some(c),
                // In block context a flow collection starts only as a value.
                '[' | '{' if flow > 0 || prev.is_none_or(|p| ":-?".contains(p)) => {
                    flow += 1;
                    if flow + block > max {
                        return Some((i + 1, line[..at].chars().count() + 1));
                    }
                }
                ']' | '}' if flow > 0 => flow -= 1,
                '|' | '>' if flow == 0 && starts_value => {
                    let tail = line[at + 1..].split('#').next().unwrap_or("").trim();
                    if tail.chars().all(|t| "+-0123456789".contains(t)) {
                        block_scalar = Some(indent);
                        break;
                    }
                }
                _ => {}
            }
            prev = Some(c);
        }
    }
    None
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

#[cfg(test)]
mod depth_tests {
    use super::too_deep;

    #[test]
    fn flow_and_block_depth_are_counted() {
        assert_eq!(too_deep("a: [[1]]\n", 3), None);
        assert_eq!(too_deep("a: [[[1]]]\n", 3), Some((1, 6)));
        // Block level 1 (the key `a`) plus the flow levels.
        assert_eq!(too_deep("a: {b: [{c: 1}]}\n", 4), None);
        assert_eq!(too_deep("a: {b: [{c: [1]}]}\n", 4), Some((1, 13)));
        let block = "a:\n  b:\n    c:\n      d: 1\n";
        assert_eq!(too_deep(block, 4), None);
        assert_eq!(too_deep(block, 3), Some((4, 7)));
        assert_eq!(too_deep("- - - - x\n", 3), Some((1, 1)));
        // Siblings and dedents do not add up.
        assert_eq!(too_deep("a:\n  b: 1\nc:\n  d: 1\ne: [1]\n", 2), None);
    }

    #[test]
    fn brackets_in_strings_comments_and_scalars_do_not_count() {
        let text = "a: \"[[[[\"\nb: '[[[[ it''s'\nc: x[[[[\n# [[[[\nd: 1 # [[[[\ne: |\n  [[[[\n     [[[[\n";
        assert_eq!(too_deep(text, 2), None);
        // A multi-line quoted scalar.
        assert_eq!(too_deep("a: \"x\n  [[[[ y\"\nb: [1]\n", 2), None);
        // The bundled scenes are far from the limit.
        for f in [
            "default.yaml",
            "forest385.yaml",
            "oasis.yaml",
            "sweeps/oasis-lut.yaml",
        ] {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenes")
                .join(f);
            let text = std::fs::read_to_string(&p).unwrap();
            assert_eq!(too_deep(&text, 16), None, "{f}");
        }
    }
}
