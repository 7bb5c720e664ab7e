//! Connectors: where a body joins another, and Timor's mating rule.

use super::json::{Kind, Value};
use super::reader::Reader;
use crate::error::Source;
use nalgebra::Matrix4;

/// A connector's gender: two connectors mate when one is male and the other
/// female, or both are hermaphroditic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gender {
    /// `f`, `female`.
    Female,
    /// `m`, `male`.
    Male,
    /// `h`, `hermaphroditic`.
    Hermaphroditic,
}

impl Gender {
    /// Whether a connector of this gender mates with one of `other`'s.
    pub fn mates(self, other: Gender) -> bool {
        match (self, other) {
            (Gender::Hermaphroditic, o) => o == Gender::Hermaphroditic,
            (_, Gender::Hermaphroditic) => false,
            (a, b) => a != b,
        }
    }
}

/// Where a body can be joined to another body: a frame pointing away from
/// its body.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// Unique within its module.
    pub id: String,
    /// The connector's frame in its body's frame (Timor's `body2connector`).
    pub pose: Matrix4<f64>,
    /// Gender.
    pub gender: Gender,
    /// Type (`base` and `eef` mark a robot's base and end-effector).
    pub kind: String,
    /// Size: mates only with an equal size.
    pub size: Vec<f64>,
    /// Where it is defined.
    pub source: Source,
}

impl Connector {
    /// Timor's rule: equal types and sizes, and genders that mate.
    pub fn mates(&self, other: &Connector) -> bool {
        self.kind == other.kind && self.size == other.size && self.gender.mates(other.gender)
    }
}

impl Reader<'_> {
    pub(super) fn connector(&mut self, v: &Value, path: &str) -> Option<Connector> {
        let o = self.object(v, path, &["ID", "pose", "gender", "type", "size"])?;
        let id = o.req(self, "ID").and_then(|x| self.id(x, &o.field("ID")));
        let pose = match o.opt("pose") {
            Some(x) => self.pose(x, &o.field("pose")),
            None => Some(Matrix4::identity()),
        };
        let gender = match o.opt("gender") {
            None => Some(Gender::Hermaphroditic),
            Some(x) => {
                let s = self.string(x, &o.field("gender"));
                match s.as_deref() {
                    Some("f" | "female") => Some(Gender::Female),
                    Some("m" | "male") => Some(Gender::Male),
                    Some("h" | "hermaphroditic") => Some(Gender::Hermaphroditic),
                    Some(other) => {
                        self.invalid(x, &o.field("gender"), other, "`f`, `m` or `h`");
                        None
                    }
                    None => None,
                }
            }
        };
        let kind = match o.opt("type") {
            Some(x) => self.string(x, &o.field("type")),
            None => Some(String::new()),
        };
        let size = match o.opt("size").map(|x| (x, &x.kind)) {
            None | Some((_, Kind::Null)) => Some(Vec::new()),
            Some((x, Kind::Number(_))) => self.finite(x, &o.field("size")).map(|s| vec![s]),
            Some((x, Kind::Array(items))) => {
                let n = items.len();
                self.numbers(x, &o.field("size"), n)
            }
            Some((x, _)) => {
                self.wrong_type(x, &o.field("size"), "a number or an array of numbers");
                None
            }
        };
        Some(Connector {
            id: id?,
            pose: pose?,
            gender: gender?,
            kind: kind?,
            size: size?,
            source: self.at(v, path),
        })
    }
}
