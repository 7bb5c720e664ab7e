//! From the raw schema to the typed catalog: unit conversion, range checks
//! and cross references, collecting every problem with its position.

//!
//! One file per thing converted: [`value`] (scalars, vectors, ranges,
//! frames), [`shape`], [`port`], [`joint`], [`link`], [`layout`],
//! [`assembly`] and [`task`]; [`merge`] adds a file's entries to the
//! catalog, and [`check`] holds the cross references over
//! the merged catalog.

mod assembly;
mod check;
mod joint;
mod layout;
mod link;
mod merge;
mod port;
mod shape;
mod task;
mod value;

pub(crate) use check::{Unread, cross_check};

use crate::error::{Diagnostic, Problem, Source};
use crate::locate::Locator;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::path::Path;

/// Millimetres to metres.
const MM: f64 = 1e-3;
/// Revolutions per minute to radians per second.
const RPM: f64 = std::f64::consts::PI / 30.0;

/// Validation context of one file.
pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub loc: &'a Locator,
    pub diags: &'a mut Vec<Diagnostic>,
}

impl Ctx<'_> {
    pub fn at(&self, field: &str) -> Source {
        let pos = self.loc.find(field).unwrap_or_default();
        Source {
            file: self.file.to_path_buf(),
            line: pos.line,
            column: pos.column,
            field: field.to_owned(),
        }
    }

    pub fn err(&mut self, field: &str, problem: Problem) {
        let source = self.at(field);
        self.diags.push(Diagnostic { source, problem });
    }
}

/// A frame with origin `o`, z axis `z` and x axis `x` (made orthogonal to z).
pub fn frame_from(o: Vector3<f64>, z: Vector3<f64>, x: Vector3<f64>) -> Isometry3<f64> {
    let x = (x - z * z.dot(&x))
        .try_normalize(1e-12)
        .unwrap_or_else(|| z.cross(&Vector3::x()).normalize());
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        Translation3::from(o),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// A diagnostic at `source`, its field replaced by `field` when given.
fn push(diags: &mut Vec<Diagnostic>, source: &Source, field: Option<&str>, problem: Problem) {
    let mut source = source.clone();
    if let Some(f) = field {
        source.field = f.to_owned();
    }
    diags.push(Diagnostic { source, problem });
}
