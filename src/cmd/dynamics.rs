//! `mrr dynamics`: rigid-body dynamics at one state.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, NumberList, payload, per_joint_or_zero};
use crate::output::{Table, emit, snap};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_dynamics::Rigid;
use mrr_report::Rounded;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Joint angles, comma separated (radians; degrees with --deg).
    #[arg(long, value_name = "Q1,...", allow_hyphen_values = true)]
    pub q: NumberList,
    /// Joint velocities (rad/s; deg/s with --deg); zero if absent.
    #[arg(long, value_name = "QD1,...", allow_hyphen_values = true)]
    pub qd: Option<NumberList>,
    /// Joint accelerations (rad/s^2; deg/s^2 with --deg); zero if absent.
    #[arg(long, value_name = "QDD1,...", allow_hyphen_values = true)]
    pub qdd: Option<NumberList>,
    /// Read angles and their rates in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Accept joint angles outside the joint ranges.
    #[arg(long)]
    pub ignore_limits: bool,
    /// Point-mass payload at the tool centre point, kg.
    #[arg(
        long,
        value_name = "KG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub payload: f64,
}

#[derive(Debug, Serialize)]
pub struct DynamicsDoc {
    pub assembly: String,
    pub payload_kg: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub mass_matrix: Vec<Vec<f64>>,
    pub tau: Vec<f64>,
    pub gravity: Vec<f64>,
    pub coriolis: Vec<f64>,
}

impl Table for DynamicsDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{} with a {} kg payload; gravity along -z of the root frame\n",
            self.assembly, self.payload_kg
        );
        let row = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{:>12.5}", Rounded(*x)))
                .collect::<String>()
        };
        let _ = writeln!(s, "q (rad)          {}", row(&self.q));
        let _ = writeln!(s, "qd (rad/s)       {}", row(&self.qd));
        let _ = writeln!(s, "qdd (rad/s^2)    {}", row(&self.qdd));
        let _ = writeln!(s, "tau (N m)        {}", row(&self.tau));
        let _ = writeln!(s, "gravity (N m)    {}", row(&self.gravity));
        let _ = writeln!(s, "coriolis (N m)   {}", row(&self.coriolis));
        s.push_str("mass matrix (kg m^2):\n");
        for r in &self.mass_matrix {
            let _ = writeln!(s, "                 {}", row(r));
        }
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (id, _, model) = a.assembly.id_and_model(cat)?;
    let n = model.dof();
    let q = a.q.per_joint("--q", n, a.deg)?;
    if !a.ignore_limits {
        model
            .check_limits(&q)
            .map_err(|e| anyhow!("{e}; pass --ignore-limits to accept"))?;
    }
    let qd = per_joint_or_zero(a.qd.as_ref(), "--qd", n, a.deg)?;
    let qdd = per_joint_or_zero(a.qdd.as_ref(), "--qdd", n, a.deg)?;
    let p = payload(a.payload)?;
    let mut d = Rigid::new(&model, p.as_ref());
    let (mut tau, mut grav, mut cor) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    d.rnea(&q, &qd, &qdd, &mut tau);
    d.gravity_torques(&q, &mut grav);
    d.coriolis(&q, &qd, &mut cor);
    let m = d.mass_matrix(&q);
    let mass_matrix = (0..n)
        .map(|i| (0..n).map(|j| snap(m[(i, j)])).collect())
        .collect();
    let s = |v: Vec<f64>| v.into_iter().map(snap).collect();
    emit(
        g.format,
        &DynamicsDoc {
            assembly: id,
            payload_kg: a.payload,
            q,
            qd,
            qdd,
            mass_matrix,
            tau: s(tau),
            gravity: s(grav),
            coriolis: s(cor),
        },
    )
}
