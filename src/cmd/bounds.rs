//! `mrr bounds`: joint bounds and control-law constants, for the
//! controller to load.

use crate::Failure;
use crate::cli::Global;
use crate::input::AssemblyArg;
use crate::output::{Table, emit};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_control::{BoundsFile, SineSpec};
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Largest payload at the tool centre point, kg.
    #[arg(
        long,
        value_name = "KG",
        default_value_t = 13.6,
        allow_negative_numbers = true
    )]
    pub payload: f64,
    /// Desired motion of every joint: sine:AMPLITUDE_DEG,PERIOD_S (eq. 5.3).
    #[arg(long, default_value = "sine:90,10")]
    pub trajectory: SineSpec,
    /// Link-side proportional gain of the fictitious control, 1/s^2.
    #[arg(long, default_value_t = 100.0)]
    pub kp: f64,
    /// The bound search stops refining once a bound is within this fraction
    /// of the largest value found; the bound is proven either way.
    #[arg(long, default_value_t = mrr_control::Config::TOLERANCE)]
    pub tolerance: f64,
    /// The bound search's work per bound, in coefficient passes (the default
    /// is 4e7); more work gives tighter bounds on 5- and
    /// 6-joint robots.
    #[arg(long, default_value_t = mrr_control::Config::WORK)]
    pub work: usize,
}

impl Table for BoundsFile {
    fn table(&self) -> String {
        let m = &self.motion;
        let mut s = format!(
            "{}: bounds for payloads 0..{} kg and {} (speed <= {:.4} rad/s, acceleration <= {:.4} rad/s^2, jerk <= {:.4} rad/s^3)\n",
            self.assembly, self.payload_max_kg, self.trajectory, m.velocity, m.acceleration, m.jerk
        );
        let _ = writeln!(
            s,
            "{:<6} {:>18} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>10} {:>10} {:>10}",
            "joint",
            "inertia kg m^2",
            "gravity",
            "coupling",
            "tight",
            "K10",
            "K22",
            "K2",
            "K30",
            "K'30",
            "K'31"
        );
        for b in &self.joints {
            let k = &b.constants;
            let _ = writeln!(
                s,
                "{:<6} {:>8.4}..{:<8.4} {:>10.3} {:>10.3} {:>9} {:>9.3} {:>9.3} {:>8.4} {:>10.3} {:>10.5} {:>10.5}",
                b.joint,
                b.inertia[0],
                b.inertia[1],
                b.gravity,
                b.coupling,
                b.tightness
                    .coupling
                    .map_or("-".to_string(), |t| format!("{t:.2}")),
                k.k10,
                k.k22,
                k.link_kd,
                k.k30,
                k.k30_prime,
                k.k31_prime
            );
        }
        s.push_str("(proven over the joint ranges, the motion box and the payload range; torques in N m; tight: the largest coupling found / its bound; --format yaml or json for every field)\n");
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (asm, model) = a.assembly.model(cat)?;
    if a.work == 0 || !(a.kp.is_finite() && a.kp > 0.0) {
        return Err(anyhow!("--work and --kp must be positive").into());
    }
    if !(a.tolerance.is_finite() && a.tolerance >= 0.0) {
        return Err(anyhow!(
            "--tolerance {}: must be a finite fraction >= 0",
            a.tolerance
        )
        .into());
    }
    let motion = a.trajectory.motion();
    let cfg = mrr_control::Config {
        payload_max: a.payload,
        motion: vec![motion; model.dof()],
        link_kp: a.kp,
        tolerance: a.tolerance,
        work: a.work,
    };
    let joints = mrr_control::joint_bounds(&model, cat, &cfg)?;
    emit(
        g.format,
        &BoundsFile {
            assembly: asm.id,
            payload_max_kg: a.payload,
            trajectory: a.trajectory.to_string(),
            motion,
            link_kp: a.kp,
            tolerance: a.tolerance,
            work: a.work,
            joints,
        },
    )
}
