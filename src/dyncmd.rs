//! The dynamics commands: `dynamics`, `simulate`, `calibrate`.

use crate::Failure;
use crate::args::{AssemblyArg, CalibrateAction, CalibrationKind, Global};
use crate::commands::{check_limits, model, parse_list};
use crate::output::{Table, emit, snap};
use anyhow::{Context, anyhow};
use mrr_catalog::Catalog;
use mrr_dynamics::calib::{self, Estimate};
use mrr_dynamics::{FlexJoint, Payload, Rigid, SimConfig, Simulator, flex_joints};
use mrr_report::{Chart, Series};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn payload(kg: f64) -> Result<Option<Payload>, Failure> {
    if !kg.is_finite() || kg < 0.0 {
        return Err(anyhow!("--payload: {kg} kg is not a mass").into());
    }
    Ok((kg > 0.0).then(|| Payload::point(kg)))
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
        let row = |v: &[f64]| v.iter().map(|x| format!("{x:>12.5}")).collect::<String>();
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

#[allow(
    clippy::too_many_arguments,
    reason = "one argument per command-line option"
)]
pub fn dynamics(
    g: &Global,
    cat: &Catalog,
    a: &AssemblyArg,
    q: &str,
    qd: Option<&str>,
    qdd: Option<&str>,
    deg: bool,
    ignore_limits: bool,
    payload_kg: f64,
) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let n = model.dof();
    let q = parse_list("--q", q, n, deg)?;
    if !ignore_limits {
        check_limits(&model, &q)?;
    }
    let qd = qd.map_or(Ok(vec![0.0; n]), |s| parse_list("--qd", s, n, deg))?;
    let qdd = qdd.map_or(Ok(vec![0.0; n]), |s| parse_list("--qdd", s, n, deg))?;
    let p = payload(payload_kg)?;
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
            assembly: asm.id,
            payload_kg,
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

pub struct SimArgs<'a> {
    pub duration: f64,
    pub rate: f64,
    pub q0: Option<&'a str>,
    pub torque: Option<&'a str>,
    pub sine: Option<f64>,
    pub hold: bool,
    pub payload: f64,
    pub seed: u64,
    pub output: Option<&'a Path>,
    pub svg: Option<&'a Path>,
    pub sample: f64,
}

pub fn simulate(
    g: &Global,
    cat: &Catalog,
    a: &AssemblyArg,
    s: &SimArgs<'_>,
) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let n = model.dof();
    for (name, v) in [
        ("--duration", s.duration),
        ("--rate", s.rate),
        ("--sample", s.sample),
    ] {
        if !v.is_finite() || v <= 0.0 {
            return Err(anyhow!("{name}: {v} must be a positive number").into());
        }
    }
    if s.duration * s.rate > 1e9 {
        return Err(anyhow!("--duration x --rate: more than 1e9 steps").into());
    }
    let q0 =
        s.q0.map_or(Ok(vec![0.0; n]), |t| parse_list("--q0", t, n, false))?;
    check_limits(&model, &q0)?;
    let torque = s
        .torque
        .map_or(Ok(vec![0.0; n]), |t| parse_list("--torque", t, n, false))?;
    let joints = flex_joints(&model, cat)?;
    let p = payload(s.payload)?;
    let mut sim = Simulator::new(
        &model,
        p.as_ref(),
        joints,
        SimConfig {
            rate_hz: s.rate,
            seed: s.seed,
            ..SimConfig::default()
        },
    );
    sim.set_rest(&q0);
    let hold: Vec<f64> = (0..n)
        .map(|i| {
            if s.hold {
                sim.spring_torque(i) / sim.joints()[i].ratio
            } else {
                0.0
            }
        })
        .collect();
    let e0 = sim.energy();
    let steps = (s.duration * s.rate).round() as u64;
    let every = ((s.rate / s.sample).round() as u64).max(1);
    let mut csv = String::new();
    let mut cols = vec!["t_s".to_owned()];
    for prefix in ["q", "qd", "theta_m", "tau_f", "tau_m"] {
        cols.extend((1..=n).map(|i| format!("{prefix}{i}")));
    }
    csv.push_str(&cols.join(","));
    csv.push('\n');
    let mut series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    let mut cmd = vec![0.0; n];
    for k in 0..=steps {
        let t = sim.time();
        let m = s
            .sine
            .map_or(1.0, |f| (std::f64::consts::TAU * f * t).sin());
        for i in 0..n {
            cmd[i] = hold[i] + torque[i] * m;
        }
        sim.set_motor_torque(&cmd);
        if k % every == 0 || k == steps {
            let mut row = vec![format!("{t:.6}")];
            row.extend(sim.q().iter().map(|x| format!("{x:.9e}")));
            row.extend(sim.qd().iter().map(|x| format!("{x:.9e}")));
            row.extend(sim.theta().iter().map(|x| format!("{x:.9e}")));
            row.extend((0..n).map(|i| format!("{:.9e}", sim.spring_torque(i))));
            row.extend(sim.motor_torque().iter().map(|x| format!("{x:.9e}")));
            csv.push_str(&row.join(","));
            csv.push('\n');
            for i in 0..n {
                series[i].push((t, sim.q()[i]));
            }
        }
        if k < steps {
            sim.step();
        }
    }
    let e = sim.energy();
    if let Some(path) = s.output {
        std::fs::write(path, &csv).with_context(|| format!("cannot write `{}`", path.display()))?;
    }
    if let Some(path) = s.svg {
        let chart = Chart {
            title: format!("{}: link angles", asm.id),
            x_label: "time (s)".into(),
            y_label: "q (rad)".into(),
            series: series
                .into_iter()
                .enumerate()
                .map(|(i, pts)| Series::line(&format!("q{}", i + 1), pts))
                .collect(),
        };
        write_svg(path, &chart)?;
    }
    let balance = e.stored() - e0.stored() - (e.motor_work - e.dissipated - e.disturbance_work);
    emit(
        g.format,
        &SimulateDoc {
            assembly: asm.id,
            duration_s: s.duration,
            rate_hz: s.rate,
            steps,
            final_q: sim.q().to_vec(),
            final_deflection: (0..n).map(|i| sim.deflection(i)).collect(),
            energy_stored_j: e.stored(),
            motor_work_j: e.motor_work,
            dissipated_j: e.dissipated,
            energy_balance_error_j: balance,
            csv: s.output.map(|p| p.display().to_string()),
            svg: s.svg.map(|p| p.display().to_string()),
        },
    )
}

fn write_svg(path: &Path, chart: &Chart) -> Result<(), Failure> {
    let svg = mrr_report::svg(chart, 800, 480).map_err(|e| Failure::Internal(e.into()))?;
    std::fs::write(path, svg).with_context(|| format!("cannot write `{}`", path.display()))?;
    Ok(())
}

fn ci(e: &Estimate) -> [f64; 2] {
    [e.ci.0, e.ci.1]
}

#[derive(Debug, Serialize)]
pub struct StiffnessDoc {
    pub k1: f64,
    pub k3: f64,
    pub k1_ci: [f64; 2],
    pub k3_ci: [f64; 2],
    pub rms_residual: f64,
    pub points: usize,
    #[serde(skip)]
    pub source: String,
}

impl Table for StiffnessDoc {
    fn table(&self) -> String {
        format!(
            "# fitted by `mrr calibrate stiffness {}`: {} points, rms residual {:.4} N m, 95 % intervals\nstiffness_k1_nm_per_rad: {:.3}    # [{:.3}, {:.3}]\nstiffness_k3_nm_per_rad3: {:.3}   # [{:.3}, {:.3}]\n",
            self.source,
            self.points,
            self.rms_residual,
            self.k1,
            self.k1_ci[0],
            self.k1_ci[1],
            self.k3,
            self.k3_ci[0],
            self.k3_ci[1]
        )
    }
}

#[derive(Debug, Serialize)]
pub struct DirectionDoc {
    pub viscous: f64,
    pub coulomb: f64,
    pub viscous_ci: [f64; 2],
    pub coulomb_ci: [f64; 2],
    pub rms_residual: f64,
    pub points: usize,
}

#[derive(Debug, Serialize)]
pub struct FrictionDoc {
    pub viscous: f64,
    pub coulomb: f64,
    pub viscous_ci: [f64; 2],
    pub coulomb_ci: [f64; 2],
    pub rms_residual: f64,
    pub points: usize,
    pub asymmetric: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub positive: Option<DirectionDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub negative: Option<DirectionDoc>,
    #[serde(skip)]
    pub source: String,
}

impl Table for FrictionDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "# fitted by `mrr calibrate friction {}`: {} points, rms residual {:.5} N m, 95 % intervals\nviscous_friction_nms: {:.6}   # [{:.6}, {:.6}]\ncoulomb_friction_nm: {:.6}    # [{:.6}, {:.6}]\n",
            self.source,
            self.points,
            self.rms_residual,
            self.viscous,
            self.viscous_ci[0],
            self.viscous_ci[1],
            self.coulomb,
            self.coulomb_ci[0],
            self.coulomb_ci[1]
        );
        for (name, d) in [("positive", &self.positive), ("negative", &self.negative)] {
            if let Some(d) = d {
                let _ = writeln!(
                    s,
                    "# {name} direction: viscous {:.6} [{:.6}, {:.6}], coulomb {:.6} [{:.6}, {:.6}]",
                    d.viscous,
                    d.viscous_ci[0],
                    d.viscous_ci[1],
                    d.coulomb,
                    d.coulomb_ci[0],
                    d.coulomb_ci[1]
                );
            }
        }
        if self.asymmetric {
            s.push_str("# the directions differ: their 95 % intervals do not overlap\n");
        }
        s
    }
}

fn direction(p: &calib::FrictionParams) -> DirectionDoc {
    DirectionDoc {
        viscous: p.viscous.value,
        coulomb: p.coulomb.value,
        viscous_ci: ci(&p.viscous),
        coulomb_ci: ci(&p.coulomb),
        rms_residual: p.rms_residual,
        points: p.points,
    }
}

fn read(file: &Path, columns: [&str; 2]) -> Result<(Vec<f64>, Vec<f64>), Failure> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("cannot read `{}`", file.display()))?;
    Ok(calib::read_columns(
        &text,
        &file.display().to_string(),
        columns,
    )?)
}

fn svg_path(file: &Path, svg: Option<&Path>) -> PathBuf {
    svg.map_or_else(|| file.with_extension("svg"), Path::to_path_buf)
}

fn curve(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    (0..=200)
        .map(|k| lo + (hi - lo) * f64::from(k) / 200.0)
        .map(|x| (x, f(x)))
        .collect()
}

pub fn calibrate(g: &Global, cat: &Catalog, action: &CalibrateAction) -> Result<(), Failure> {
    match action {
        CalibrateAction::Stiffness { file, svg } => {
            let (torque, torsion) = read(file, ["torque_nm", "torsion_rad"])?;
            let fit = calib::fit_stiffness(&torsion, &torque)?;
            let (lo, hi) = torsion
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let (k1, k3) = (fit.k1.value, fit.k3.value);
            let chart = Chart {
                title: format!(
                    "flexspline stiffness: K1 = {k1:.4e} N m/rad, K3 = {k3:.4e} N m/rad^3"
                ),
                x_label: "torsion (rad)".into(),
                y_label: "torque (N m)".into(),
                series: vec![
                    Series::points(
                        "data",
                        torsion
                            .iter()
                            .copied()
                            .zip(torque.iter().copied())
                            .collect(),
                    ),
                    Series::line("fit", curve(|t| k1 * t + k3 * t * t * t, lo, hi)),
                ],
            };
            write_svg(&svg_path(file, svg.as_deref()), &chart)?;
            emit(
                g.format,
                &StiffnessDoc {
                    k1,
                    k3,
                    k1_ci: ci(&fit.k1),
                    k3_ci: ci(&fit.k3),
                    rms_residual: fit.rms_residual,
                    points: fit.points,
                    source: file.display().to_string(),
                },
            )
        }
        CalibrateAction::Friction { file, svg } => {
            let (velocity, torque) = read(file, ["velocity_rad_s", "torque_nm"])?;
            let fit = calib::fit_friction(&velocity, &torque)?;
            let (lo, hi) = velocity
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let (pv, pc, nv, nc) = (
                fit.positive.viscous.value,
                fit.positive.coulomb.value,
                fit.negative.viscous.value,
                fit.negative.coulomb.value,
            );
            let chart = Chart {
                title: format!(
                    "friction: viscous {:.4} N m s/rad, Coulomb {:.4} N m",
                    fit.both.viscous.value, fit.both.coulomb.value
                ),
                x_label: "velocity (rad/s)".into(),
                y_label: "torque (N m)".into(),
                series: vec![
                    Series::points(
                        "data",
                        velocity
                            .iter()
                            .copied()
                            .zip(torque.iter().copied())
                            .collect(),
                    ),
                    Series::line("fit, positive", curve(|v| pv * v + pc, 0.0, hi.max(0.0))),
                    Series::line("fit, negative", curve(|v| nv * v - nc, lo.min(0.0), 0.0)),
                ],
            };
            write_svg(&svg_path(file, svg.as_deref()), &chart)?;
            let asymmetric = fit.asymmetric();
            emit(
                g.format,
                &FrictionDoc {
                    viscous: fit.both.viscous.value,
                    coulomb: fit.both.coulomb.value,
                    viscous_ci: ci(&fit.both.viscous),
                    coulomb_ci: ci(&fit.both.coulomb),
                    rms_residual: fit.both.rms_residual,
                    points: fit.both.points,
                    asymmetric,
                    positive: asymmetric.then(|| direction(&fit.positive)),
                    negative: asymmetric.then(|| direction(&fit.negative)),
                    source: file.display().to_string(),
                },
            )
        }
        CalibrateAction::Synth {
            joint,
            kind,
            points,
            max,
            noise,
            seed,
            output,
        } => {
            let m = cat
                .module(joint)
                .ok_or_else(|| anyhow!("--joint: no module `{joint}` in the catalog"))?;
            let j = FlexJoint::from_module(m)
                .ok_or_else(|| anyhow!("--joint: `{joint}` is not a joint module"))?;
            if *points < 4 {
                return Err(anyhow!("--points: at least 4").into());
            }
            let (header, a, b) = match kind {
                CalibrationKind::Stiffness => {
                    // Default range: to the drive's rated torque, and 1 % of it as noise.
                    let rated = m.joint.as_ref().map_or(100.0, |s| s.drive.rated_torque);
                    let max = max.unwrap_or(rated / j.k1);
                    let (th, tau) = calib::synth_stiffness(
                        &j,
                        *points,
                        max,
                        noise.unwrap_or(0.01 * rated),
                        *seed,
                    );
                    ("torque_nm,torsion_rad", tau, th)
                }
                CalibrationKind::Friction => {
                    let (v, tau) = calib::synth_friction(
                        &j,
                        *points,
                        max.unwrap_or(2.0),
                        noise.unwrap_or(0.002),
                        *seed,
                    );
                    ("velocity_rad_s,torque_nm", v, tau)
                }
            };
            let mut text =
                format!("# synthetic {kind:?} data of `{joint}`, seed {seed}\n{header}\n")
                    .to_lowercase();
            for (x, y) in a.iter().zip(&b) {
                let _ = writeln!(text, "{x:.12e},{y:.12e}");
            }
            match output {
                Some(p) => std::fs::write(p, text)
                    .with_context(|| format!("cannot write `{}`", p.display()))?,
                None => crate::output::stdout(&text)?,
            }
            Ok(())
        }
    }
}

impl Table for mrr_control::BoundsFile {
    fn table(&self) -> String {
        let m = &self.motion;
        let mut s = format!(
            "{}: bounds for payloads 0..{} kg and {} (speed <= {:.4} rad/s, acceleration <= {:.4} rad/s^2, jerk <= {:.4} rad/s^3)\n",
            self.assembly, self.payload_max_kg, self.trajectory, m.velocity, m.acceleration, m.jerk
        );
        let _ = writeln!(
            s,
            "{:<6} {:>18} {:>10} {:>10} {:>9} {:>9} {:>8} {:>10} {:>10} {:>10}",
            "joint",
            "inertia kg m^2",
            "gravity",
            "coupling",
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
                "{:<6} {:>8.4}..{:<8.4} {:>10.3} {:>10.3} {:>9.3} {:>9.3} {:>8.4} {:>10.3} {:>10.5} {:>10.5}",
                b.joint,
                b.inertia[0],
                b.inertia[1],
                b.gravity,
                b.coupling,
                k.k10,
                k.k22,
                k.link_kd,
                k.k30,
                k.k30_prime,
                k.k31_prime
            );
        }
        s.push_str("(torques in N m; --format yaml or json for every field)\n");
        s
    }
}

pub fn bounds(
    g: &Global,
    cat: &Catalog,
    a: &AssemblyArg,
    payload_kg: f64,
    trajectory: &str,
    kp: f64,
    samples: usize,
) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let spec = trajectory.strip_prefix("sine:").ok_or_else(|| {
        anyhow!("--trajectory: `{trajectory}` is not sine:AMPLITUDE_DEG,PERIOD_S")
    })?;
    let v = parse_list("--trajectory", spec, 2, false)?;
    if v[0] <= 0.0 || v[1] <= 0.0 {
        return Err(anyhow!("--trajectory: amplitude and period must be positive").into());
    }
    if samples == 0 || !(kp.is_finite() && kp > 0.0) {
        return Err(anyhow!("--samples and --kp must be positive").into());
    }
    let motion = mrr_control::MotionBounds::sinusoid(v[0].to_radians(), v[1]);
    let cfg = mrr_control::Config {
        samples,
        payload_max: payload_kg,
        motion: vec![motion; model.dof()],
        link_kp: kp,
        margin: 0.05,
    };
    let joints = mrr_control::joint_bounds(&model, cat, &cfg)?;
    emit(
        g.format,
        &mrr_control::BoundsFile {
            assembly: asm.id,
            payload_max_kg: payload_kg,
            trajectory: trajectory.into(),
            motion,
            link_kp: kp,
            samples,
            joints,
        },
    )
}
