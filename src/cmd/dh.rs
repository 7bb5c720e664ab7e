//! `mrr dh`: an assembly's DH table, standard or modified.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::AssemblyArg;
use crate::output::{Matrix4, Table, emit, matrix, rows, snap};
use mrr_catalog::Catalog;
use mrr_kinematics::{Convention, DhTable};
use mrr_report::Rounded;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Modified (Craig) DH instead of standard DH.
    #[arg(long)]
    pub modified: bool,
}

#[derive(Debug, Serialize)]
pub struct DhRowDoc {
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    pub theta_offset: f64,
}

#[derive(Debug, Serialize)]
pub struct DhDoc {
    pub assembly: String,
    pub convention: &'static str,
    pub rows: Vec<DhRowDoc>,
    pub base: Matrix4,
    pub tool: Matrix4,
    #[serde(skip)]
    pub modified: bool,
}

impl Table for DhDoc {
    fn table(&self) -> String {
        let mut s = format!("{}: {} DH (", self.assembly, self.convention);
        let (row, ah, alh) = if self.modified {
            (
                "row i: Rx(alpha_i-1) Tx(a_i-1) Rz(theta_i) Tz(d_i), theta_i = q_i + theta_offset_i)\n",
                "a_i-1 (m)",
                "alpha_i-1 (deg)",
            )
        } else {
            (
                "row i: Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_i = q_i + theta_offset_i)\n",
                "a (m)",
                "alpha (deg)",
            )
        };
        s.push_str(row);
        let _ = writeln!(
            s,
            "{:>5} {:>12} {:>16} {:>12} {:>18}",
            "joint", ah, alh, "d (m)", "theta_offset (deg)"
        );
        for (i, r) in self.rows.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:>5} {:>12.6} {:>16.3} {:>12.6} {:>18.3}",
                i + 1,
                Rounded(r.a),
                Rounded(r.alpha.to_degrees()),
                Rounded(r.d),
                Rounded(r.theta_offset.to_degrees())
            );
        }
        matrix(&mut s, "base (frame 0 in the root frame)", &self.base);
        matrix(&mut s, "tool (tool centre point in frame n)", &self.tool);
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (asm, model) = a.assembly.model(cat)?;
    let mut table = DhTable::standard(&model);
    if a.modified {
        table = table.to_modified();
    }
    emit(
        g.format,
        &DhDoc {
            assembly: asm.id,
            convention: table.convention.as_str(),
            modified: table.convention == Convention::Modified,
            rows: table
                .rows
                .iter()
                .map(|r| DhRowDoc {
                    a: snap(r.a),
                    alpha: snap(r.alpha),
                    d: snap(r.d),
                    theta_offset: snap(r.theta_offset),
                })
                .collect(),
            base: rows(&table.base),
            tool: rows(&table.tool),
        },
    )
}
