//! `mrr simulate`: the flexible-joint plant under open-loop motor torques.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, NumberList, payload, per_joint_or_zero, positive};
use crate::output::{Table, emit, write_file, write_svg};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_dynamics::{OpenLoop, SimConfig, Simulator, flex_joints};
use mrr_report::{Chart, Series};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Simulated time, s.
    #[arg(long, default_value_t = 1.0)]
    pub duration: f64,
    /// Integration rate, Hz (RK4).
    #[arg(long, default_value_t = 10_000.0)]
    pub rate: f64,
    /// Start at rest at these link angles (rad); zeros if absent.
    #[arg(long, value_name = "Q1,...", allow_hyphen_values = true)]
    pub q0: Option<NumberList>,
    /// Motor torques, motor side, N m; zeros if absent.
    #[arg(long, value_name = "T1,...", allow_hyphen_values = true)]
    pub torque: Option<NumberList>,
    /// Modulate the torques by sin(2 pi f t) at this frequency, Hz, above 0.
    #[arg(long, value_name = "HZ", value_parser = crate::args::real(0.0, f64::MAX, true))]
    pub sine: Option<f64>,
    /// Hold the motors at the torques that balance gravity at the start,
    /// added to --torque.
    #[arg(long)]
    pub hold: bool,
    /// Point-mass payload at the tool centre point, kg.
    #[arg(
        long,
        value_name = "KG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub payload: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// CSV of the states, one row per sample.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// SVG plot of the link angles.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Rows per second in the CSV.
    #[arg(long, default_value_t = 1000.0)]
    pub sample: f64,
}

#[derive(Debug, Serialize)]
pub struct SimulateDoc {
    pub assembly: String,
    pub duration_s: f64,
    pub rate_hz: f64,
    pub steps: u64,
    pub final_q: Vec<f64>,
    pub final_deflection: Vec<f64>,
    pub energy_stored_j: f64,
    pub motor_work_j: f64,
    pub dissipated_j: f64,
    pub energy_balance_error_j: f64,
    pub csv: Option<String>,
    pub svg: Option<String>,
}

impl Table for SimulateDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{}: {} s at {} Hz ({} RK4 steps)\n",
            self.assembly, self.duration_s, self.rate_hz, self.steps
        );
        let _ = writeln!(s, "final q (rad)          {:?}", self.final_q);
        let _ = writeln!(s, "final deflection (rad) {:?}", self.final_deflection);
        let _ = writeln!(
            s,
            "energy: stored {:.6} J, motor work {:.6} J, dissipated {:.6} J, balance error {:.3e} J",
            self.energy_stored_j, self.motor_work_j, self.dissipated_j, self.energy_balance_error_j
        );
        for (k, v) in [("csv", &self.csv), ("svg", &self.svg)] {
            if let Some(p) = v {
                let _ = writeln!(s, "{k}: {p}");
            }
        }
        s
    }
}

/// The CSV header: time, then q, qd, theta_m, tau_f, tau_m per joint.
fn csv_header(n: usize) -> String {
    let mut cols = vec!["t_s".to_owned()];
    for prefix in ["q", "qd", "theta_m", "tau_f", "tau_m"] {
        cols.extend((1..=n).map(|i| format!("{prefix}{i}")));
    }
    cols.join(",") + "\n"
}

/// One CSV row of the simulator's state.
fn csv_row(sim: &Simulator, csv: &mut String) {
    let n = sim.q().len();
    let mut row = vec![format!("{:.6}", sim.time())];
    row.extend(sim.q().iter().map(|x| format!("{x:.9e}")));
    row.extend(sim.qd().iter().map(|x| format!("{x:.9e}")));
    row.extend(sim.theta().iter().map(|x| format!("{x:.9e}")));
    row.extend((0..n).map(|i| format!("{:.9e}", sim.spring_torque(i))));
    row.extend(sim.motor_torque().iter().map(|x| format!("{x:.9e}")));
    csv.push_str(&row.join(","));
    csv.push('\n');
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (asm, model) = a.assembly.model(cat)?;
    let n = model.dof();
    positive(&[
        ("--duration", a.duration),
        ("--rate", a.rate),
        ("--sample", a.sample),
    ])?;
    if a.duration * a.rate > 1e9 {
        return Err(anyhow!("--duration x --rate: more than 1e9 steps").into());
    }
    let q0 = per_joint_or_zero(a.q0.as_ref(), "--q0", n, false)?;
    model.check_limits(&q0)?;
    let torque = per_joint_or_zero(a.torque.as_ref(), "--torque", n, false)?;
    let joints = flex_joints(&model, cat)?;
    let p = payload(a.payload)?;
    let mut sim = Simulator::new(
        &model,
        p.as_ref(),
        joints,
        SimConfig {
            rate_hz: a.rate,
            seed: a.seed,
            ..SimConfig::default()
        },
    );
    sim.set_rest(&q0);
    sim.set_end_stops_at_limits(&model);
    stable(&mut sim, a.rate)?;
    // Every output is checked before the run.
    for (flag, path) in [("--output", &a.output), ("--svg", &a.svg)] {
        if let Some(p) = path {
            crate::output::check_writable(flag, p)?;
        }
    }
    let e0 = sim.energy();
    let steps = (a.duration * a.rate).round() as u64;
    let every = ((a.rate / a.sample).round() as u64).max(1);
    let mut csv = csv_header(n);
    let mut series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    let u = OpenLoop {
        torque,
        sine_hz: a.sine,
        hold: a.hold,
    };
    u.run(&mut sim, steps, every, |sim| {
        csv_row(sim, &mut csv);
        for i in 0..n {
            series[i].push((sim.time(), sim.q()[i]));
        }
    })
    // The up-front limit holds about the start; a state that still turns
    // non-finite is a failure of ours, never output.
    .map_err(Failure::internal)?;
    let e = sim.energy();
    if let Some(path) = &a.output {
        write_file(path, &csv)?;
    }
    if let Some(path) = &a.svg {
        write_svg(path, &angles(&asm.id, series))?;
    }
    emit(
        g.format,
        &SimulateDoc {
            assembly: asm.id,
            duration_s: a.duration,
            rate_hz: a.rate,
            steps,
            final_q: sim.q().to_vec(),
            final_deflection: (0..n).map(|i| sim.deflection(i)).collect(),
            energy_stored_j: e.stored(),
            motor_work_j: e.motor_work,
            dissipated_j: e.dissipated,
            energy_balance_error_j: e.balance_error(&e0),
            csv: a.output.as_ref().map(|p| p.display().to_string()),
            svg: a.svg.as_ref().map(|p| p.display().to_string()),
        },
    )
}

/// Refuse a rate below RK4's stability limit for this plant, with the
/// lowest rate that works.
fn stable(sim: &mut Simulator, rate: f64) -> Result<(), Failure> {
    let limit = sim.step_limit();
    if 1.0 / rate <= limit.max_step {
        return Ok(());
    }
    Err(anyhow!(
        "--rate {rate} Hz: RK4 is unstable for this plant below {:.0} Hz (its stiffest mode is {:.0} rad/s and its friction slope {:.0} 1/s, and a step must keep h (slope + mode) <= {})",
        limit.min_rate().ceil(),
        limit.omega_max,
        limit.damping_max,
        mrr_dynamics::RK4_RADIUS
    )
    .into())
}

/// The link angles over time, one line per joint.
fn angles(id: &str, series: Vec<Vec<(f64, f64)>>) -> Chart {
    Chart {
        title: format!("{id}: link angles"),
        x_label: "time (s)".into(),
        y_label: "q (rad)".into(),
        series: series
            .into_iter()
            .enumerate()
            .map(|(i, pts)| Series::line(&format!("q{}", i + 1), pts))
            .collect(),
        ..Chart::default()
    }
}
