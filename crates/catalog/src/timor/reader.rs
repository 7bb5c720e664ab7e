//! The reader: typed access to the JSON values, collecting every problem
//! with its file, line, column and field.

use super::json::{Kind, Value};
use super::module::ModuleDb;
use crate::error::{Diagnostic, Error, Problem, Source};
use nalgebra::{Matrix3, Matrix4, Vector3};
use std::path::{Path, PathBuf};

/// An object's members, with the value it came from.
pub(super) struct Obj<'v> {
    pub(super) at: &'v Value,
    pub(super) members: &'v [(String, Value)],
    pub(super) path: String,
}

impl<'v> Obj<'v> {
    pub(super) fn opt(&self, key: &str) -> Option<&'v Value> {
        self.members.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    pub(super) fn req(&self, r: &mut Reader<'_>, key: &str) -> Option<&'v Value> {
        let v = self.opt(key);
        if v.is_none() {
            r.parse(self.at, &self.path, &format!("missing field `{key}`"));
        }
        v
    }

    pub(super) fn field(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }
}

/// Reads one database: the values' problems go to `diags`, all of them
/// reported at once.
pub(super) struct Reader<'a> {
    pub(super) file: &'a Path,
    pub(super) dir: PathBuf,
    pub(super) diags: Vec<Diagnostic>,
}

/// How far a pose's rotation may be from orthonormal (Timor writes
/// rotations rounded to 1e-16, and hand-written ones to a few digits).
const ROTATION_TOLERANCE: f64 = 1e-6;

impl Reader<'_> {
    pub(super) fn finish(self, db: ModuleDb) -> Result<ModuleDb, Error> {
        if self.diags.is_empty() {
            Ok(db)
        } else {
            Err(Error::Invalid {
                diagnostics: self.diags,
            })
        }
    }

    pub(super) fn src(&self, line: usize, column: usize, field: &str) -> Source {
        Source {
            file: self.file.to_path_buf(),
            line,
            column,
            field: field.to_owned(),
        }
    }

    pub(super) fn at(&self, v: &Value, field: &str) -> Source {
        self.src(v.line, v.column, field)
    }

    pub(super) fn push(&mut self, v: &Value, field: &str, problem: Problem) {
        let source = self.at(v, field);
        self.diags.push(Diagnostic { source, problem });
    }

    pub(super) fn parse(&mut self, v: &Value, field: &str, message: &str) {
        self.push(
            v,
            field,
            Problem::Parse {
                message: message.to_owned(),
            },
        );
    }

    pub(super) fn invalid(&mut self, v: &Value, field: &str, value: &str, expected: &'static str) {
        self.push(
            v,
            field,
            Problem::InvalidValue {
                value: value.to_owned(),
                expected,
            },
        );
    }

    pub(super) fn wrong_type(&mut self, v: &Value, field: &str, expected: &str) {
        let message = format!("expected {expected}, found {}", v.kind.name());
        self.parse(v, field, &message);
    }

    /// An object whose every member is one of `known`.
    pub(super) fn object<'v>(
        &mut self,
        v: &'v Value,
        path: &str,
        known: &[&str],
    ) -> Option<Obj<'v>> {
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

    pub(super) fn array<'v>(&mut self, v: &'v Value, field: &str) -> Option<&'v [Value]> {
        match &v.kind {
            Kind::Array(a) => Some(a),
            _ => {
                self.wrong_type(v, field, "an array");
                None
            }
        }
    }

    pub(super) fn string(&mut self, v: &Value, field: &str) -> Option<String> {
        match &v.kind {
            Kind::String(s) => Some(s.clone()),
            _ => {
                self.wrong_type(v, field, "a string");
                None
            }
        }
    }

    /// An ID: a string, or a number as Timor's `str()` turns it into one.
    pub(super) fn id(&mut self, v: &Value, field: &str) -> Option<String> {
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

    pub(super) fn strings(&mut self, v: &Value, field: &str) -> Vec<String> {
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
    pub(super) fn number(&mut self, v: &Value, field: &str) -> Option<f64> {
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

    pub(super) fn finite(&mut self, v: &Value, field: &str) -> Option<f64> {
        let x = self.number(v, field)?;
        if x.is_finite() {
            Some(x)
        } else {
            self.push(v, field, Problem::NotFinite { value: x });
            None
        }
    }

    pub(super) fn non_negative(&mut self, v: &Value, field: &str, finite: bool) -> Option<f64> {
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

    pub(super) fn positive(&mut self, v: &Value, field: &str) -> Option<f64> {
        let x = self.finite(v, field)?;
        if x <= 0.0 {
            self.push(v, field, Problem::NotPositive { value: x });
            return None;
        }
        Some(x)
    }

    /// `n` finite numbers.
    pub(super) fn numbers(&mut self, v: &Value, field: &str, n: usize) -> Option<Vec<f64>> {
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

    pub(super) fn vector3(&mut self, v: &Value, field: &str) -> Option<Vector3<f64>> {
        self.numbers(v, field, 3)
            .map(|x| Vector3::new(x[0], x[1], x[2]))
    }

    /// A 3 x 3 matrix given as rows.
    pub(super) fn matrix3(&mut self, v: &Value, field: &str) -> Option<Matrix3<f64>> {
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
    pub(super) fn pose(&mut self, v: &Value, field: &str) -> Option<Matrix4<f64>> {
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
}
