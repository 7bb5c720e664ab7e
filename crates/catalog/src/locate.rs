//! Source positions of YAML fields.
//!
//! serde reports where a *syntax or type* error is, but a semantic check
//! (a negative mass, an unknown module) runs after deserialization, when
//! positions are gone. [`Locator`] walks the same text once with a YAML
//! event parser and records where every key and sequence item starts, so a
//! check can name `file:line:column` for any field path such as
//! `joints.small.mass.rotor_kg` or `layouts.thesis.sequence[2].module`.

use saphyr_parser::{Event, Parser};
use std::collections::HashMap;

/// A 1-based line and column in a source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub struct Position {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

enum Frame {
    Map { path: String, key: Option<String> },
    Seq { path: String, index: usize },
}

/// Field path to source position, for one file.
#[derive(Debug, Default)]
pub struct Locator {
    positions: HashMap<String, Position>,
    /// Sorted by position, for the reverse lookup.
    ordered: Vec<(Position, String)>,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

impl Locator {
    /// Index `text`. A text the parser rejects gives a partial index, which is
    /// all a caller needs to point near the problem serde already reports.
    pub fn new(text: &str) -> Self {
        let mut loc = Locator::default();
        let mut stack: Vec<Frame> = Vec::new();
        for item in Parser::new_from_str(text) {
            let Ok((event, span)) = item else { break };
            let pos = Position {
                line: span.start.line(),
                column: span.start.col() + 1,
            };
            // The path of the node this event starts, if it is a value.
            let node_path = |stack: &mut Vec<Frame>| -> Option<String> {
                match stack.last_mut() {
                    None => Some(String::new()),
                    Some(Frame::Map { path, key }) => key.take().map(|k| join(path, &k)),
                    Some(Frame::Seq { path, index }) => {
                        let p = format!("{path}[{index}]");
                        *index += 1;
                        Some(p)
                    }
                }
            };
            match event {
                Event::Scalar(value, ..) => {
                    let is_key = matches!(stack.last(), Some(Frame::Map { key: None, .. }));
                    if is_key {
                        if let Some(Frame::Map { path, key }) = stack.last_mut() {
                            let full = join(path, &value);
                            loc.record(full, pos);
                            *key = Some(value.into_owned());
                        }
                    } else if let Some(p) = node_path(&mut stack) {
                        loc.record(p, pos);
                    }
                }
                Event::MappingStart(..) | Event::SequenceStart(..) => {
                    let is_key = matches!(stack.last(), Some(Frame::Map { key: None, .. }));
                    // A complex key gets a placeholder name; we never use one.
                    let path = if is_key {
                        if let Some(Frame::Map { key, .. }) = stack.last_mut() {
                            *key = Some("?".into());
                        }
                        "?".to_owned()
                    } else {
                        node_path(&mut stack).unwrap_or_default()
                    };
                    loc.record(path.clone(), pos);
                    stack.push(if matches!(event, Event::MappingStart(..)) {
                        Frame::Map { path, key: None }
                    } else {
                        Frame::Seq { path, index: 0 }
                    });
                }
                Event::MappingEnd | Event::SequenceEnd => {
                    stack.pop();
                }
                Event::Alias(_) => {
                    let _ = node_path(&mut stack);
                }
                _ => {}
            }
        }
        loc.ordered = loc.positions.iter().map(|(k, v)| (*v, k.clone())).collect();
        loc.ordered.sort();
        loc
    }

    fn record(&mut self, path: String, pos: Position) {
        self.positions.entry(path).or_insert(pos);
    }

    /// Where `path` is, or else its nearest recorded ancestor (a missing field
    /// is reported at the mapping that lacks it). `None` only for an empty file.
    pub fn find(&self, path: &str) -> Option<Position> {
        let mut p = path;
        loop {
            if let Some(pos) = self.positions.get(p) {
                return Some(*pos);
            }
            let cut = p.rfind(['.', '[']);
            match cut {
                Some(i) => p = &p[..i],
                None => return self.positions.get("").copied(),
            }
        }
    }

    /// The keys of the mapping at `path` (`joints`, say): the names a file
    /// declares there, even when serde could not read the file.
    pub fn keys_of(&self, path: &str) -> Vec<String> {
        let prefix = format!("{path}.");
        let mut keys: Vec<String> = self
            .positions
            .keys()
            .filter_map(|p| p.strip_prefix(&prefix))
            .filter(|rest| !rest.contains(['.', '[']))
            .map(str::to_owned)
            .collect();
        keys.sort();
        keys
    }

    /// The deepest field that starts at or before `pos`: names the field a
    /// serde error points into.
    pub fn field_at(&self, pos: Position) -> String {
        let i = self.ordered.partition_point(|(p, _)| *p <= pos);
        if i == 0 {
            return String::new();
        }
        self.ordered[i - 1].1.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_items_and_ancestors() {
        let text = "joints:\n  small:\n    mass:\n      rotor_kg: 1\n    ports:\n      - name: a\n      - {name: b, side: input}\n";
        let loc = Locator::new(text);
        assert_eq!(
            loc.find("joints.small.mass.rotor_kg"),
            Some(Position { line: 4, column: 7 })
        );
        assert_eq!(
            loc.find("joints.small.ports[1].side"),
            Some(Position {
                line: 7,
                column: 19
            })
        );
        assert_eq!(loc.find("joints.small.ports[0]").map(|p| p.line), Some(6));
        // A missing field points at its parent.
        assert_eq!(
            loc.find("joints.small.mass.pivotal_kg").map(|p| p.line),
            Some(3)
        );
        assert_eq!(
            loc.field_at(Position {
                line: 7,
                column: 26
            }),
            "joints.small.ports[1].side"
        );
    }
}
