//! One simulated run: the plant at [`PLANT_HZ`], the sampled controller,
//! zero-order hold, braked load joints, and what the run measured.

mod sensing;
mod setup;
mod simulate;
mod tally;

pub use simulate::simulate;

#[cfg(doc)]
use crate::PLANT_HZ;
use crate::{Error, check_rate};
use mrr_catalog::Catalog;
use mrr_control::{Config, JointBounds, MotionBounds, Sinusoid, Tube, VelocityNoise, joint_bounds};
use mrr_dynamics::SensorConfig;
use mrr_kinematics::Model;
use serde::{Deserialize, Serialize};

/// Counts of the 18-bit link encoder.
const LINK_COUNTS: u32 = 1 << 18;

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
