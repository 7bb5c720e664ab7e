//! Timor-python's module databases (`modules.json`, the format of the CoBRA
//! benchmark): modules of bodies (mass, inertia, centre of mass, collision
//! and visual geometry), connectors (pose, gender, type, size) and joints
//! (revolute, prismatic or fixed, between two bodies of a module).
//!
//! A database is read as Timor reads it: every field of the schema is taken,
//! the bare `Infinity` Python writes is a number, mesh files are relative to
//! the database's folder. Every problem names its file, line, column and
//! field (`modules[3].bodies[0].mass`), and all of them are reported at once.

mod export;
mod json;

pub use export::{from_catalog, to_json, variant_id};

use crate::error::{Diagnostic, Error, Problem, Source};
use json::{Kind, Value};
use nalgebra::{Matrix3, Matrix4, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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

/// A rigid body of a module.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Unique within the database.
    pub id: String,
    /// kg.
    pub mass: f64,
    /// Inertia about the centre of mass in the body's axes, kg m^2 (as
    /// pinocchio's `Inertia(mass, r_com, inertia)` takes it).
    pub inertia: Matrix3<f64>,
    /// Centre of mass in the body frame, m.
    pub r_com: Vector3<f64>,
    /// Connectors.
    pub connectors: Vec<Connector>,
    /// Collision geometry.
    pub collision: Vec<Geometry>,
    /// Visual geometry.
    pub visual: Vec<Geometry>,
    /// Where it is defined.
    pub source: Source,
}

/// How a joint moves its child body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// About the joint frame's z (also `continuous`, `revolute_active`).
    Revolute,
    /// Along the joint frame's z (also `prismatic_active`).
    Prismatic,
    /// Rigid.
    Fixed,
}

impl JointType {
    /// The name Timor writes.
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
        }
    }
}

/// A joint between two bodies of one module.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique within its module.
    pub id: String,
    /// Type.
    pub kind: JointType,
    /// Index of the parent body in the module's `bodies`.
    pub parent: usize,
    /// Index of the child body.
    pub child: usize,
    /// The joint frame in the parent body's frame (`poseParent`).
    pub parent_pose: Matrix4<f64>,
    /// The child body's frame in the joint frame (`poseChild`).
    pub child_pose: Matrix4<f64>,
    /// Lower position limit, rad or m (may be -inf).
    pub lower: f64,
    /// Upper position limit, rad or m (may be inf).
    pub upper: f64,
    /// Velocity limit, rad/s or m/s (may be inf).
    pub velocity: f64,
    /// Acceleration limit (may be inf).
    pub acceleration: f64,
    /// Peak torque or force, N m or N (may be inf).
    pub peak_torque: f64,
    /// Gear ratio, input over output speed.
    pub gear_ratio: f64,
    /// Motor (rotor) inertia, kg m^2.
    pub motor_inertia: f64,
    /// Coulomb friction, N m.
    pub friction_coulomb: f64,
    /// Viscous friction, N m s/rad.
    pub friction_viscous: f64,
    /// Where it is defined.
    pub source: Source,
}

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

/// Whether `text` is a Timor module database rather than YAML: a JSON
/// object with a `modules` array, or a JSON array of modules.
pub fn is_module_db(text: &str) -> bool {
    let t = text.trim_start();
    (t.starts_with('{') && t.contains("\"modules\""))
        || (t.starts_with('[') && t.contains("\"header\""))
}

/// The database file a path names: the file itself, or `modules.json` in
/// the folder, when its content is a Timor database.
pub fn locate(path: &Path) -> Option<PathBuf> {
    let file = if path.is_dir() {
        path.join("modules.json")
    } else {
        path.to_path_buf()
    };
    if !file.is_file() {
        return None;
    }
    // Only the head is needed to tell JSON from YAML.
    let text = std::fs::read_to_string(&file).ok()?;
    is_module_db(&text).then_some(file)
}

/// The largest database read, bytes (IMPROV's is 0.1 MB).
pub const MAX_DB_BYTES: usize = 64 << 20;

/// Read a database file.
pub fn load(file: &Path) -> Result<ModuleDb, Error> {
    let text = std::fs::read_to_string(file).map_err(|source| Error::Io {
        path: file.to_path_buf(),
        source,
    })?;
    load_text(file, &text)
}

/// Read a database from its text; `file` names it in messages and anchors
/// mesh paths. Never panics, for any text.
pub fn load_text(file: &Path, text: &str) -> Result<ModuleDb, Error> {
    let mut r = Reader {
        file,
        dir: file.parent().unwrap_or(Path::new("")).to_path_buf(),
        diags: Vec::new(),
    };
    let name = r
        .dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut db = ModuleDb {
        file: file.to_path_buf(),
        name,
        ignore_collisions: None,
        modules: Vec::new(),
    };
    if text.len() > MAX_DB_BYTES {
        r.diags.push(Diagnostic {
            source: r.src(1, 1, ""),
            problem: Problem::TooLarge {
                bytes: text.len(),
                max: MAX_DB_BYTES,
            },
        });
        return r.finish(db);
    }
    let root = match json::parse(text) {
        Ok(v) => v,
        Err(e) => {
            r.diags.push(Diagnostic {
                source: r.src(e.line, e.column, ""),
                problem: Problem::Parse { message: e.message },
            });
            return r.finish(db);
        }
    };
    let modules = match &root.kind {
        Kind::Array(_) => Some(&root),
        Kind::Object(_) => {
            let m = r.object(&root, "", &["modules", "ignore_collisions", "name"]);
            db.ignore_collisions = m
                .as_ref()
                .and_then(|m| m.opt("ignore_collisions"))
                .and_then(|v| r.string(v, "ignore_collisions"));
            if let Some(v) = &db.ignore_collisions
                && !matches!(v.as_str(), "rigid" | "via_joint" | "rigid_via_joint")
            {
                let at = m.as_ref().and_then(|m| m.opt("ignore_collisions"));
                r.invalid(
                    at.unwrap_or(&root),
                    "ignore_collisions",
                    v,
                    "`rigid`, `via_joint` or `rigid_via_joint`",
                );
            }
            m.and_then(|m| m.req(&mut r, "modules"))
        }
        _ => {
            r.parse(
                &root,
                "",
                "expected an object with `modules`, or an array of modules",
            );
            None
        }
    };
    if let Some(list) = modules.and_then(|v| r.array(v, "modules")) {
        for (i, v) in list.iter().enumerate() {
            if let Some(m) = r.module(v, &format!("modules[{i}]")) {
                db.modules.push(m);
            }
        }
    }
    r.unique(&db);
    r.finish(db)
}

/// An object's members, with the value it came from.
struct Obj<'v> {
    at: &'v Value,
    members: &'v [(String, Value)],
    path: String,
}

impl<'v> Obj<'v> {
    fn opt(&self, key: &str) -> Option<&'v Value> {
        self.members.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    fn req(&self, r: &mut Reader<'_>, key: &str) -> Option<&'v Value> {
        let v = self.opt(key);
        if v.is_none() {
            r.parse(self.at, &self.path, &format!("missing field `{key}`"));
        }
        v
    }

    fn field(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }
}

struct Reader<'a> {
    file: &'a Path,
    dir: PathBuf,
    diags: Vec<Diagnostic>,
}

/// How far a pose's rotation may be from orthonormal (Timor writes
/// rotations rounded to 1e-16, and hand-written ones to a few digits).
const ROTATION_TOLERANCE: f64 = 1e-6;

impl Reader<'_> {
    fn finish(self, db: ModuleDb) -> Result<ModuleDb, Error> {
        if self.diags.is_empty() {
            Ok(db)
        } else {
            Err(Error::Invalid {
                diagnostics: self.diags,
            })
        }
    }

    fn src(&self, line: usize, column: usize, field: &str) -> Source {
        Source {
            file: self.file.to_path_buf(),
            line,
            column,
            field: field.to_owned(),
        }
    }

    fn at(&self, v: &Value, field: &str) -> Source {
        self.src(v.line, v.column, field)
    }

    fn push(&mut self, v: &Value, field: &str, problem: Problem) {
        let source = self.at(v, field);
        self.diags.push(Diagnostic { source, problem });
    }

    fn parse(&mut self, v: &Value, field: &str, message: &str) {
        self.push(
            v,
            field,
            Problem::Parse {
                message: message.to_owned(),
            },
        );
    }

    fn invalid(&mut self, v: &Value, field: &str, value: &str, expected: &'static str) {
        self.push(
            v,
            field,
            Problem::InvalidValue {
                value: value.to_owned(),
                expected,
            },
        );
    }

    fn wrong_type(&mut self, v: &Value, field: &str, expected: &str) {
        let message = format!("expected {expected}, found {}", v.kind.name());
        self.parse(v, field, &message);
    }

    /// An object whose every member is one of `known`.
    fn object<'v>(&mut self, v: &'v Value, path: &str, known: &[&str]) -> Option<Obj<'v>> {
        let Kind::Object(members) = &v.kind else {
            self.wrong_type(v, path, "an object");
            return None;
        };
        for (i, (k, mv)) in members.iter().enumerate() {
            let field = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            if !known.contains(&k.as_str()) {
                let message = format!(
                    "unknown field `{k}`, expected one of {}",
                    known
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                self.parse(mv, &field, &message);
            } else if members[..i].iter().any(|(k2, _)| k2 == k) {
                self.parse(mv, &field, &format!("duplicate field `{k}`"));
            }
        }
        Some(Obj {
            at: v,
            members,
            path: path.to_owned(),
        })
    }

    fn array<'v>(&mut self, v: &'v Value, field: &str) -> Option<&'v [Value]> {
        match &v.kind {
            Kind::Array(a) => Some(a),
            _ => {
                self.wrong_type(v, field, "an array");
                None
            }
        }
    }

    fn string(&mut self, v: &Value, field: &str) -> Option<String> {
        match &v.kind {
            Kind::String(s) => Some(s.clone()),
            _ => {
                self.wrong_type(v, field, "a string");
                None
            }
        }
    }

    /// An ID: a string, or a number as Timor's `str()` turns it into one.
    fn id(&mut self, v: &Value, field: &str) -> Option<String> {
        match &v.kind {
            Kind::String(s) if !s.is_empty() => Some(s.clone()),
            Kind::String(_) => {
                self.parse(v, field, "an ID must not be empty");
                None
            }
            Kind::Number(x) if x.fract() == 0.0 && x.abs() < 1e15 => Some(format!("{x}")),
            _ => {
                self.wrong_type(v, field, "a string ID");
                None
            }
        }
    }

    fn strings(&mut self, v: &Value, field: &str) -> Vec<String> {
        match &v.kind {
            Kind::String(s) => vec![s.clone()],
            Kind::Array(items) => items
                .iter()
                .enumerate()
                .filter_map(|(i, x)| self.string(x, &format!("{field}[{i}]")))
                .collect(),
            _ => {
                self.wrong_type(v, field, "a string or an array of strings");
                Vec::new()
            }
        }
    }

    /// Any number, infinities included (not NaN).
    fn number(&mut self, v: &Value, field: &str) -> Option<f64> {
        match v.kind {
            Kind::Number(x) if x.is_nan() => {
                self.push(v, field, Problem::NotFinite { value: x });
                None
            }
            Kind::Number(x) => Some(x),
            _ => {
                self.wrong_type(v, field, "a number");
                None
            }
        }
    }

    fn finite(&mut self, v: &Value, field: &str) -> Option<f64> {
        let x = self.number(v, field)?;
        if x.is_finite() {
            Some(x)
        } else {
            self.push(v, field, Problem::NotFinite { value: x });
            None
        }
    }

    fn non_negative(&mut self, v: &Value, field: &str, finite: bool) -> Option<f64> {
        let x = if finite {
            self.finite(v, field)?
        } else {
            self.number(v, field)?
        };
        if x < 0.0 {
            self.push(v, field, Problem::Negative { value: x });
            return None;
        }
        Some(x)
    }

    fn positive(&mut self, v: &Value, field: &str) -> Option<f64> {
        let x = self.finite(v, field)?;
        if x <= 0.0 {
            self.push(v, field, Problem::NotPositive { value: x });
            return None;
        }
        Some(x)
    }

    /// `n` finite numbers.
    fn numbers(&mut self, v: &Value, field: &str, n: usize) -> Option<Vec<f64>> {
        let items = self.array(v, field)?;
        if items.len() != n {
            self.push(
                v,
                field,
                Problem::WrongLength {
                    expected: n,
                    found: items.len(),
                },
            );
            return None;
        }
        let mut out = Vec::with_capacity(n);
        let mut ok = true;
        for (i, x) in items.iter().enumerate() {
            match self.finite(x, &format!("{field}[{i}]")) {
                Some(x) => out.push(x),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn vector3(&mut self, v: &Value, field: &str) -> Option<Vector3<f64>> {
        self.numbers(v, field, 3)
            .map(|x| Vector3::new(x[0], x[1], x[2]))
    }

    /// A 3 x 3 matrix given as rows.
    fn matrix3(&mut self, v: &Value, field: &str) -> Option<Matrix3<f64>> {
        let rows = self.array(v, field)?;
        if rows.len() != 3 {
            self.push(
                v,
                field,
                Problem::WrongLength {
                    expected: 3,
                    found: rows.len(),
                },
            );
            return None;
        }
        let mut m = Matrix3::zeros();
        let mut ok = true;
        for (i, row) in rows.iter().enumerate() {
            match self.numbers(row, &format!("{field}[{i}]"), 3) {
                Some(r) => {
                    for (j, x) in r.into_iter().enumerate() {
                        m[(i, j)] = x;
                    }
                }
                None => ok = false,
            }
        }
        ok.then_some(m)
    }

    /// A homogeneous rigid transform given as four rows.
    fn pose(&mut self, v: &Value, field: &str) -> Option<Matrix4<f64>> {
        let rows = self.array(v, field)?;
        if rows.len() != 4 {
            self.push(
                v,
                field,
                Problem::WrongLength {
                    expected: 4,
                    found: rows.len(),
                },
            );
            return None;
        }
        let mut m = Matrix4::zeros();
        let mut ok = true;
        for (i, row) in rows.iter().enumerate() {
            match self.numbers(row, &format!("{field}[{i}]"), 4) {
                Some(r) => {
                    for (j, x) in r.into_iter().enumerate() {
                        m[(i, j)] = x;
                    }
                }
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let off = (r.transpose() * r - Matrix3::identity()).abs().max();
        let last = m.row(3) - nalgebra::RowVector4::new(0.0, 0.0, 0.0, 1.0);
        if off > ROTATION_TOLERANCE || r.determinant() < 0.0 || last.abs().max() > 0.0 {
            self.parse(
                v,
                field,
                "not a rigid transform: the rotation must be orthonormal (1e-6) with determinant +1, the last row [0, 0, 0, 1]",
            );
            return None;
        }
        Some(m)
    }

    fn module(&mut self, v: &Value, path: &str) -> Option<Module> {
        let o = self.object(v, path, &["header", "bodies", "joints"])?;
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
        let mut ok = true;
        if let Some(h) = &h {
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
        } else {
            ok = false;
        }
        let mut body_ix: BTreeMap<String, usize> = BTreeMap::new();
        if let Some(list) = o
            .opt("bodies")
            .and_then(|b| self.array(b, &o.field("bodies")))
        {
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
                    None => ok = false,
                }
            }
        }
        if let Some(jv) = o.opt("joints") {
            if o.opt("bodies").is_none() {
                self.parse(jv, &o.field("joints"), "joints without any bodies");
            }
            if let Some(list) = self.array(jv, &o.field("joints")) {
                for (i, j) in list.iter().enumerate() {
                    let jp = format!("{}[{i}]", o.field("joints"));
                    match self.joint(j, &jp, &body_ix, ok) {
                        Some(joint) => m.joints.push(joint),
                        None => ok = false,
                    }
                }
            }
        }
        if ok {
            self.module_structure(&m, v, path);
        }
        ok.then_some(m)
    }

    /// Connector and joint IDs unique within the module; joints form a tree
    /// over the bodies (one parent per child, no cycle).
    fn module_structure(&mut self, m: &Module, v: &Value, path: &str) {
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

    fn body(&mut self, v: &Value, path: &str) -> Option<Body> {
        let o = self.object(
            v,
            path,
            &[
                "ID",
                "mass",
                "inertia",
                "r_com",
                "connectors",
                "collision",
                "visual",
            ],
        )?;
        let id = o.req(self, "ID").and_then(|x| self.id(x, &o.field("ID")));
        let mass = o
            .req(self, "mass")
            .and_then(|x| self.non_negative(x, &o.field("mass"), true));
        let inertia = o
            .req(self, "inertia")
            .and_then(|x| self.matrix3(x, &o.field("inertia")));
        if let (Some(i), Some(x)) = (inertia, o.opt("inertia")) {
            let sym = (i - i.transpose()).abs().max();
            let eig = nalgebra::SymmetricEigen::new((i + i.transpose()) / 2.0).eigenvalues;
            let tol = 1e-9 * i.abs().max().max(1e-12);
            if sym > tol || eig.min() < -tol {
                self.parse(
                    x,
                    &o.field("inertia"),
                    "an inertia tensor must be symmetric and positive semi-definite",
                );
            }
        }
        let r_com = o
            .req(self, "r_com")
            .and_then(|x| self.vector3(x, &o.field("r_com")));
        let mut connectors = Vec::new();
        let mut ok = true;
        if let Some(list) = o
            .opt("connectors")
            .and_then(|x| self.array(x, &o.field("connectors")))
        {
            for (i, c) in list.iter().enumerate() {
                match self.connector(c, &format!("{}[{i}]", o.field("connectors"))) {
                    Some(c) => connectors.push(c),
                    None => ok = false,
                }
            }
        }
        let mut geometry = |r: &mut Self, key: &str| -> Vec<Geometry> {
            let mut out = Vec::new();
            let Some(x) = o.opt(key) else {
                return out;
            };
            let field = o.field(key);
            // Timor takes one geometry or a list of them.
            let items: Vec<(&Value, String)> = match &x.kind {
                Kind::Array(items) => items
                    .iter()
                    .enumerate()
                    .map(|(i, g)| (g, format!("{field}[{i}]")))
                    .collect(),
                _ => vec![(x, field)],
            };
            for (g, gp) in items {
                match r.geometry(g, &gp) {
                    Some(g) => out.push(g),
                    None => ok = false,
                }
            }
            out
        };
        let collision = geometry(self, "collision");
        let visual = geometry(self, "visual");
        Some(Body {
            id: id?,
            mass: mass?,
            inertia: inertia?,
            r_com: r_com?,
            connectors,
            collision,
            visual,
            source: self.at(v, path),
        })
        .filter(|_| ok)
    }

    fn connector(&mut self, v: &Value, path: &str) -> Option<Connector> {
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

    fn geometry(&mut self, v: &Value, path: &str) -> Option<Geometry> {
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

    fn shape(&mut self, kind: &str, p: &Obj<'_>) -> Option<GeometryShape> {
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

    fn joint(
        &mut self,
        v: &Value,
        path: &str,
        bodies: &BTreeMap<String, usize>,
        bodies_ok: bool,
    ) -> Option<Joint> {
        let o = self.object(
            v,
            path,
            &[
                "ID",
                "parent",
                "child",
                "type",
                "passive",
                "poseParent",
                "poseChild",
                "limits",
                "gearRatio",
                "motorInertia",
                "frictionCoulomb",
                "frictionViscous",
            ],
        )?;
        let id = o.req(self, "ID").and_then(|x| self.id(x, &o.field("ID")));
        let body = |r: &mut Self, key: &str| -> Option<usize> {
            let x = o.req(r, key)?;
            let name = r.id(x, &o.field(key))?;
            match bodies.get(&name) {
                Some(&i) => Some(i),
                None if !bodies_ok => None, // a follow-on of the body's own error
                None => {
                    r.parse(
                        x,
                        &o.field(key),
                        &format!("no body `{name}` in this module"),
                    );
                    None
                }
            }
        };
        let parent = body(self, "parent");
        let child = body(self, "child");
        let kind = o.req(self, "type").and_then(|x| {
            let s = self.string(x, &o.field("type"))?;
            match s.as_str() {
                "revolute" | "continuous" | "revolute_active" => Some(JointType::Revolute),
                "prismatic" | "prismatic_active" => Some(JointType::Prismatic),
                "fixed" => Some(JointType::Fixed),
                other => {
                    self.invalid(
                        x,
                        &o.field("type"),
                        other,
                        "`revolute`, `prismatic` or `fixed`",
                    );
                    None
                }
            }
        });
        if let Some(x) = o.opt("passive") {
            let passive = match &x.kind {
                Kind::Bool(b) => *b,
                Kind::String(s) => s == "True" || s == "true",
                _ => false,
            };
            if passive {
                self.parse(
                    x,
                    &o.field("passive"),
                    "passive joints are not supported (Timor refuses them too)",
                );
            }
        }
        let pose = |r: &mut Self, key: &str| match o.opt(key) {
            Some(x) => r.pose(x, &o.field(key)),
            None => Some(Matrix4::identity()),
        };
        let parent_pose = pose(self, "poseParent");
        let child_pose = pose(self, "poseChild");
        let mut joint = Joint {
            id: String::new(),
            kind: JointType::Fixed,
            parent: 0,
            child: 0,
            parent_pose: Matrix4::identity(),
            child_pose: Matrix4::identity(),
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            acceleration: f64::INFINITY,
            peak_torque: f64::INFINITY,
            gear_ratio: 1.0,
            motor_inertia: 0.0,
            friction_coulomb: 0.0,
            friction_viscous: 0.0,
            source: self.at(v, path),
        };
        let mut ok = true;
        if let Some(lv) = o.req(self, "limits") {
            let lf = o.field("limits");
            if let Some(l) = self.object(
                lv,
                &lf,
                &[
                    "positionLower",
                    "positionUpper",
                    "lower",
                    "upper",
                    "peakTorque",
                    "velocity",
                    "acceleration",
                ],
            ) {
                let bound = |r: &mut Self, keys: [&str; 2]| -> Option<f64> {
                    match keys.iter().find_map(|k| l.opt(k).map(|v| (k, v))) {
                        Some((k, v)) => r.number(v, &l.field(k)),
                        None => {
                            r.parse(lv, &lf, &format!("missing field `{}`", keys[0]));
                            None
                        }
                    }
                };
                match (
                    bound(self, ["positionLower", "lower"]),
                    bound(self, ["positionUpper", "upper"]),
                ) {
                    (Some(lo), Some(hi)) if lo < hi => (joint.lower, joint.upper) = (lo, hi),
                    (Some(lo), Some(hi)) => {
                        self.push(
                            lv,
                            &lf,
                            Problem::EmptyRange {
                                lower: lo,
                                upper: hi,
                            },
                        );
                        ok = false;
                    }
                    _ => ok = false,
                }
                for (key, out) in [
                    ("peakTorque", &mut joint.peak_torque),
                    ("velocity", &mut joint.velocity),
                    ("acceleration", &mut joint.acceleration),
                ] {
                    if let Some(x) = l.opt(key) {
                        match self.positive_or_inf(x, &l.field(key)) {
                            Some(val) => *out = val,
                            None => ok = false,
                        }
                    }
                }
            } else {
                ok = false;
            }
        }
        if let Some(x) = o.opt("gearRatio") {
            match self.positive(x, &o.field("gearRatio")) {
                Some(g) => joint.gear_ratio = g,
                None => ok = false,
            }
        }
        for (key, out) in [
            ("motorInertia", &mut joint.motor_inertia),
            ("frictionCoulomb", &mut joint.friction_coulomb),
            ("frictionViscous", &mut joint.friction_viscous),
        ] {
            if let Some(x) = o.opt(key) {
                match self.non_negative(x, &o.field(key), true) {
                    Some(val) => *out = val,
                    None => ok = false,
                }
            }
        }
        joint.id = id?;
        joint.kind = kind?;
        joint.parent = parent?;
        joint.child = child?;
        joint.parent_pose = parent_pose?;
        joint.child_pose = child_pose?;
        ok.then_some(joint)
    }

    fn positive_or_inf(&mut self, v: &Value, field: &str) -> Option<f64> {
        let x = self.number(v, field)?;
        if x <= 0.0 {
            self.push(v, field, Problem::NotPositive { value: x });
            return None;
        }
        Some(x)
    }

    /// Module IDs unique in the database, body IDs too (Timor keys them
    /// database-wide).
    fn unique(&mut self, db: &ModuleDb) {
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
