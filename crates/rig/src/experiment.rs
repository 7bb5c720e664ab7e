//! The thesis's validation (chapter 5) in simulation: sampled joint
//! controllers at a control rate against the coupled flexible-joint plant.
//!
//! One run: the plant integrates at 10 kHz; every `1 / rate` seconds the
//! controller reads the encoders (motor and link; velocities are the
//! encoder difference over the last period, as a drive reports them, or
//! the observer of eqs. 5.1-5.2), computes each controlled joint's motor
//! torque and holds it until the next instant (zero-order hold). Joints
//! beyond the controlled ones are the load (section 5.2: "the last joint
//! together with the gripper and torque sensor were considered as load"):
//! their brake holds them, modelled as a stiff motor-side hold evaluated at
//! the plant rate.

use crate::Error;
use mrr_catalog::Catalog;
use mrr_control::{
    Config, JointBounds, JointState, MotionBounds, Observer, Pid, PidGains, Robust, RobustParams,
    Sinusoid, Trajectory, joint_bounds,
};
use mrr_dynamics::{Payload, Reading, SensorConfig, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The plant's integration rate, Hz; every control rate must divide it.
pub const PLANT_HZ: f64 = 10_000.0;

/// 30 lb, the load of section 5.2 (and 5.1's 13.6 kg).
pub const THESIS_LOAD_KG: f64 = mrr_dynamics::Payload::THESIS_WRIST_KG;

/// Which controller a run uses, with its per-joint parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// The PID baseline.
    Pid(Vec<PidGains>),
    /// The robust law of eqs. 4.21 and 4.43.
    Robust(Vec<RobustParams>),
}

/// Where a controller's velocities come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// Encoder difference over the last control period.
    Difference,
    /// The observer of eqs. 5.1-5.2 with this gain, 1/s, on the link
    /// position error (the motor velocity stays the encoder difference).
    Observer(f64),
}

/// One simulated run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Assembly id.
    pub assembly: String,
    /// Load at the tool centre point, kg.
    pub load_kg: f64,
    /// Control rate, Hz (must divide [`PLANT_HZ`]).
    pub rate_hz: f64,
    /// Joints under control (the first `controlled`); the rest are braked.
    pub controlled: usize,
    /// The desired motion of every controlled joint about its start angle.
    pub trajectory: Sinusoid,
    /// Seconds simulated.
    pub duration: f64,
    /// Velocity source.
    pub velocity: VelocitySource,
    /// Seed of this trial: sensor noise and the trial's friction.
    pub seed: u64,
    /// Encoder noise standard deviation, rad.
    pub noise_std: f64,
    /// Relative spread of each joint's friction between trials (uniform
    /// in `1 +- spread`): the run-to-run variation of a real joint.
    pub friction_spread: f64,
    /// The controller reads a link encoder; without one (as on the ESI
    /// drives, which report motor position) the link angle is `theta / N`
    /// and the flexspline deflection is not observed.
    pub link_encoder: bool,
    /// Keep a trace every this many control cycles (0: none).
    pub trace_every: usize,
}

impl Run {
    /// Section 5.2's scenario: the first three joints of `assembly`, eq. 5.3
    /// with A = 90 deg and T = 10 s, one period, at `rate_hz`.
    pub fn esi(assembly: &str, load_kg: f64, rate_hz: f64, seed: u64) -> Self {
        Run {
            assembly: assembly.into(),
            load_kg,
            rate_hz,
            controlled: 3,
            trajectory: Sinusoid {
                amplitude: 90f64.to_radians(),
                period: 10.0,
                offset: 0.0,
            },
            duration: 10.0,
            velocity: VelocitySource::Difference,
            seed,
            noise_std: 2e-5,
            friction_spread: 0.1,
            trace_every: 0,
            link_encoder: true,
        }
    }
}

/// One sample of a trace (controlled joints only).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TracePoint {
    /// s.
    pub t: f64,
    /// Position error qd - q, rad.
    pub position_error: Vec<f64>,
    /// Velocity error qd' - q', rad/s.
    pub velocity_error: Vec<f64>,
    /// Motor torque commanded, N m.
    pub torque: Vec<f64>,
    /// Flexspline deflection, rad.
    pub deflection: Vec<f64>,
}

/// What a run measured, per controlled joint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// Mean squared position error over the control instants (eq. 5.4), deg^2.
    pub mse_deg2: Vec<f64>,
    /// Mean position error, deg (appendix A).
    pub mean_deg: Vec<f64>,
    /// Variance of the position error, deg^2 (appendix A).
    pub variance_deg2: Vec<f64>,
    /// Largest |position error|, deg.
    pub max_error_deg: Vec<f64>,
    /// Largest |commanded motor torque|, N m.
    pub max_torque: Vec<f64>,
    /// The joints' torque limits, N m.
    pub torque_limit: Vec<f64>,
    /// Fraction of control cycles whose command sat at the limit.
    pub saturated_fraction: Vec<f64>,
    /// Every state stayed finite and every error below 90 deg.
    pub stable: bool,
    /// The trace, if asked for.
    pub trace: Vec<TracePoint>,
}

/// The bounds for `run`'s scenario: its assembly, its trajectory on the
/// controlled joints (the braked joints are still), payloads 0 to `payload_max`.
pub fn bounds_for(
    catalog: &Catalog,
    model: &Model,
    trajectory: &Sinusoid,
    controlled: usize,
    payload_max: f64,
) -> Result<Vec<JointBounds>, Error> {
    let n = model.dof();
    let still = MotionBounds {
        velocity: 0.0,
        acceleration: 0.0,
        jerk: 0.0,
    };
    let moving = MotionBounds::sinusoid(trajectory.amplitude, trajectory.period);
    let cfg = Config {
        samples: 256,
        payload_max,
        motion: (0..n)
            .map(|i| if i < controlled { moving } else { still })
            .collect(),
        ..Config::for_sinusoid(n, trajectory.amplitude, trajectory.period)
    };
    Ok(joint_bounds(model, catalog, &cfg)?)
}

enum JointLaw {
    Pid(Pid),
    Robust(Robust),
}

/// Brake of a load joint: motor-side hold, N m per motor rad and per motor rad/s.
const BRAKE: (f64, f64) = (2.0, 0.02);

/// Simulate `run` with `law` and `bounds` (one per joint of the assembly).
pub fn simulate(
    catalog: &Catalog,
    run: &Run,
    law: &Law,
    bounds: &[JointBounds],
) -> Result<RunResult, Error> {
    let asm = mrr_assembly::resolve(catalog, &run.assembly)?;
    let model = Model::new(&asm)?;
    let n = model.dof();
    let m = run.controlled;
    let per = PLANT_HZ / run.rate_hz;
    if m == 0 || m > n || bounds.len() != n || !(per >= 1.0 && (per - per.round()).abs() < 1e-9) {
        return Err(Error::Config {
            name: "controlled, bounds, rate_hz",
            why: format!(
                "{m} controlled joints of {n}, {} bounds, rate {} Hz (must divide {PLANT_HZ} Hz)",
                bounds.len(),
                run.rate_hz
            ),
        });
    }
    let gains_len = match law {
        Law::Pid(g) => g.len(),
        Law::Robust(p) => p.len(),
    };
    if gains_len < m {
        return Err(Error::Config {
            name: "law",
            why: format!("{gains_len} parameter sets for {m} controlled joints"),
        });
    }
    let per = per.round() as usize;
    let dt = 1.0 / run.rate_hz;
    let mut joints = flex_joints(&model, catalog)?;
    let mut rng = ChaCha8Rng::seed_from_u64(run.seed);
    for j in &mut joints {
        let s = run.friction_spread;
        let (a, b) = (
            rng.random_range(1.0 - s..=1.0 + s),
            rng.random_range(1.0 - s..=1.0 + s),
        );
        j.link_friction.coulomb *= a;
        j.link_friction.viscous *= a;
        j.motor_friction.coulomb *= b;
        j.motor_friction.viscous *= b;
    }
    let ratios: Vec<f64> = joints.iter().map(|j| j.ratio).collect();
    let payload = (run.load_kg > 0.0).then(|| Payload::point(run.load_kg));
    let mut sim = Simulator::new(
        &model,
        payload.as_ref(),
        joints,
        SimConfig {
            rate_hz: PLANT_HZ,
            seed: run.seed,
            sensors: SensorConfig {
                link_counts_per_rev: Some(1 << 18),
                noise_std: run.noise_std,
                ..SensorConfig::default()
            },
        },
    );
    let q0 = vec![0.0; n];
    sim.set_rest(&q0);
    let theta0: Vec<f64> = sim.theta().to_vec();
    let mut laws: Vec<JointLaw> = (0..m)
        .map(|i| match law {
            Law::Pid(g) => JointLaw::Pid(Pid::new(g[i], ratios[i], bounds[i].torque_limit, dt)),
            Law::Robust(p) => JointLaw::Robust(Robust::new(&bounds[i], p[i])),
        })
        .collect();
    let mut observers: Vec<Observer> = (0..m)
        .map(|_| match run.velocity {
            VelocitySource::Observer(k) => Observer::new(k, dt),
            VelocitySource::Difference => Observer::new(0.0, dt),
        })
        .collect();
    let mut reading = Reading::new(n);
    let link_angle = |c: i64| (c as f64 + 0.5) * std::f64::consts::TAU / f64::from(1u32 << 18);
    let (mut last_q, mut last_th) = (vec![0.0; n], vec![0.0; n]);
    let mut tau = vec![0.0; n];
    let cycles = (run.duration * run.rate_hz).round() as usize;
    let mut out = RunResult {
        mse_deg2: vec![0.0; m],
        mean_deg: vec![0.0; m],
        variance_deg2: vec![0.0; m],
        max_error_deg: vec![0.0; m],
        max_torque: vec![0.0; m],
        torque_limit: bounds[..m].iter().map(|b| b.torque_limit).collect(),
        saturated_fraction: vec![0.0; m],
        stable: true,
        trace: Vec::new(),
    };
    let (mut sum, mut sum2) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..cycles {
        let t = j as f64 * dt;
        sim.read(&mut reading);
        let d = run.trajectory.sample(t);
        for i in 0..n {
            let th = sim.motor_angle_of(reading.motor_counts[i]);
            let q = if run.link_encoder {
                link_angle(reading.link_counts[i])
            } else {
                (th - theta0[i]) / ratios[i] + q0[i]
            };
            let (qd, thd) = if j == 0 {
                (0.0, 0.0)
            } else {
                ((q - last_q[i]) / dt, (th - last_th[i]) / dt)
            };
            last_q[i] = q;
            last_th[i] = th;
            if i >= m {
                continue;
            }
            let e = d[0] - q;
            // Eq. 5.4 on the true link angle, which the simulation knows.
            let e_deg = (d[0] - sim.q()[i]).to_degrees();
            sum[i] += e_deg;
            sum2[i] += e_deg * e_deg;
            out.max_error_deg[i] = out.max_error_deg[i].max(e_deg.abs());
            let qd = match run.velocity {
                VelocitySource::Difference => qd,
                VelocitySource::Observer(_) => d[1] - observers[i].update(e),
            };
            tau[i] = match &mut laws[i] {
                JointLaw::Pid(p) => p.step(d[0], q),
                JointLaw::Robust(r) => r.step(
                    &d,
                    &JointState {
                        q,
                        qd,
                        // With a link encoder both angles are absolute on
                        // the plant (theta = N (q + delta)), so the law sees
                        // the true deflection, gravity's included; without
                        // one, delta is unobserved and reads 0.
                        theta: if run.link_encoder {
                            th
                        } else {
                            th - theta0[i] + ratios[i] * q0[i]
                        },
                        theta_d: thd,
                    },
                ),
            };
            out.max_torque[i] = out.max_torque[i].max(tau[i].abs());
            if tau[i].abs() >= bounds[i].torque_limit {
                out.saturated_fraction[i] += 1.0;
            }
        }
        if run.trace_every > 0 && j % run.trace_every == 0 {
            out.trace.push(TracePoint {
                t,
                position_error: (0..m).map(|i| d[0] - sim.q()[i]).collect(),
                velocity_error: (0..m).map(|i| d[1] - sim.qd()[i]).collect(),
                torque: tau[..m].to_vec(),
                deflection: (0..m).map(|i| sim.deflection(i)).collect(),
            });
        }
        for _ in 0..per {
            for i in m..n {
                let e = theta0[i] - sim.theta()[i];
                tau[i] = BRAKE.0 * e - BRAKE.1 * sim.theta_d()[i];
            }
            sim.set_motor_torque(&tau);
            sim.step();
        }
        let (q, want) = (sim.q(), run.trajectory.sample(t + dt)[0]);
        if q.iter().any(|v| !v.is_finite())
            || q[..m]
                .iter()
                .any(|qi| (want - qi).abs() > 90f64.to_radians())
        {
            out.stable = false;
            break;
        }
    }
    let k = cycles.max(1) as f64;
    for i in 0..m {
        out.mse_deg2[i] = sum2[i] / k;
        out.mean_deg[i] = sum[i] / k;
        out.variance_deg2[i] = (sum2[i] / k - (sum[i] / k).powi(2)).max(0.0);
        out.saturated_fraction[i] /= k;
    }
    Ok(out)
}

/// Tables 5.3 to 5.6: (PID MSE, robust MSE, improvement %) per joint, for
/// configuration 1 without and with load, then configuration 2.
pub const THESIS_TABLES: [[(f64, f64, f64); 3]; 4] = [
    [
        (0.2290, 0.1527, 33.32),
        (0.5191, 0.3675, 29.20),
        (0.7540, 0.4744, 37.08),
    ],
    [
        (0.7023, 0.3668, 47.77),
        (2.5363, 1.7483, 31.70),
        (3.3558, 3.0056, 10.44),
    ],
    [
        (0.1797, 0.1463, 18.75),
        (0.5623, 0.4039, 28.17),
        (0.5234, 0.3058, 41.57),
    ],
    [
        (0.4160, 0.3378, 18.80),
        (1.5943, 1.0629, 33.33),
        (1.0777, 0.586, 45.62),
    ],
];

/// The four scenarios of section 5.2: (configuration, assembly, load kg).
pub const SCENARIOS: [(u8, &str, f64); 4] = [
    (1, "esi-config1", 0.0),
    (1, "esi-config1", THESIS_LOAD_KG),
    (2, "esi-config2", 0.0),
    (2, "esi-config2", THESIS_LOAD_KG),
];

/// The controller kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// PID.
    Pid,
    /// The robust law.
    Robust,
}

/// The tunable parameters of joint `i` of `law`: PID `[kp, ki, kd, tf]`,
/// robust `[link_kp, k3, k4, k33]`.
fn params_of(law: &Law, i: usize) -> Vec<f64> {
    match law {
        Law::Pid(g) => vec![g[i].kp, g[i].ki, g[i].kd, g[i].tf],
        Law::Robust(p) => vec![p[i].link_kp, p[i].k3, p[i].k4, p[i].k33],
    }
}

fn set_param(law: &mut Law, i: usize, k: usize, v: f64) {
    match law {
        Law::Pid(g) => {
            let g = &mut g[i];
            *[&mut g.kp, &mut g.ki, &mut g.kd, &mut g.tf][k] = v;
        }
        Law::Robust(p) => {
            let p = &mut p[i];
            *[&mut p.link_kp, &mut p.k3, &mut p.k4, &mut p.k33][k] = v;
        }
    }
}

/// The starting point of the tuning, from each joint's bounds.
///
/// PID: the gains that place the poles of the largest link inertia
/// `J_max` at 2 Hz with damping 0.7 (`kp = J w^2`, `kd = 1.4 J w`,
/// `ki = kp w / 10`), derivative filter 50 ms. Robust: link gain `w^2` with `w` = 30
/// rad/s, motor gains K3 = 2e4 /s^2 and K4 = 200 /s (stable at 1 kHz on
/// configuration 1), and table 5.7's nonlinear parameters.
pub fn initial(kind: Kind, bounds: &[JointBounds]) -> Law {
    match kind {
        Kind::Pid => Law::Pid(
            bounds
                .iter()
                .map(|b| PidGains::from_bounds(b, 2.0, 0.05))
                .collect(),
        ),
        Kind::Robust => Law::Robust(initial_robust(bounds.len())),
    }
}

/// The robust law's starting parameters for `n` joints: link gain 900
/// /s^2, K3 = 2e4 /s^2, K4 = 200 /s, and table 5.7's nonlinear parameters
/// (its third row for joints past the third).
pub fn initial_robust(n: usize) -> Vec<RobustParams> {
    let table = RobustParams::table_5_7();
    (0..n)
        .map(|i| RobustParams {
            link_kp: 900.0,
            k3: 2.0e4,
            k4: 200.0,
            ..table[i.min(2)]
        })
        .collect()
}

/// `law` with the robust law's compensation term set to `d` (a PID is unchanged).
pub fn with_delta_f(law: Law, d: mrr_control::DeltaF) -> Law {
    match law {
        Law::Robust(p) => Law::Robust(
            p.into_iter()
                .map(|p| RobustParams { delta_f: d, ..p })
                .collect(),
        ),
        pid => pid,
    }
}

/// The outcome of [`tune`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tuning {
    /// The tuned parameters.
    pub law: Law,
    /// Per-joint MSE of the tuning scenario with them, deg^2 (`None`: unstable).
    pub mse_deg2: Option<Vec<f64>>,
    /// Simulated runs the search took.
    pub runs: usize,
}

fn cost(r: &RunResult) -> Option<Vec<f64>> {
    r.stable.then(|| r.mse_deg2.clone())
}

/// The automatic tuning procedure, on one scenario (the thesis tuned on
/// configuration 1 without load): a decentralized coordinate search.
///
/// For each parameter in turn, every joint's value is scaled by each
/// factor of the round (x1/4 and x4, then x1/2 and x2, then x0.7 and
/// x1.4) in one run per factor; each joint keeps the value that gave its
/// own lowest MSE; the combination is run and kept only if it is stable and
/// the joints' mean MSE ratio to the current one is below 1. The robust
/// law is tuned as section 5.3 says: first its linear gains with the
/// nonlinear term off (K33 = 0), then K33 from table 5.7's value, with 0
/// among its candidates.
pub fn tune(
    catalog: &Catalog,
    run: &Run,
    start: Law,
    bounds: &[JointBounds],
) -> Result<Tuning, Error> {
    use rayon::prelude::*;
    let m = run.controlled;
    let mut law = start;
    let stages: Vec<Vec<usize>> = match law {
        Law::Pid(_) => vec![vec![0, 1, 2, 3]],
        Law::Robust(_) => vec![vec![0, 1, 2], vec![3]],
    };
    let k33: Vec<f64> = (0..m)
        .map(|i| params_of(&law, i).get(3).copied().unwrap_or(0.0))
        .collect();
    if matches!(law, Law::Robust(_)) {
        for i in 0..m {
            set_param(&mut law, i, 3, 0.0);
        }
    }
    let mut runs = 0;
    let mut current = cost(&simulate(catalog, run, &law, bounds)?);
    runs += 1;
    for (s, stage) in stages.iter().enumerate() {
        if s == 1 {
            let mut with = law.clone();
            for i in 0..m {
                set_param(&mut with, i, 3, k33[i]);
            }
            let c = cost(&simulate(catalog, run, &with, bounds)?);
            runs += 1;
            if better(&c, &current) {
                law = with;
                current = c;
            }
        }
        for factors in [[0.25, 4.0], [0.5, 2.0], [0.7, 1.4]] {
            for &p in stage {
                let candidates: Vec<Law> = factors
                    .iter()
                    .map(|f| {
                        let mut l = law.clone();
                        for i in 0..m {
                            let v = params_of(&law, i)[p];
                            // A parameter at 0 (K33 off) is tried at its table value.
                            let v = if v == 0.0 { k33[i] } else { v };
                            set_param(&mut l, i, p, v * f);
                        }
                        l
                    })
                    .chain((p == 3).then(|| {
                        let mut l = law.clone();
                        for i in 0..m {
                            set_param(&mut l, i, p, 0.0);
                        }
                        l
                    }))
                    .collect();
                let costs: Vec<Option<Vec<f64>>> = candidates
                    .par_iter()
                    .map(|l| simulate(catalog, run, l, bounds).map(|r| cost(&r)))
                    .collect::<Result<_, _>>()?;
                runs += candidates.len();
                let mut mixed = law.clone();
                let mut changed = false;
                for i in 0..m {
                    let mut best = current.as_ref().map_or(f64::INFINITY, |c| c[i]);
                    for (l, c) in candidates.iter().zip(&costs) {
                        if let Some(c) = c
                            && c[i] < best
                        {
                            best = c[i];
                            set_param(&mut mixed, i, p, params_of(l, i)[p]);
                            changed = true;
                        }
                    }
                }
                if changed {
                    let c = cost(&simulate(catalog, run, &mixed, bounds)?);
                    runs += 1;
                    if better(&c, &current) {
                        law = mixed;
                        current = c;
                    }
                }
            }
        }
    }
    Ok(Tuning {
        law,
        mse_deg2: current,
        runs,
    })
}

/// `a` is stable and its mean per-joint MSE ratio to `b` is below 1.
fn better(a: &Option<Vec<f64>>, b: &Option<Vec<f64>>) -> bool {
    match (a, b) {
        (None, _) => false,
        (Some(_), None) => true,
        (Some(a), Some(b)) => {
            let r: f64 =
                a.iter().zip(b).map(|(x, y)| x / y.max(1e-12)).sum::<f64>() / a.len() as f64;
            r < 1.0
        }
    }
}

/// Settings of [`thesis`].
#[derive(Debug, Clone, PartialEq)]
pub struct ThesisOptions {
    /// Control rate of the tuning and of tables 5.3-5.6, Hz.
    pub rate_hz: f64,
    /// Seeded trials per scenario and controller (appendix A: 10).
    pub trials: usize,
    /// Seed of the first trial; trial k uses `seed + k`.
    pub seed: u64,
    /// Rates of the sweep, Hz.
    pub sweep_hz: Vec<f64>,
    /// The robust law's compensation term: as printed, or the
    /// saturation-type reading (see [`mrr_control::DeltaF`]).
    pub delta_f: mrr_control::DeltaF,
}

impl Default for ThesisOptions {
    fn default() -> Self {
        ThesisOptions {
            rate_hz: 1000.0,
            trials: 10,
            seed: 1,
            sweep_hz: vec![50.0, 100.0, 250.0, 500.0, 1000.0],
            delta_f: mrr_control::DeltaF::AsPrinted,
        }
    }
}

/// One joint's row of tables 5.3-5.6.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointRow {
    /// 1-based joint number.
    pub joint: usize,
    /// PID mean of the trials' MSE, deg^2; `None` when a trial diverged.
    pub pid_mse_deg2: Option<f64>,
    /// Robust mean of the trials' MSE, deg^2; `None` when a trial diverged.
    pub robust_mse_deg2: Option<f64>,
    /// Eq. 5.5, %.
    pub improvement_pct: Option<f64>,
    /// The thesis's PID MSE.
    pub thesis_pid_mse: f64,
    /// The thesis's robust MSE.
    pub thesis_robust_mse: f64,
    /// The thesis's improvement, %.
    pub thesis_improvement_pct: f64,
    /// Largest |PID torque| over the trials, N m.
    pub pid_max_torque: f64,
    /// Largest |robust torque| over the trials, N m.
    pub robust_max_torque: f64,
    /// The joint's motor torque limit, N m.
    pub torque_limit: f64,
}

/// One scenario of section 5.2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioResult {
    /// 1 or 2.
    pub configuration: u8,
    /// Assembly id.
    pub assembly: String,
    /// kg.
    pub load_kg: f64,
    /// Hz.
    pub rate_hz: f64,
    /// Rows.
    pub joints: Vec<JointRow>,
}

/// One joint of one trial (appendix A).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialJoint {
    /// 1-based joint number.
    pub joint: usize,
    /// Mean position error, deg.
    pub mean_deg: f64,
    /// Its variance, deg^2.
    pub variance_deg2: f64,
    /// Its standard deviation, deg.
    pub std_deg: f64,
    /// MSE, deg^2.
    pub mse_deg2: f64,
}

/// One trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    /// 1 or 2.
    pub configuration: u8,
    /// kg.
    pub load_kg: f64,
    /// Controller.
    pub controller: Kind,
    /// 1-based trial number.
    pub trial: usize,
    /// Its seed.
    pub seed: u64,
    /// It stayed stable.
    pub stable: bool,
    /// Per joint.
    pub joints: Vec<TrialJoint>,
}

/// One rate of the sweep, one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Hz.
    pub rate_hz: f64,
    /// 1 or 2.
    pub configuration: u8,
    /// kg.
    pub load_kg: f64,
    /// Per joint; `None`: diverged.
    pub pid_mse_deg2: Option<Vec<f64>>,
    /// Per joint; `None`: diverged.
    pub robust_mse_deg2: Option<Vec<f64>>,
}

/// Section 5.1: one smallest joint with the observer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingleJoint {
    /// kg.
    pub load_kg: f64,
    /// The run.
    pub result: RunResult,
}

/// Everything `mrr experiment thesis` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThesisResult {
    /// Control rate of the tables, Hz.
    pub rate_hz: f64,
    /// The robust law's compensation term.
    pub delta_f: mrr_control::DeltaF,
    /// The tuned PID (configuration 1 without load).
    pub pid_tuning: Tuning,
    /// The tuned robust law (configuration 1 without load).
    pub robust_tuning: Tuning,
    /// Tables 5.3-5.6.
    pub scenarios: Vec<ScenarioResult>,
    /// Appendix A.
    pub trials: Vec<Trial>,
    /// MSE against control rate, every scenario.
    pub sweep: Vec<SweepPoint>,
    /// The single-joint tuning of section 5.1 (robust law, observer velocity).
    pub single_joint_tuning: Tuning,
    /// Section 5.1 without and with load.
    pub single_joint: Vec<SingleJoint>,
}

fn model_of(catalog: &Catalog, id: &str) -> Result<Model, Error> {
    Ok(Model::new(&mrr_assembly::resolve(catalog, id)?)?)
}

/// Section 5.1's run: the smallest joint on its stand, 1/20 Hz and 90 deg,
/// one period, observer velocities (gain 200 /s) at `rate_hz`.
pub fn single_joint_run(load_kg: f64, rate_hz: f64, seed: u64) -> Run {
    Run {
        controlled: 1,
        trajectory: Sinusoid {
            amplitude: 90f64.to_radians(),
            period: 20.0,
            offset: 0.0,
        },
        duration: 20.0,
        velocity: VelocitySource::Observer(200.0),
        trace_every: (rate_hz / 20.0).round().max(1.0) as usize,
        ..Run::esi("small-bench", load_kg, rate_hz, seed)
    }
}

/// Chapter 5 in simulation: tune each controller once on configuration 1
/// without load, then run the four scenarios with those parameters
/// (`trials` seeds each), the rate sweep, and section 5.1.
pub fn thesis(catalog: &Catalog, opts: &ThesisOptions) -> Result<ThesisResult, Error> {
    use rayon::prelude::*;
    let rate = opts.rate_hz;
    let traj = Run::esi("esi-config1", 0.0, rate, 0).trajectory;
    let mut bounds = Vec::new();
    for id in ["esi-config1", "esi-config2"] {
        bounds.push(bounds_for(
            catalog,
            &model_of(catalog, id)?,
            &traj,
            3,
            THESIS_LOAD_KG,
        )?);
    }
    let tune_run = Run::esi("esi-config1", 0.0, rate, opts.seed.wrapping_sub(1));
    let start = |k| with_delta_f(initial(k, &bounds[0][..3]), opts.delta_f);
    let (pid_tuning, robust_tuning) = rayon::join(
        || tune(catalog, &tune_run, start(Kind::Pid), &bounds[0]),
        || tune(catalog, &tune_run, start(Kind::Robust), &bounds[0]),
    );
    let (pid_tuning, robust_tuning) = (pid_tuning?, robust_tuning?);
    let law = |k: Kind| match k {
        Kind::Pid => &pid_tuning.law,
        Kind::Robust => &robust_tuning.law,
    };
    // Every (scenario, controller, trial) run, in parallel, in a fixed order.
    let jobs: Vec<(usize, Kind, usize)> = (0..SCENARIOS.len())
        .flat_map(|s| {
            [Kind::Pid, Kind::Robust]
                .into_iter()
                .flat_map(move |k| (0..opts.trials).map(move |t| (s, k, t)))
        })
        .collect();
    let results: Vec<RunResult> = jobs
        .par_iter()
        .map(|&(s, k, t)| {
            let (c, id, load) = SCENARIOS[s];
            let run = Run::esi(id, load, rate, opts.seed + t as u64);
            simulate(catalog, &run, law(k), &bounds[usize::from(c) - 1])
        })
        .collect::<Result<_, _>>()?;
    let mut trials = Vec::new();
    for (&(s, k, t), r) in jobs.iter().zip(&results) {
        let (c, _, load) = SCENARIOS[s];
        trials.push(Trial {
            configuration: c,
            load_kg: load,
            controller: k,
            trial: t + 1,
            seed: opts.seed + t as u64,
            stable: r.stable,
            joints: (0..3)
                .map(|i| TrialJoint {
                    joint: i + 1,
                    mean_deg: r.mean_deg[i],
                    variance_deg2: r.variance_deg2[i],
                    std_deg: r.variance_deg2[i].sqrt(),
                    mse_deg2: r.mse_deg2[i],
                })
                .collect(),
        });
    }
    let scenarios = SCENARIOS
        .iter()
        .enumerate()
        .map(|(s, &(c, id, load))| {
            let of = |k: Kind| -> Vec<&RunResult> {
                jobs.iter()
                    .zip(&results)
                    .filter(|((js, jk, _), _)| *js == s && *jk == k)
                    .map(|(_, r)| r)
                    .collect()
            };
            let (pid, rob) = (of(Kind::Pid), of(Kind::Robust));
            let mean = |rs: &[&RunResult], i: usize| {
                rs.iter()
                    .all(|r| r.stable)
                    .then(|| rs.iter().map(|r| r.mse_deg2[i]).sum::<f64>() / rs.len().max(1) as f64)
            };
            let peak = |rs: &[&RunResult], i: usize| {
                rs.iter().map(|r| r.max_torque[i]).fold(0.0, f64::max)
            };
            ScenarioResult {
                configuration: c,
                assembly: id.into(),
                load_kg: load,
                rate_hz: rate,
                joints: (0..3)
                    .map(|i| {
                        let (p, r) = (mean(&pid, i), mean(&rob, i));
                        let th = THESIS_TABLES[s][i];
                        JointRow {
                            joint: i + 1,
                            pid_mse_deg2: p,
                            robust_mse_deg2: r,
                            improvement_pct: p.zip(r).map(|(p, r)| (p - r) / p * 100.0),
                            thesis_pid_mse: th.0,
                            thesis_robust_mse: th.1,
                            thesis_improvement_pct: th.2,
                            pid_max_torque: peak(&pid, i),
                            robust_max_torque: peak(&rob, i),
                            torque_limit: bounds[usize::from(c) - 1][i].torque_limit,
                        }
                    })
                    .collect(),
            }
        })
        .collect();
    let sweep_jobs: Vec<(f64, usize, Kind)> = opts
        .sweep_hz
        .iter()
        .flat_map(|&f| {
            (0..SCENARIOS.len()).flat_map(move |s| [Kind::Pid, Kind::Robust].map(|k| (f, s, k)))
        })
        .collect();
    let sweep_runs: Vec<RunResult> = sweep_jobs
        .par_iter()
        .map(|&(f, s, k)| {
            let (c, id, load) = SCENARIOS[s];
            simulate(
                catalog,
                &Run::esi(id, load, f, opts.seed),
                law(k),
                &bounds[usize::from(c) - 1],
            )
        })
        .collect::<Result<_, _>>()?;
    let sweep = sweep_jobs
        .chunks(2)
        .zip(sweep_runs.chunks(2))
        .map(|(j, r)| {
            let (c, _, load) = SCENARIOS[j[0].1];
            SweepPoint {
                rate_hz: j[0].0,
                configuration: c,
                load_kg: load,
                pid_mse_deg2: cost(&r[0]),
                robust_mse_deg2: cost(&r[1]),
            }
        })
        .collect();
    // Section 5.1: its own robot, so its own tuning, on the unloaded case.
    let bench = model_of(catalog, "small-bench")?;
    let sj_traj = single_joint_run(0.0, rate, 0).trajectory;
    let sj_bounds = bounds_for(catalog, &bench, &sj_traj, 1, THESIS_LOAD_KG)?;
    let single_joint_tuning = tune(
        catalog,
        &Run {
            trace_every: 0,
            ..single_joint_run(0.0, rate, opts.seed)
        },
        with_delta_f(initial(Kind::Robust, &sj_bounds), opts.delta_f),
        &sj_bounds,
    )?;
    let single_joint = [0.0, THESIS_LOAD_KG]
        .par_iter()
        .map(|&load| {
            simulate(
                catalog,
                &single_joint_run(load, rate, opts.seed),
                &single_joint_tuning.law,
                &sj_bounds,
            )
            .map(|result| SingleJoint {
                load_kg: load,
                result,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(ThesisResult {
        rate_hz: rate,
        delta_f: opts.delta_f,
        pid_tuning,
        robust_tuning,
        scenarios,
        trials,
        sweep,
        single_joint_tuning,
        single_joint,
    })
}
