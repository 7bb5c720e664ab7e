//! Modules and the database: headers, the bodies and joints of a module,
//! and the IDs that must be unique.

use super::body::Body;
use super::connector::Connector;
use super::joint::{Joint, JointType};
use super::json::Value;
use super::reader::{Obj, Reader};
use crate::error::{Diagnostic, Problem, Source};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A module: bodies, the joints between them, and its header.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// The header's `ID`: how assemblies name the module.
    pub id: String,
    /// The header's `name`.
    pub name: String,
    /// The header's `cost`.
    pub cost: f64,
    /// The header's `date`, as written.
    pub date: String,
    /// The header's authors.
    pub author: Vec<String>,
    /// The header's e-mail addresses.
    pub email: Vec<String>,
    /// The header's affiliations.
    pub affiliation: Vec<String>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Joints.
    pub joints: Vec<Joint>,
    /// Where it is defined.
    pub source: Source,
}

impl Module {
    /// Every connector with the index of its body.
    pub fn connectors(&self) -> impl Iterator<Item = (usize, &Connector)> {
        self.bodies
            .iter()
            .enumerate()
            .flat_map(|(b, body)| body.connectors.iter().map(move |c| (b, c)))
    }

    /// Number of moving joints (revolute or prismatic).
    pub fn dof(&self) -> usize {
        self.joints
            .iter()
            .filter(|j| j.kind != JointType::Fixed)
            .count()
    }

    /// Whether some connector of this module mates with one of `other`'s
    /// (Timor's `can_connect`).
    pub fn can_connect(&self, other: &Module) -> bool {
        self.connectors()
            .any(|(_, a)| other.connectors().any(|(_, b)| a.mates(b)))
    }
}

/// A Timor module database.
#[derive(Debug, Clone, PartialEq)]
pub struct ModuleDb {
    /// The `modules.json` read.
    pub file: PathBuf,
    /// Its name: the folder's name, as Timor names it.
    pub name: String,
    /// `ignore_collisions`, where given (`rigid`, `via_joint`, `rigid_via_joint`).
    pub ignore_collisions: Option<String>,
    /// Modules in file order.
    pub modules: Vec<Module>,
}

impl ModuleDb {
    /// The module of this header ID.
    pub fn module(&self, id: &str) -> Option<&Module> {
        self.modules.iter().find(|m| m.id == id)
    }

    /// The index of the module of this header ID.
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.modules.iter().position(|m| m.id == id)
    }
}

impl Reader<'_> {
    pub(super) fn module(&mut self, v: &Value, path: &str) -> Option<Module> {
        let o = self.object(v, path, &["header", "bodies", "joints"])?;
        let mut m = Module {
            id: String::new(),
            name: String::new(),
            cost: 0.0,
            date: String::new(),
            author: Vec::new(),
            email: Vec::new(),
            affiliation: Vec::new(),
            bodies: Vec::new(),
            joints: Vec::new(),
            source: self.at(v, path),
        };
        let mut ok = self.header(&o, &mut m);
        let body_ix = self.module_bodies(&o, &mut m, &mut ok);
        self.module_joints(&o, &mut m, &body_ix, &mut ok);
        if ok {
            self.module_structure(&m, v, path);
        }
        ok.then_some(m)
    }

    /// The header into `m`; whether it was there with a valid ID.
    fn header(&mut self, o: &Obj<'_>, m: &mut Module) -> bool {
        let header = o.req(self, "header");
        let hp = o.field("header");
        let h = header.and_then(|h| {
            self.object(
                h,
                &hp,
                &[
                    "ID",
                    "name",
                    "date",
                    "author",
                    "email",
                    "affiliation",
                    "cost",
                ],
            )
        });
        let Some(h) = &h else {
            return false;
        };
        let mut ok = true;
        match h.req(self, "ID").and_then(|x| self.id(x, &h.field("ID"))) {
            Some(id) => m.id = id,
            None => ok = false,
        }
        if let Some(x) = h.req(self, "name") {
            m.name = self.string(x, &h.field("name")).unwrap_or_default();
        }
        if let Some(x) = h.opt("cost") {
            m.cost = self.non_negative(x, &h.field("cost"), true).unwrap_or(0.0);
        }
        if let Some(x) = h.opt("date") {
            m.date = self.string(x, &h.field("date")).unwrap_or_default();
        }
        for (key, out) in [
            ("author", &mut m.author),
            ("email", &mut m.email),
            ("affiliation", &mut m.affiliation),
        ] {
            if let Some(x) = h.opt(key) {
                *out = self.strings(x, &h.field(key));
            }
        }
        ok
    }

    /// The bodies into `m`, and each body's index by its ID; a body that is
    /// not valid clears `ok`.
    fn module_bodies(
        &mut self,
        o: &Obj<'_>,
        m: &mut Module,
        ok: &mut bool,
    ) -> BTreeMap<String, usize> {
        let mut body_ix: BTreeMap<String, usize> = BTreeMap::new();
        let Some(list) = o
            .opt("bodies")
            .and_then(|b| self.array(b, &o.field("bodies")))
        else {
            return body_ix;
        };
        for (i, b) in list.iter().enumerate() {
            let bp = format!("{}[{i}]", o.field("bodies"));
            match self.body(b, &bp) {
                Some(body) => {
                    if body_ix.contains_key(&body.id) {
                        self.push(
                            b,
                            &bp,
                            Problem::Duplicate {
                                kind: "body",
                                name: body.id.clone(),
                                first: format!("module `{}`", m.id),
                            },
                        );
                    }
                    body_ix.insert(body.id.clone(), m.bodies.len());
                    m.bodies.push(body);
                }
                None => *ok = false,
            }
        }
        body_ix
    }

    /// The joints into `m`; a joint that is not valid clears `ok`, and once
    /// it is clear an unknown body is taken for a follow-on error.
    fn module_joints(
        &mut self,
        o: &Obj<'_>,
        m: &mut Module,
        body_ix: &BTreeMap<String, usize>,
        ok: &mut bool,
    ) {
        let Some(jv) = o.opt("joints") else {
            return;
        };
        if o.opt("bodies").is_none() {
            self.parse(jv, &o.field("joints"), "joints without any bodies");
        }
        if let Some(list) = self.array(jv, &o.field("joints")) {
            for (i, j) in list.iter().enumerate() {
                let jp = format!("{}[{i}]", o.field("joints"));
                match self.joint(j, &jp, body_ix, *ok) {
                    Some(joint) => m.joints.push(joint),
                    None => *ok = false,
                }
            }
        }
    }

    /// Connector and joint IDs unique within the module; joints form a tree
    /// over the bodies (one parent per child, no cycle).
    pub(super) fn module_structure(&mut self, m: &Module, v: &Value, path: &str) {
        let mut seen: Vec<&str> = Vec::new();
        for (_, c) in m.connectors() {
            if seen.contains(&c.id.as_str()) {
                self.diags.push(Diagnostic {
                    source: c.source.clone(),
                    problem: Problem::Duplicate {
                        kind: "connector",
                        name: c.id.clone(),
                        first: format!("module `{}`", m.id),
                    },
                });
            }
            seen.push(&c.id);
        }
        let mut parent = vec![None; m.bodies.len()];
        for j in &m.joints {
            if j.parent == j.child {
                self.diags.push(Diagnostic {
                    source: j.source.clone(),
                    problem: Problem::Structure {
                        message: format!("joint `{}`: parent and child are the same body", j.id),
                    },
                });
            } else if parent[j.child].is_some() {
                self.diags.push(Diagnostic {
                    source: j.source.clone(),
                    problem: Problem::Structure {
                        message: format!(
                            "joint `{}`: body `{}` is already the child of another joint",
                            j.id, m.bodies[j.child].id
                        ),
                    },
                });
            } else {
                parent[j.child] = Some(j.parent);
            }
        }
        // Bodies joined into one tree: n bodies, n - 1 joints, all connected.
        if !m.bodies.is_empty() && m.joints.len() + 1 != m.bodies.len() {
            self.parse(
                v,
                path,
                &format!(
                    "module `{}` has {} bodies and {} joints: its joints must join its bodies into one tree",
                    m.id,
                    m.bodies.len(),
                    m.joints.len()
                ),
            );
        }
    }

    /// Module IDs unique in the database, body IDs too (Timor keys them
    /// database-wide).
    pub(super) fn unique(&mut self, db: &ModuleDb) {
        let mut modules: BTreeMap<&str, &Source> = BTreeMap::new();
        let mut bodies: BTreeMap<&str, &Source> = BTreeMap::new();
        for m in &db.modules {
            if let Some(first) = modules.insert(&m.id, &m.source) {
                self.diags.push(Diagnostic {
                    source: m.source.clone(),
                    problem: Problem::Duplicate {
                        kind: "module",
                        name: m.id.clone(),
                        first: first.to_string(),
                    },
                });
            }
            for b in &m.bodies {
                if let Some(first) = bodies.insert(&b.id, &b.source)
                    && first.field.split(".bodies").next() != b.source.field.split(".bodies").next()
                {
                    self.diags.push(Diagnostic {
                        source: b.source.clone(),
                        problem: Problem::Duplicate {
                            kind: "body",
                            name: b.id.clone(),
                            first: first.to_string(),
                        },
                    });
                }
            }
        }
    }
}
