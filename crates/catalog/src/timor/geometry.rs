//! Collision and visual geometry: primitives and meshes, placed on a body.

use super::json::{Kind, Value};
use super::reader::{Obj, Reader};
use nalgebra::Matrix4;
use std::path::PathBuf;

/// A geometric primitive or mesh of a body.
#[derive(Debug, Clone, PartialEq)]
pub enum GeometryShape {
    /// A box of edge lengths `x`, `y`, `z`, centred on its frame, m.
    Box {
        /// Edge along x, m.
        x: f64,
        /// Edge along y, m.
        y: f64,
        /// Edge along z, m.
        z: f64,
    },
    /// A cylinder of radius `r` and length `z` along its frame's z, centred.
    Cylinder {
        /// Radius, m.
        r: f64,
        /// Length, m.
        z: f64,
    },
    /// A sphere of radius `r`, centred.
    Sphere {
        /// Radius, m.
        r: f64,
    },
    /// A triangle mesh file (STL), with a scale per axis.
    Mesh {
        /// The file as written, relative to the database's folder.
        file: PathBuf,
        /// The file resolved against the database's folder.
        path: PathBuf,
        /// Scale along x, y, z.
        scale: [f64; 3],
    },
}

/// A placed geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// The shape.
    pub shape: GeometryShape,
    /// Its frame in its body's frame.
    pub pose: Matrix4<f64>,
}

impl Reader<'_> {
    pub(super) fn geometry(&mut self, v: &Value, path: &str) -> Option<Geometry> {
        let o = self.object(v, path, &["type", "parameters", "pose"])?;
        let kind = o
            .req(self, "type")
            .and_then(|x| self.string(x, &o.field("type")));
        let pose = match o.opt("pose") {
            Some(x) => self.pose(x, &o.field("pose")),
            None => Some(Matrix4::identity()),
        };
        let pf = o.field("parameters");
        let params = o.opt("parameters");
        let shape = match kind.as_deref() {
            None => None,
            Some(k @ ("box" | "cylinder" | "sphere" | "mesh")) => {
                let known: &[&str] = match k {
                    "box" => &["x", "y", "z"],
                    "cylinder" => &["r", "z", "radius", "length"],
                    "sphere" => &["r"],
                    _ => &["file", "scale"],
                };
                let p = match params {
                    Some(p) => self.object(p, &pf, known),
                    None => {
                        self.parse(v, path, "missing field `parameters`");
                        None
                    }
                };
                p.and_then(|p| self.shape(k, &p))
            }
            Some(other) => {
                let at = o.opt("type").unwrap_or(v);
                self.invalid(
                    at,
                    &o.field("type"),
                    other,
                    "`box`, `cylinder`, `sphere` or `mesh`",
                );
                None
            }
        };
        Some(Geometry {
            shape: shape?,
            pose: pose?,
        })
    }

    pub(super) fn shape(&mut self, kind: &str, p: &Obj<'_>) -> Option<GeometryShape> {
        let dim = |r: &mut Self, keys: &[&str]| -> Option<f64> {
            match keys.iter().find_map(|k| p.opt(k).map(|v| (k, v))) {
                Some((k, v)) => r.positive(v, &p.field(k)),
                None => {
                    r.parse(p.at, &p.path, &format!("missing field `{}`", keys[0]));
                    None
                }
            }
        };
        match kind {
            "box" => {
                let (x, y, z) = (dim(self, &["x"]), dim(self, &["y"]), dim(self, &["z"]));
                Some(GeometryShape::Box {
                    x: x?,
                    y: y?,
                    z: z?,
                })
            }
            "cylinder" => {
                let r = dim(self, &["r", "radius"]);
                let z = dim(self, &["z", "length"]);
                Some(GeometryShape::Cylinder { r: r?, z: z? })
            }
            "sphere" => Some(GeometryShape::Sphere {
                r: dim(self, &["r"])?,
            }),
            _ => {
                let file = p
                    .req(self, "file")
                    .and_then(|x| self.string(x, &p.field("file")).map(|s| (x, s)));
                let scale = match p.opt("scale").map(|x| (x, &x.kind)) {
                    None => Some([1.0; 3]),
                    Some((x, Kind::Number(_))) => {
                        self.positive(x, &p.field("scale")).map(|s| [s; 3])
                    }
                    Some((_, Kind::Array(items))) if items.len() == 1 => {
                        self.positive(&items[0], &p.field("scale")).map(|s| [s; 3])
                    }
                    Some((x, _)) => self
                        .numbers(x, &p.field("scale"), 3)
                        .map(|s| [s[0], s[1], s[2]]),
                };
                let (at, file) = file?;
                let file = PathBuf::from(file);
                let path = self.dir.join(&file);
                if !path.is_file() {
                    self.parse(
                        at,
                        &p.field("file"),
                        &format!("mesh file `{}` not found", path.display()),
                    );
                    return None;
                }
                Some(GeometryShape::Mesh {
                    file,
                    path,
                    scale: scale?,
                })
            }
        }
    }
}
