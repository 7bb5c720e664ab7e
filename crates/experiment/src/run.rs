//! One simulated run: the plant at [`PLANT_HZ`], the sampled controller,
//! zero-order hold, braked load joints, and what the run measured.

use crate::{Error, Law, PLANT_HZ, check_rate};
use mrr_catalog::Catalog;
use mrr_control::{
    Config, JointBounds, JointLaw, JointState, MotionBounds, Observer, Pid, Robust, Sinusoid,
    Trajectory, Tube, VelocityNoise, joint_bounds,
};
use mrr_dynamics::{FlexJoint, Payload, Reading, SensorConfig, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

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
    /// Every joint's friction (link and motor side) times this, before
    /// the trial's spread: the disturbance sweep's magnitude (1: the
    /// catalog's).
    pub friction_scale: f64,
    /// The controller reads a link encoder; without one (as on the ESI
    /// drives, which report motor position) the link angle is `theta / N`
    /// and the flexspline deflection is not observed.
    pub link_encoder: bool,
    /// Keep a trace every this many control cycles (0: none).
    pub trace_every: usize,
    /// Control periods between a reading and the torque computed from it
    /// taking effect: 0, or 1 for a bus loop that reads at one SYNC and
    /// applies at the next (the drives' CiA 402 cyclic synchronous mode).
    pub delay_periods: u8,
    /// Time constant of the first-order filter on the differenced
    /// velocities, s (0: none).
    pub velocity_filter_s: f64,
    /// The robot is under way on the trajectory at `t = 0`: the link
    /// velocities are the desired ones and the motors turn with them
    /// (section 5.2 captured one period of a run under way; eq. 5.3 starts
    /// at full speed, so a start from rest is a velocity step). Otherwise
    /// it starts at rest.
    pub start_moving: bool,
    /// The error tube the run is supervised to stay in, per controlled
    /// joint (empty: none). A joint that leaves it stops the run with a
    /// reaction ([`RunResult::reaction`]).
    pub tube: Vec<Tube>,
}

/// The relative spread of each joint's friction between trials (uniform
/// in `1 +- spread`): the run-to-run variation of a real joint. assumed:
/// the thesis's ten trials per scenario show it without a figure.
pub const FRICTION_SPREAD: f64 = 0.1;

/// The velocity filter of the drives, s. assumed: chapter 5's drives
/// report a differentiated, filtered velocity without saying how; 5 ms is
/// the usual first-order velocity filter of a servo drive.
pub const VELOCITY_FILTER_S: f64 = 0.005;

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
            friction_spread: FRICTION_SPREAD,
            friction_scale: 1.0,
            trace_every: 0,
            link_encoder: true,
            delay_periods: 0,
            velocity_filter_s: 0.0,
            start_moving: false,
            tube: Vec::new(),
        }
    }

    /// The filter coefficient `a` of the velocity filter at this run's
    /// rate: `v_k = a v_(k-1) + (1 - a) raw_k`, the exact discretization
    /// of a first-order lag (0: no filter).
    pub fn velocity_filter(&self) -> f64 {
        if self.velocity_filter_s > 0.0 {
            (-1.0 / (self.rate_hz * self.velocity_filter_s)).exp()
        } else {
            0.0
        }
    }

    /// The loop timing of the stability analysis for this run.
    pub fn timing(&self) -> mrr_control::Timing {
        mrr_control::Timing {
            delay: self.delay_periods > 0,
            velocity_filter: self.velocity_filter(),
        }
    }
}

impl Run {
    /// The run of the controller a bounds file configures: its assembly
    /// with every joint controlled, at its rate, along its trajectory for
    /// one period, with `load_kg` at the tool (at most the file's payload)
    /// and the seed's trial; noise and friction spread as [`Run::esi`], a
    /// link encoder for the robust law only, as the drive nodes have it.
    /// Refused: a file with an out-of-range value (every one named), a load
    /// its bounds do not cover, a rate that does not divide [`PLANT_HZ`].
    pub fn from_file(
        file: &mrr_control::BoundsFile,
        load_kg: f64,
        seed: u64,
    ) -> Result<Run, Error> {
        let sine = file.checked_trajectory().map_err(|why| Error::Config {
            name: "bounds",
            why,
        })?;
        if !(load_kg.is_finite() && (0.0..=file.payload_max_kg).contains(&load_kg)) {
            return Err(Error::Config {
                name: "load_kg",
                why: format!(
                    "{load_kg} kg: the bounds cover loads from 0 to {} kg",
                    file.payload_max_kg
                ),
            });
        }
        let rate = file.controller.rate_hz;
        check_rate("controller.rate_hz", rate)?;
        Ok(Run {
            controlled: file.joints.len(),
            trajectory: sine.sinusoid(0.0),
            duration: sine.period,
            // As the drive nodes serve them: the PID reads the motor
            // encoder, the robust law the link encoder too (0x60E4).
            link_encoder: file.controller.law == mrr_control::LawKind::Robust,
            ..Run::esi(&file.assembly, load_kg, rate, seed)
        })
    }

    /// What this run's velocity readings are made of on a joint of
    /// `ratio`: the 18-bit link encoder (or the 20-bit motor encoder over
    /// the ratio without one), the run's noise, differences over its period.
    pub fn velocity_noise(&self, ratio: f64) -> VelocityNoise {
        let motor = std::f64::consts::TAU / f64::from(SensorConfig::default().motor_counts_per_rev);
        VelocityNoise {
            rate_hz: self.rate_hz,
            link_resolution: if self.link_encoder {
                std::f64::consts::TAU / f64::from(LINK_COUNTS)
            } else {
                motor / ratio
            },
            motor_resolution: motor,
            noise_std: self.noise_std,
            velocity_filter: self.velocity_filter(),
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
    /// Total variation of the commanded motor torque per second,
    /// `sum |tau_k - tau_(k-1)| / duration`, N m/s: how much the command
    /// moves, chatter included.
    pub torque_variation: Vec<f64>,
    /// Every state stayed finite and every error below 90 deg.
    pub stable: bool,
    /// Largest `[|e|, |e'|, |e''|]` of each joint's true link motion
    /// against the desired, over every plant step, rad, rad/s, rad/s^2.
    pub excursion: Vec<[f64; 3]>,
    /// Each joint's largest excursion relative to its tube
    /// ([`Tube::ratio`]); at most 1: the joint stayed in its tube, so the
    /// bounds held for the run. `None` without a tube.
    pub tube_ratio: Vec<Option<f64>>,
    /// The robust law's saturation term `u1` (4.41): the RMS of `u1` over
    /// the RMS of the commanded torque, per joint (`None`: not the robust
    /// law).
    pub robust_share: Vec<Option<f64>>,
    /// The largest `beta` (4.27) the robust law computed, N m (`None`:
    /// not the robust law).
    pub beta_max: Vec<Option<f64>>,
    /// The supervision's reaction, if the run ended in one: which joint
    /// left its tube, when, and by how much.
    pub reaction: Option<String>,
    /// The trace, if asked for.
    pub trace: Vec<TracePoint>,
}

/// The bounds for `run`'s scenario: its assembly, its trajectory on the
/// controlled joints (the braked joints are still), payloads 0 to
/// `payload_max`, over the desired motion alone.
pub fn bounds_for(
    catalog: &Catalog,
    model: &Model,
    trajectory: &Sinusoid,
    controlled: usize,
    payload_max: f64,
) -> Result<Vec<JointBounds>, Error> {
    bounds_in_tube(catalog, model, trajectory, controlled, payload_max, None)
}

/// [`bounds_for`] over the closed loop's region: the desired motion in
/// `tube` (with the trials' friction spread, [`FRICTION_SPREAD`]), or the
/// desired motion alone with the catalog's friction when `tube` is `None`.
pub fn bounds_in_tube(
    catalog: &Catalog,
    model: &Model,
    trajectory: &Sinusoid,
    controlled: usize,
    payload_max: f64,
    tube: Option<Tube>,
) -> Result<Vec<JointBounds>, Error> {
    let n = model.dof();
    let still = MotionBounds {
        velocity: 0.0,
        acceleration: 0.0,
        jerk: 0.0,
    };
    let moving = MotionBounds::sinusoid(trajectory.amplitude, trajectory.period);
    let (tube, spread) = tube.map_or((Tube::NONE, 0.0), |t| (t, FRICTION_SPREAD));
    let cfg = Config {
        payload_max,
        motion: (0..n)
            .map(|i| if i < controlled { moving } else { still })
            .collect(),
        tube: (0..n)
            .map(|i| if i < controlled { tube } else { Tube::NONE })
            .collect(),
        friction_spread: spread,
        ..Config::for_sinusoid(n, trajectory.amplitude, trajectory.period)
    };
    Ok(joint_bounds(model, catalog, &cfg)?)
}

/// The tubes of the first `m` joints' bounds: what a run supervised on
/// them enforces (`Run::tube`).
pub fn tubes(bounds: &[JointBounds], m: usize) -> Vec<Tube> {
    bounds[..m].iter().map(|b| b.tube).collect()
}

/// Brake of a load joint: motor-side hold, N m per motor rad and per motor rad/s.
const BRAKE: (f64, f64) = (2.0, 0.02);

/// Counts of the 18-bit link encoder.
const LINK_COUNTS: u32 = 1 << 18;

/// Refuse a run that does not fit its assembly, its bounds or its law.
fn check(run: &Run, law: &Law, n: usize, bounds: &[JointBounds]) -> Result<(), Error> {
    let m = run.controlled;
    if m == 0 || m > n || bounds.len() != n {
        return Err(Error::Config {
            name: "controlled, bounds",
            why: format!("{m} controlled joints of {n}, {} bounds", bounds.len()),
        });
    }
    check_rate("rate_hz", run.rate_hz)?;
    // A run of no control cycle would report an MSE over nothing.
    if !(run.duration.is_finite() && (run.duration * run.rate_hz).round() >= 1.0) {
        return Err(Error::Config {
            name: "duration",
            why: format!(
                "{} s at {} Hz is not one control cycle",
                run.duration, run.rate_hz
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
    if run.delay_periods > 1 {
        return Err(Error::Config {
            name: "delay_periods",
            why: format!("{}: 0 or 1 period", run.delay_periods),
        });
    }
    if !(run.friction_scale.is_finite() && run.friction_scale >= 0.0) {
        return Err(Error::Config {
            name: "friction_scale",
            why: format!("{}: must be finite and >= 0", run.friction_scale),
        });
    }
    if !(run.velocity_filter_s.is_finite() && run.velocity_filter_s >= 0.0) {
        return Err(Error::Config {
            name: "velocity_filter_s",
            why: format!("{} s: must be finite and >= 0", run.velocity_filter_s),
        });
    }
    if !run.tube.is_empty() && run.tube.len() != m {
        return Err(Error::Config {
            name: "tube",
            why: format!("{} tubes for {m} controlled joints", run.tube.len()),
        });
    }
    let tube: Vec<String> = (run.tube.iter().enumerate())
        .flat_map(|(i, t)| t.problems(&format!("tube[{i}].")))
        .collect();
    if !tube.is_empty() {
        return Err(Error::Config {
            name: "tube",
            why: tube.join("; "),
        });
    }
    Ok(())
}

/// The trial's joints: each joint's link and motor friction scaled by a
/// seeded factor in `1 +- friction_spread`.
fn trial_joints(model: &Model, catalog: &Catalog, run: &Run) -> Result<Vec<FlexJoint>, Error> {
    let mut joints = flex_joints(model, catalog)?;
    let mut rng = ChaCha8Rng::seed_from_u64(run.seed);
    for j in &mut joints {
        let s = run.friction_spread;
        let (a, b) = (
            run.friction_scale * rng.random_range(1.0 - s..=1.0 + s),
            run.friction_scale * rng.random_range(1.0 - s..=1.0 + s),
        );
        for (f, k) in [(&mut j.link_friction, a), (&mut j.motor_friction, b)] {
            f.coulomb *= k;
            f.viscous *= k;
            f.stribeck *= k;
        }
    }
    Ok(joints)
}

/// The plant of a run, at rest at q = 0, with 18-bit link encoders.
fn plant(model: &Model, joints: Vec<FlexJoint>, run: &Run) -> Simulator {
    let payload = (run.load_kg > 0.0).then(|| Payload::point(run.load_kg));
    let mut sim = Simulator::new(
        model,
        payload.as_ref(),
        joints,
        SimConfig {
            rate_hz: PLANT_HZ,
            seed: run.seed,
            sensors: SensorConfig {
                link_counts_per_rev: Some(LINK_COUNTS),
                noise_std: run.noise_std,
                ..SensorConfig::default()
            },
        },
    );
    let n = model.dof();
    sim.set_rest(&vec![0.0; n]);
    if run.start_moving {
        let v0 = run.trajectory.sample(0.0)[1];
        let qd: Vec<f64> = (0..n)
            .map(|i| if i < run.controlled { v0 } else { 0.0 })
            .collect();
        let theta_d: Vec<f64> = (0..n).map(|i| sim.joints()[i].ratio * qd[i]).collect();
        let (q, theta) = (sim.q().to_vec(), sim.theta().to_vec());
        sim.set_state(&q, &qd, &theta, &theta_d);
    }
    sim.set_end_stops_at_limits(model);
    sim
}

/// The controllers of the first `m` joints.
fn laws(law: &Law, bounds: &[JointBounds], ratios: &[f64], m: usize, dt: f64) -> Vec<JointLaw> {
    (0..m)
        .map(|i| match law {
            Law::Pid(g) => JointLaw::Pid(Pid::new(g[i], ratios[i], bounds[i].torque_limit, dt)),
            Law::Robust(p) => JointLaw::Robust(Robust::new(&bounds[i], p[i])),
        })
        .collect()
}

/// What the controller reads of one joint at a control instant, and the
/// encoder differences it takes its velocities from.
struct Sensing {
    reading: Reading,
    theta0: Vec<f64>,
    ratios: Vec<f64>,
    last_q: Vec<f64>,
    last_th: Vec<f64>,
    /// The filtered velocities (link, motor) per joint.
    filtered: Vec<(f64, f64)>,
    /// The filter coefficient ([`Run::velocity_filter`]).
    filter: f64,
    /// The velocities the drives report at the first instant, before any
    /// difference (link, motor): those of the start.
    initial: Vec<(f64, f64)>,
    link_encoder: bool,
    dt: f64,
}

impl Sensing {
    /// The sensing of `sim` at its start: the motor angles and the
    /// velocities it starts with.
    fn new(sim: &Simulator, ratios: Vec<f64>, run: &Run, dt: f64) -> Sensing {
        let n = ratios.len();
        Sensing {
            reading: Reading::new(n),
            theta0: sim.theta().to_vec(),
            ratios,
            last_q: vec![0.0; n],
            last_th: vec![0.0; n],
            filtered: vec![(0.0, 0.0); n],
            filter: run.velocity_filter(),
            initial: (0..n).map(|i| (sim.qd()[i], sim.theta_d()[i])).collect(),
            link_encoder: run.link_encoder,
            dt,
        }
    }

    /// Joint `i`'s (link angle, link velocity, motor angle, motor velocity)
    /// from this instant's reading; velocities are differences over the
    /// period (at the first instant, `first`, the start's), then filtered.
    fn joint(&mut self, sim: &Simulator, i: usize, first: bool) -> (f64, f64, f64, f64) {
        let th = sim.motor_angle_of(self.reading.motor_counts[i]);
        let q = if self.link_encoder {
            (self.reading.link_counts[i] as f64 + 0.5) * std::f64::consts::TAU
                / f64::from(LINK_COUNTS)
        } else {
            // The start is at q0 = 0.
            (th - self.theta0[i]) / self.ratios[i]
        };
        let (qd, thd) = if first {
            self.filtered[i] = self.initial[i];
            self.initial[i]
        } else {
            (
                (q - self.last_q[i]) / self.dt,
                (th - self.last_th[i]) / self.dt,
            )
        };
        self.last_q[i] = q;
        self.last_th[i] = th;
        let a = self.filter;
        let f = &mut self.filtered[i];
        *f = (a * f.0 + (1.0 - a) * qd, a * f.1 + (1.0 - a) * thd);
        let (qd, thd) = *f;
        // With a link encoder both angles are absolute on the plant
        // (theta = N (q + delta)), so the law sees the true deflection,
        // gravity's included; without one, delta is unobserved and reads 0.
        let th = if self.link_encoder {
            th
        } else {
            th - self.theta0[i]
        };
        (q, qd, th, thd)
    }
}

/// Running sums of the position error, per controlled joint.
struct Tally {
    out: RunResult,
    sum: Vec<f64>,
    sum2: Vec<f64>,
    last_tau: Vec<Option<f64>>,
    /// Sums of `u1^2` and of `tau^2` (robust law).
    u1_sq: Vec<f64>,
    tau_sq: Vec<f64>,
}

impl Tally {
    fn new(bounds: &[JointBounds], m: usize) -> Self {
        Tally {
            out: RunResult {
                mse_deg2: vec![0.0; m],
                mean_deg: vec![0.0; m],
                variance_deg2: vec![0.0; m],
                max_error_deg: vec![0.0; m],
                max_torque: vec![0.0; m],
                torque_limit: bounds[..m].iter().map(|b| b.torque_limit).collect(),
                saturated_fraction: vec![0.0; m],
                torque_variation: vec![0.0; m],
                stable: true,
                excursion: vec![[0.0; 3]; m],
                tube_ratio: vec![None; m],
                robust_share: vec![None; m],
                beta_max: vec![None; m],
                reaction: None,
                trace: Vec::new(),
            },
            sum: vec![0.0; m],
            sum2: vec![0.0; m],
            last_tau: vec![None; m],
            u1_sq: vec![0.0; m],
            tau_sq: vec![0.0; m],
        }
    }

    /// The robust law's parts of joint `i`'s command.
    fn robust_term(&mut self, i: usize, tau: f64, u1: f64, beta: f64) {
        self.u1_sq[i] += u1 * u1;
        self.tau_sq[i] += tau * tau;
        let b = self.out.beta_max[i].get_or_insert(0.0);
        *b = b.max(beta);
    }

    /// Eq. 5.4 on the true link angle, which the simulation knows.
    fn error(&mut self, i: usize, e_deg: f64) {
        self.sum[i] += e_deg;
        self.sum2[i] += e_deg * e_deg;
        self.out.max_error_deg[i] = self.out.max_error_deg[i].max(e_deg.abs());
    }

    fn torque(&mut self, i: usize, tau: f64, limit: f64) {
        self.out.max_torque[i] = self.out.max_torque[i].max(tau.abs());
        if let Some(last) = self.last_tau[i].replace(tau) {
            self.out.torque_variation[i] += (tau - last).abs();
        }
        if tau.abs() >= limit {
            self.out.saturated_fraction[i] += 1.0;
        }
    }

    fn finish(mut self, cycles: usize, dt: f64) -> RunResult {
        let k = cycles.max(1) as f64;
        let o = &mut self.out;
        for i in 0..o.mse_deg2.len() {
            o.mse_deg2[i] = self.sum2[i] / k;
            o.mean_deg[i] = self.sum[i] / k;
            o.variance_deg2[i] = (self.sum2[i] / k - (self.sum[i] / k).powi(2)).max(0.0);
            o.saturated_fraction[i] /= k;
            o.torque_variation[i] /= k * dt;
            if o.beta_max[i].is_some() {
                o.robust_share[i] = Some(if self.tau_sq[i] > 0.0 {
                    (self.u1_sq[i] / self.tau_sq[i]).sqrt()
                } else {
                    0.0
                });
            }
        }
        self.out
    }
}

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
    check(run, law, n, bounds)?;
    let m = run.controlled;
    let per = (PLANT_HZ / run.rate_hz).round() as usize;
    let dt = 1.0 / run.rate_hz;
    let joints = trial_joints(&model, catalog, run)?;
    let ratios: Vec<f64> = joints.iter().map(|j| j.ratio).collect();
    let mut sim = plant(&model, joints, run);
    let mut trial = Trial {
        run,
        bounds,
        m,
        laws: laws(law, bounds, &ratios, m, dt),
        observers: (0..m)
            .map(|_| match run.velocity {
                VelocitySource::Observer(k) => Observer::new(k, dt),
                VelocitySource::Difference => Observer::new(0.0, dt),
            })
            .collect(),
        sensing: Sensing::new(&sim, ratios, run, dt),
        tally: Tally::new(bounds, m),
        tau: vec![0.0; n],
    };
    // The torque applied over the coming period (the last instant's, with
    // one period of delay; none before the first).
    let mut applied = vec![0.0; n];
    let cycles = (run.duration * run.rate_hz).round() as usize;
    let mut watch = Watch::new(sim.qd(), m);
    // The cycles that ran: a diverged run's figures are over these only.
    let mut ran = 0;
    for j in 0..cycles {
        ran += 1;
        let t = j as f64 * dt;
        let d = trial.compute(&mut sim, j, t);
        let tau = &trial.tau;
        if run.trace_every > 0 && j % run.trace_every == 0 {
            let point = trace_point(&sim, t, &d, &tau[..m]);
            trial.tally.out.trace.push(point);
        }
        // The first command applies at once: the drives enable on it
        // (with one period of delay, a loop's first period would otherwise
        // run with no torque, the motors let go).
        if run.delay_periods == 0 || j == 0 {
            applied[..m].copy_from_slice(&tau[..m]);
        }
        let hold = Hold {
            theta0: &trial.sensing.theta0,
            m,
            per,
            t0: t,
            trajectory: &run.trajectory,
            tube: &run.tube,
        };
        let left = hold.run(&mut sim, &mut applied, &mut watch);
        if run.delay_periods > 0 {
            applied[..m].copy_from_slice(&tau[..m]);
        }
        if let Some(why) = left {
            trial.tally.out.reaction = Some(why);
            break;
        }
        if !on_track(&sim, run, m, t + dt) {
            trial.tally.out.stable = false;
            break;
        }
    }
    Ok(trial.finish(&watch, ran, dt))
}

/// A simulation's controllers, what they sense and what they are scored
/// by, cycle by cycle.
struct Trial<'a> {
    run: &'a Run,
    bounds: &'a [JointBounds],
    /// The joints controlled, from the base.
    m: usize,
    laws: Vec<JointLaw>,
    observers: Vec<Observer>,
    sensing: Sensing,
    tally: Tally,
    /// The torque computed this instant.
    tau: Vec<f64>,
}

impl Trial<'_> {
    /// Cycle `j` at `t`: the encoders read, and each controlled joint's
    /// law stepped on the desired motion from its sensed state, its error,
    /// robust term and torque tallied. Returns the desired motion.
    #[inline]
    fn compute(&mut self, sim: &mut Simulator, j: usize, t: f64) -> [f64; 4] {
        let (run, m) = (self.run, self.m);
        sim.read(&mut self.sensing.reading);
        let d = run.trajectory.sample(t);
        for i in 0..self.tau.len() {
            let (q, qd, theta, theta_d) = self.sensing.joint(sim, i, j == 0);
            if i >= m {
                continue;
            }
            self.tally.error(i, (d[0] - sim.q()[i]).to_degrees());
            let qd = match run.velocity {
                VelocitySource::Difference => qd,
                VelocitySource::Observer(_) => d[1] - self.observers[i].update(d[0] - q),
            };
            let s = JointState {
                q,
                qd,
                theta,
                theta_d,
            };
            let (command, robust) = self.laws[i].step_parts(&d, &s);
            self.tau[i] = command;
            if let Some(parts) = robust {
                self.tally.robust_term(i, command, parts.u1, parts.beta);
            }
            self.tally
                .torque(i, self.tau[i], self.bounds[i].torque_limit);
        }
        d
    }

    /// The result of the `ran` cycles, with the true motion's largest
    /// excursions `watch` saw and each joint's against its tube.
    fn finish(mut self, watch: &Watch, ran: usize, dt: f64) -> RunResult {
        let (run, m) = (self.run, self.m);
        let tally = &mut self.tally;
        tally.out.excursion = watch.largest.clone();
        tally.out.tube_ratio = (0..m)
            .map(|i| run.tube.get(i).map(|t| t.ratio(watch.largest[i])))
            .collect();
        self.tally.finish(ran, dt)
    }
}

/// The true link motion's largest errors against the desired, watched at
/// every plant step (the accelerations by differences of the true
/// velocities over one step).
struct Watch {
    last_qd: Vec<f64>,
    largest: Vec<[f64; 3]>,
}

impl Watch {
    fn new(qd: &[f64], m: usize) -> Self {
        Watch {
            last_qd: qd.to_vec(),
            largest: vec![[0.0; 3]; m],
        }
    }
}

/// One control period of the plant.
struct Hold<'a> {
    theta0: &'a [f64],
    m: usize,
    per: usize,
    t0: f64,
    trajectory: &'a Sinusoid,
    tube: &'a [Tube],
}

impl Hold<'_> {
    /// The commands held (zero-order hold), the load joints `m..` braked at
    /// their start, `per` plant steps, each joint's errors watched; the
    /// first joint to leave its tube stops the period with the reason.
    fn run(&self, sim: &mut Simulator, tau: &mut [f64], watch: &mut Watch) -> Option<String> {
        let h = sim.dt();
        for k in 0..self.per {
            for i in self.m..tau.len() {
                let e = self.theta0[i] - sim.theta()[i];
                tau[i] = BRAKE.0 * e - BRAKE.1 * sim.theta_d()[i];
            }
            sim.set_motor_torque(tau);
            sim.step();
            let t = self.t0 + (k + 1) as f64 * h;
            let d = self.trajectory.sample(t);
            for i in 0..self.m {
                let qd = sim.qd()[i];
                let e = [
                    d[0] - sim.q()[i],
                    d[1] - qd,
                    d[2] - (qd - watch.last_qd[i]) / h,
                ];
                watch.last_qd[i] = qd;
                let w = &mut watch.largest[i];
                for (w, e) in w.iter_mut().zip(e) {
                    *w = w.max(e.abs());
                }
                if let Some(tube) = self.tube.get(i)
                    && tube.ratio(e) > 1.0
                {
                    return Some(format!(
                        "joint {} left its error tube at {t:.4} s: error {:.4} rad, {:.4} rad/s, \
                         {:.3} rad/s^2 against {:.4}, {:.4}, {:.3}",
                        i + 1,
                        e[0].abs(),
                        e[1].abs(),
                        e[2].abs(),
                        tube.position,
                        tube.velocity,
                        tube.acceleration
                    ));
                }
            }
        }
        None
    }
}

fn trace_point(sim: &Simulator, t: f64, d: &[f64; 4], tau: &[f64]) -> TracePoint {
    let m = tau.len();
    TracePoint {
        t,
        position_error: (0..m).map(|i| d[0] - sim.q()[i]).collect(),
        velocity_error: (0..m).map(|i| d[1] - sim.qd()[i]).collect(),
        torque: tau.to_vec(),
        deflection: (0..m).map(|i| sim.deflection(i)).collect(),
    }
}

/// Every state finite and every controlled joint within 90 deg of the
/// desired angle at `t`; otherwise the run diverged.
fn on_track(sim: &Simulator, run: &Run, m: usize, t: f64) -> bool {
    let (q, want) = (sim.q(), run.trajectory.sample(t)[0]);
    q.iter().all(|v| v.is_finite())
        && q[..m]
            .iter()
            .all(|qi| (want - qi).abs() <= 90f64.to_radians())
}
