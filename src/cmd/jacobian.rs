//! `mrr jacobian`: the 6 x n geometric Jacobian at the tool.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::AtJoints;
use crate::output::{Table, emit, snap};
use mrr_catalog::Catalog;
use mrr_report::Rounded;
use nalgebra::Matrix6xX;
use serde::Serialize;
use std::fmt::Write as _;

/// `--assembly` and `--q`.
pub type Args = AtJoints;

#[derive(Debug, Serialize)]
pub struct JacobianDoc {
    pub assembly: String,
    pub q: Vec<f64>,
    pub jacobian: Vec<Vec<f64>>,
}

impl Table for JacobianDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{} at q = {:?} rad (rows vx vy vz wx wy wz)\n",
            self.assembly, self.q
        );
        for row in &self.jacobian {
            for x in row {
                let _ = write!(s, " {:>10.6}", Rounded(*x));
            }
            s.push('\n');
        }
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (id, _, model) = a.assembly.id_and_model(cat)?;
    let q = a.q.values(&model)?;
    let mut jac = Matrix6xX::zeros(model.dof());
    model.jacobian(&q, &mut jac);
    let rows = (0..6)
        .map(|r| (0..model.dof()).map(|c| snap(jac[(r, c)])).collect())
        .collect();
    emit(
        g.format,
        &JacobianDoc {
            assembly: id,
            q,
            jacobian: rows,
        },
    )
}
