//! The decentralized robust joint controller of thesis chapter 4: its joint
//! bounds, the control law, a PID baseline, the velocity observer of eqs.
//! 5.1-5.2, and desired trajectories.
//!
//! Each joint's controller knows nothing about the rest of the robot but
//! bounds: on its link-side inertia (eq. 4.8), friction (4.9), flexspline
//! stiffness (4.10) and disturbance (4.11: gravity and the coupling torque
//! of the other joints' motion). [`joint_bounds`] proves them for an
//! assembly over its whole joint box, motion box and payload range (branch
//! and bound with interval arithmetic), and builds the constants of the
//! control law from them: K10 to K13
//! (4.15-4.16), K20 to K23 (4.26-4.27), K30, K31 and their primed forms
//! (4.35-4.39), all in this crate's units (ARCHITECTURE.md maps them to the
//! thesis's).
//!
//! The bounds are proofs, not samples: each is the highest upper bound of
//! an interval enclosure left when the search stops, and each comes with
//! its tightness (the largest value found over the bound). The tests try to
//! break them with an optimizer that climbs toward each maximum.
//!
//! ```
//! let catalog = mrr_catalog::embedded().unwrap();
//! let asm = mrr_assembly::resolve(&catalog, "puma").unwrap();
//! let model = mrr_kinematics::Model::new(&asm).unwrap();
//! let config = mrr_control::Config::for_sinusoid(3, 90f64.to_radians(), 10.0);
//! let b = mrr_control::joint_bounds(&model, &catalog, &config).unwrap();
//! assert!(b[1].gravity > 0.0 && b[1].inertia[0] <= b[1].inertia[1]);
//! ```

mod law;
mod settings;
mod sound;
mod spec;
mod stability;
mod trajectory;

pub use law::{
    DeltaF, JointLaw, JointState, MotorError, Observer, PID_POLE_HZ, Pid, PidGains, Robust,
    RobustParams, RobustParts, VelocityNoise, beta_max, k31, k31_prime,
};
pub use settings::{
    BoundsFile, ControllerSettings, FOLLOWING_ERROR, LawKind, MAX_ERROR_DEG, Supervision,
};
pub use spec::{DEFAULT_EPS, SineSpec, SpecError};
pub use stability::{
    Timing, lowest_stable_rate, pid_spectral_radius, spectral_radius, worst_pid_spectral_radius,
    worst_spectral_radius,
};
pub use trajectory::{PointToPoint, Sinusoid, Trajectory};

use mrr_catalog::Catalog;
use mrr_dynamics::{FlexJoint, Payload, flex_joints, invert_spring};
use mrr_kinematics::Model;
use serde::{Deserialize, Serialize};
use sound::{Chain, Extreme, Quantity, Search};

/// Why bounds could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A joint is not a catalog joint module.
    #[error(transparent)]
    Dynamics(#[from] mrr_dynamics::Error),
    /// A setting is out of range.
    #[error("bounds setting `{name}`: {why}")]
    Config {
        /// Setting.
        name: &'static str,
        /// Why.
        why: String,
    },
}

/// Bounds on one joint's desired motion: sup |qd'|, |qd''|, |qd'''|.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionBounds {
    /// rad/s.
    pub velocity: f64,
    /// rad/s^2.
    pub acceleration: f64,
    /// rad/s^3.
    pub jerk: f64,
}

impl MotionBounds {
    /// The bounds of `A sin(2 pi t / T)` (thesis eq. 5.3).
    pub fn sinusoid(amplitude: f64, period: f64) -> Self {
        let w = std::f64::consts::TAU / period;
        MotionBounds {
            velocity: amplitude * w,
            acceleration: amplitude * w * w,
            jerk: amplitude * w * w * w,
        }
    }

    /// Every bound of `self` is at least `other`'s (to 1e-9 relative): a
    /// motion within `other` stays within `self`, so bounds computed for
    /// `self` hold for it.
    pub fn covers(&self, other: &MotionBounds) -> bool {
        let tol = 1.0 + 1e-9;
        other.velocity <= self.velocity * tol
            && other.acceleration <= self.acceleration * tol
            && other.jerk <= self.jerk * tol
    }
}

/// The error tube a closed loop is supervised to stay in, around its
/// desired motion: `|qd - q| <= position`, `|qd' - q'| <= velocity`,
/// `|qd'' - q''| <= acceleration`. The joint bounds hold over the desired
/// motion widened by it ([`Tube::region`]), so they hold for every state a
/// loop that stays in its tube visits; supervision stops a loop that
/// leaves it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tube {
    /// rad.
    pub position: f64,
    /// rad/s.
    pub velocity: f64,
    /// rad/s^2.
    pub acceleration: f64,
}

impl Tube {
    /// No tube: the region is the desired motion alone.
    pub const NONE: Tube = Tube {
        position: 0.0,
        velocity: 0.0,
        acceleration: 0.0,
    };

    /// The default tube of a loop on a sinusoid `A sin(2 pi t / T)`
    /// (thesis eq. 5.3) with its desired speed `A w` and acceleration
    /// `A w^2`: position 10 deg (below the supervision's following-error
    /// window of 15 deg); velocity `1.25 A w`: eq. 5.3 starts at full
    /// speed, so a loop that starts at rest starts with a velocity error of
    /// `A w`; acceleration `400 A w^2`: the loop's accelerations are the
    /// flexible joints' transients, not the desired motion's, and the
    /// chapter-5 runs reach 60-250 rad/s^2 on the ESI robot where `A w^2`
    /// is 0.62 (docs/results.md, "tube_ratio").
    pub fn for_sinusoid(amplitude: f64, period: f64) -> Tube {
        let w = std::f64::consts::TAU / period;
        Tube {
            position: 10f64.to_radians(),
            velocity: 1.25 * amplitude * w,
            acceleration: 400.0 * amplitude * w * w,
        }
    }

    /// The motion box the bounds hold over: the desired motion's speed and
    /// acceleration plus the tube's (the jerk stays the desired one: it
    /// enters only through the desired motion's rate, K30).
    pub fn region(&self, desired: &MotionBounds) -> MotionBounds {
        MotionBounds {
            velocity: desired.velocity + self.velocity,
            acceleration: desired.acceleration + self.acceleration,
            jerk: desired.jerk,
        }
    }

    /// The largest of `|e| / position`, `|e'| / velocity`, `|e''| /
    /// acceleration` for errors `e = [e, e', e'']`: at most 1 inside the
    /// tube. A component of zero width counts only if its error is not 0.
    pub fn ratio(&self, e: [f64; 3]) -> f64 {
        let part = |x: f64, w: f64| {
            if w > 0.0 {
                x.abs() / w
            } else if x == 0.0 {
                0.0
            } else {
                f64::INFINITY
            }
        };
        part(e[0], self.position)
            .max(part(e[1], self.velocity))
            .max(part(e[2], self.acceleration))
    }

    /// Every width out of range, as `field: why`.
    pub fn problems(&self, prefix: &str) -> Vec<String> {
        [
            ("position", self.position),
            ("velocity", self.velocity),
            ("acceleration", self.acceleration),
        ]
        .into_iter()
        .filter(|(_, v)| !(v.is_finite() && *v >= 0.0))
        .map(|(f, v)| format!("{prefix}{f}: {v} is out of range"))
        .collect()
    }
}

/// Settings of [`joint_bounds`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Largest payload at the tool centre point, kg (the smallest is 0).
    pub payload_max: f64,
    /// Desired-motion bounds of every joint.
    pub motion: Vec<MotionBounds>,
    /// The robust law's link gain as a multiple of the collocated
    /// `K11 / J_max` ([`RobustParams::link_gain`]); enters K31.
    pub link_gain: f64,
    /// The search stops refining a bound once it is within this fraction
    /// of the largest value found (it is a proven bound either way).
    pub tolerance: f64,
    /// The search's budget per bound, in coefficient passes (a box costs
    /// one pass over every coefficient of the bound's terms); past it the
    /// search reports the bound proven so far.
    pub work: usize,
    /// The error tube of every joint: the bounds hold over the desired
    /// motion widened by it ([`Tube::region`]).
    #[serde(default = "no_tube")]
    pub tube: Vec<Tube>,
    /// Relative spread of the friction between trials: the friction
    /// bounds are the catalog's figures times `1 + friction_spread`.
    #[serde(default)]
    pub friction_spread: f64,
}

fn no_tube() -> Vec<Tube> {
    Vec::new()
}

impl Config {
    /// Default search tolerance: 2 %.
    pub const TOLERANCE: f64 = 0.02;
    /// Default work per bound, in coefficient passes (see `work`).
    pub const WORK: usize = 40_000_000;

    /// `n` joints all following `A sin(2 pi t / T)`, the thesis's 13.6 kg
    /// payload range, the robust law's default (collocated) link gain
    /// ([`RobustParams::initial`]), the default search.
    pub fn for_sinusoid(n: usize, amplitude: f64, period: f64) -> Self {
        Config {
            payload_max: Payload::THESIS_WRIST_KG,
            motion: vec![MotionBounds::sinusoid(amplitude, period); n],
            link_gain: 1.0,
            tolerance: Config::TOLERANCE,
            work: Config::WORK,
            tube: vec![Tube::NONE; n],
            friction_spread: 0.0,
        }
    }

    /// The region joint `i`'s bounds hold over: its desired motion widened
    /// by its tube (the desired motion alone without one).
    pub fn region(&self, i: usize) -> MotionBounds {
        self.tube
            .get(i)
            .map_or(self.motion[i], |t| t.region(&self.motion[i]))
    }
}

/// Viscous plus Coulomb friction bound `F1 + F2 |v|` (eq. 4.9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionBound {
    /// F1: the Coulomb level, N m.
    pub coulomb: f64,
    /// F2: the viscous coefficient, N m s/rad.
    pub viscous: f64,
}

/// The constants of the control law (thesis 4.15-4.16, 4.26-4.27,
/// 4.35-4.39), in our units: link side in rad and N m, motor side in motor
/// rad (`theta_m`), so `N` multiplies where the thesis divides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constants {
    /// K10 = F_ls + max |g| + the disturbance bound (4.11, inertia mismatch included), N m.
    pub k10: f64,
    /// K11 = K_s1 (our k1), N m/rad.
    pub k11: f64,
    /// K12 = F_ld, N m s/rad.
    pub k12: f64,
    /// K13 = K_s2 (our k3), N m/rad^3.
    pub k13: f64,
    /// K20 = F_ms, N m (motor side).
    pub k20: f64,
    /// K21 = F_md, N m s/rad (motor side).
    pub k21: f64,
    /// K22 = k1 / N: the spring torque reaching the motor per rad of deflection.
    pub k22: f64,
    /// K23 = k3 / N.
    pub k23: f64,
    /// The link derivative gain that removes the link acceleration error
    /// from the bound (the first observation after 4.35): K2 = K12 / J_max, 1/s.
    pub link_kd: f64,
    /// K30 (4.35), motor rad/s: bound on the fictitious control's rate.
    pub k30: f64,
    /// K31 (4.35) for the link gain the bounds were computed with, motor
    /// rad per link rad/s, at the worst-case inertia ([`law::k31`]).
    pub k31: f64,
    /// K'30 (4.39), N m.
    pub k30_prime: f64,
    /// K'31 (4.38) for that link gain, N m s/rad ([`law::k31_prime`]).
    pub k31_prime: f64,
}

/// Everything one joint's controller may know about the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointBounds {
    /// Joint instance.
    pub joint: String,
    /// Catalog module.
    pub module: String,
    /// The desired-motion bounds these bounds hold for.
    pub motion: MotionBounds,
    /// The error tube around the desired motion these bounds also hold
    /// for ([`Tube::region`]); absent from a file: none, the desired
    /// motion alone.
    #[serde(default = "tube_none")]
    pub tube: Tube,
    /// The friction's relative spread between trials the friction bounds
    /// cover (absent from a file: 0).
    #[serde(default)]
    pub friction_spread: f64,
    /// Link-side inertia range, min and max of M_ii over the workspace and payloads, kg m^2 (4.8).
    pub inertia: [f64; 2],
    /// max |g_i| over the workspace and payloads, N m.
    pub gravity: f64,
    /// max |sum_{j != i} M_ij qdd_j + c_i(q, qd)| for the motion bounds, N m.
    pub coupling: f64,
    /// The disturbance bound of 4.11: the coupling torque plus the inertia
    /// mismatch `(J_max - J_min) qdd_max`, N m.
    pub disturbance: f64,
    /// Link-side friction (4.9).
    pub friction: FrictionBound,
    /// Motor-side friction.
    pub motor_friction: FrictionBound,
    /// Flexspline stiffness [K1, K3] (4.10).
    pub stiffness: [f64; 2],
    /// Largest flexspline deflection: the spring carrying the largest link torque, rad.
    pub deflection: f64,
    /// Largest deflection rate, rad/s.
    pub deflection_rate: f64,
    /// Motor rotor plus wave generator inertia, kg m^2.
    pub motor_inertia: f64,
    /// Reduction ratio N.
    pub ratio: f64,
    /// Motor torque limit (peak), N m.
    pub torque_limit: f64,
    /// The control-law constants.
    pub constants: Constants,
    /// How close each proven bound is to the extreme the search found
    /// (absent from a file: unknown).
    #[serde(default)]
    pub tightness: Tightness,
    /// The joint's range `[lower, upper]`, rad: where the software
    /// position limits go (absent from a file: none are set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
}

/// The largest value a bound's search found, divided by the bound (the
/// bound divided by the smallest value found, for the lower inertia
/// bound): 1 is exact. `None` where the bound is round-off (the gravity
/// torque about a vertical axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tightness {
    /// Of `inertia[0]`.
    pub inertia_min: Option<f64>,
    /// Of `inertia[1]`.
    pub inertia_max: Option<f64>,
    /// Of `gravity`.
    pub gravity: Option<f64>,
    /// Of `coupling`.
    pub coupling: Option<f64>,
}

fn tube_none() -> Tube {
    Tube::NONE
}

impl JointBounds {
    /// The motion box these bounds hold over: the desired motion widened
    /// by the tube.
    pub fn region(&self) -> MotionBounds {
        self.tube.region(&self.motion)
    }
}

fn ratio(found: f64, bound: f64) -> Option<f64> {
    (bound > 1e-9 && found.is_finite()).then(|| (found / bound).clamp(0.0, 1.0))
}

/// The proven extremes of each joint's diagonal inertia, gravity torque
/// and coupling torque (`sound`).
struct Extremes {
    jmin: Vec<Extreme>,
    jmax: Vec<Extreme>,
    gmax: Vec<Extreme>,
    cmax: Vec<Extreme>,
}

fn proven_extremes(model: &Model, cfg: &Config) -> Extremes {
    let n = model.dof();
    let chain = Chain::new(model, nalgebra::Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let velocity: Vec<f64> = (0..n).map(|i| cfg.region(i).velocity).collect();
    let acceleration: Vec<f64> = (0..n).map(|i| cfg.region(i).acceleration).collect();
    let search = Search {
        limits: &limits,
        payload_max: cfg.payload_max,
        velocity: &velocity,
        acceleration: &acceleration,
        tolerance: cfg.tolerance,
        work: cfg.work,
    };
    let all = |q: Quantity| -> Vec<Extreme> {
        (0..chain.dof())
            .map(|i| chain.extreme(i, q, &search))
            .collect()
    };
    debug_assert_eq!(chain.dof(), n);
    Extremes {
        jmin: all(Quantity::InertiaMin),
        jmax: all(Quantity::InertiaMax),
        gmax: all(Quantity::Gravity),
        cmax: all(Quantity::Coupling),
    }
}

/// The control-law constants of one joint from its bounds (eqs. 4.15,
/// 4.26-4.27, 4.35-4.39 in our units; docs/thesis-notes.md).
fn law_constants(
    jt: &FlexJoint,
    mb: &MotionBounds,
    j_hi: f64,
    (grav, disturbance): (f64, f64),
    (deflection, deflection_rate): (f64, f64),
) -> Constants {
    let (f1, f2) = (jt.link_friction.breakaway(), jt.link_friction.viscous);
    let n_ratio = jt.ratio;
    let (k11, k12, k13) = (jt.k1, f2, jt.k3);
    let link_kd = k12 / j_hi;
    let k30 = n_ratio / k11 * (j_hi * mb.jerk + k12 * mb.acceleration + k11 * mb.velocity)
        + 3.0 * n_ratio * k13 / k11 * deflection * deflection * deflection_rate;
    Constants {
        k10: f1 + grav + disturbance,
        k11,
        k12,
        k13,
        k20: jt.motor_friction.breakaway(),
        k21: jt.motor_friction.viscous,
        k22: jt.k1 / n_ratio,
        k23: jt.k3 / n_ratio,
        link_kd,
        k30,
        // Set by `joint_bounds` from the finished bounds (`law::k31`).
        k31: 0.0,
        k30_prime: jt.motor_inertia * (n_ratio * mb.velocity + k30),
        k31_prime: 0.0,
    }
}

/// Bounds of every joint of `model` (catalog data for the drives), proven
/// over the joint ranges, the motion box and the payload range.
///
/// - `inertia`: `[min, max]` of `M_ii` (eq. 4.8).
/// - `gravity`: `max |g_i|` (the gravity part of K10, 4.15).
/// - `coupling`: `max |sum_{j != i} M_ij qdd_j + c_i(q, qd)|` with `|qd_j|`
///   and `|qdd_j|` inside the motion bounds (the coupling of eq. 4.11).
/// - `disturbance`: eq. 4.11's bound with the inertia mismatch: the law
///   models the link inertia as `J_max` (4.8), and the real `M_ii` differs
///   from it by at most `J_max - J_min`, so the disturbance is bounded by
///   `coupling + (J_max - J_min) qdd_max`.
pub fn joint_bounds(
    model: &Model,
    catalog: &Catalog,
    cfg: &Config,
) -> Result<Vec<JointBounds>, Error> {
    let n = model.dof();
    check_config(n, cfg)?;
    let joints = spread_joints(model, catalog, cfg)?;
    let extremes = proven_extremes(model, cfg);
    Ok((0..n)
        .map(|i| joint_bound(model, cfg, i, &joints[i], &extremes))
        .collect())
}

/// `cfg` refused where it does not fit the `n` joints or is out of range,
/// in the order [`joint_bounds`] checks.
fn check_config(n: usize, cfg: &Config) -> Result<(), Error> {
    if cfg.motion.len() != n {
        return Err(Error::Config {
            name: "motion",
            why: format!("{} motion bounds for {n} joints", cfg.motion.len()),
        });
    }
    if cfg.work == 0
        || !(cfg.payload_max.is_finite() && cfg.payload_max >= 0.0)
        || !(cfg.tolerance.is_finite() && cfg.tolerance >= 0.0)
    {
        return Err(Error::Config {
            name: "work, payload_max, tolerance",
            why: "need work > 0 and finite non-negative payload and tolerance".into(),
        });
    }
    if let Some(m) = cfg.motion.iter().find(|m| {
        ![m.velocity, m.acceleration, m.jerk]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
    }) {
        return Err(Error::Config {
            name: "motion",
            why: format!("{m:?}: every motion bound must be finite and non-negative"),
        });
    }
    if !cfg.tube.is_empty() && cfg.tube.len() != n {
        return Err(Error::Config {
            name: "tube",
            why: format!("{} tubes for {n} joints", cfg.tube.len()),
        });
    }
    let tube_problems: Vec<String> = cfg
        .tube
        .iter()
        .enumerate()
        .flat_map(|(i, t)| t.problems(&format!("tube[{i}].")))
        .collect();
    if !tube_problems.is_empty() {
        return Err(Error::Config {
            name: "tube",
            why: tube_problems.join("; "),
        });
    }
    if !(cfg.friction_spread.is_finite() && (0.0..1.0).contains(&cfg.friction_spread)) {
        return Err(Error::Config {
            name: "friction_spread",
            why: format!("{}: must be in [0, 1)", cfg.friction_spread),
        });
    }
    if n > sound::MAX_ANGLES {
        return Err(Error::Config {
            name: "joints",
            why: format!(
                "{n} joints: the bound search represents each term on up to 5^n samples, up to {} joints",
                sound::MAX_ANGLES
            ),
        });
    }
    Ok(())
}

/// The flexible joints of `model`, their friction at the top of the
/// trials' spread.
fn spread_joints(model: &Model, catalog: &Catalog, cfg: &Config) -> Result<Vec<FlexJoint>, Error> {
    // Each trial's friction is the catalog's times a factor in
    // `1 +- friction_spread`: the bounds take its top.
    let spread = 1.0 + cfg.friction_spread;
    Ok(flex_joints(model, catalog)?
        .into_iter()
        .map(|mut j| {
            for f in [&mut j.link_friction, &mut j.motor_friction] {
                f.viscous *= spread;
                f.coulomb *= spread;
                f.stribeck *= spread;
            }
            j
        })
        .collect())
}

/// Joint `i`'s bounds from the proven extremes, and the law's constants on
/// them.
fn joint_bound(
    model: &Model,
    cfg: &Config,
    i: usize,
    jt: &FlexJoint,
    extremes: &Extremes,
) -> JointBounds {
    let Extremes {
        jmin,
        jmax,
        gmax,
        cmax,
    } = extremes;
    // M_ii >= sum_l z_i . I_l z_i >= the sum of the bodies' smallest
    // principal moments (the parallel-axis terms are >= 0): an
    // analytic floor where the search proves less.
    let floor: f64 = model.bodies[i + 1..]
        .iter()
        .map(|b| b.inertia.symmetric_eigenvalues().min())
        .sum();
    let (j_lo, j_hi) = ((-jmin[i].bound).max(floor), jmax[i].bound);
    let (grav, coupling) = (gmax[i].bound, cmax[i].bound);
    let mb = cfg.motion[i];
    // The states the loop visits: the desired motion in its tube.
    let region = cfg.region(i);
    let disturbance = coupling + (j_hi - j_lo) * region.acceleration;
    // The friction bound (4.9): breakaway (Coulomb plus Stribeck)
    // and viscous, at the top of the trials' spread.
    let f1 = jt.link_friction.breakaway();
    let f2 = jt.link_friction.viscous;
    // The largest link torque the spring carries, and its rate.
    let torque = j_hi * region.acceleration + grav + coupling + f1 + f2 * region.velocity;
    let deflection = invert_spring(jt, torque).abs();
    let deflection_rate = (j_hi * mb.jerk + grav * region.velocity) / jt.k1;
    let constants = law_constants(
        jt,
        &mb,
        j_hi,
        (grav, disturbance),
        (deflection, deflection_rate),
    );
    let mut b = JointBounds {
        joint: model.joints[i].name.clone(),
        module: model.joints[i].module.clone(),
        motion: mb,
        tube: cfg.tube.get(i).copied().unwrap_or(Tube::NONE),
        friction_spread: cfg.friction_spread,
        inertia: [j_lo, j_hi],
        gravity: grav,
        coupling,
        disturbance,
        friction: FrictionBound {
            coulomb: f1,
            viscous: f2,
        },
        motor_friction: FrictionBound {
            coulomb: jt.motor_friction.breakaway(),
            viscous: jt.motor_friction.viscous,
        },
        stiffness: [jt.k1, jt.k3],
        deflection,
        deflection_rate,
        motor_inertia: jt.motor_inertia,
        ratio: jt.ratio,
        torque_limit: jt.peak_torque,
        constants,
        tightness: Tightness {
            inertia_min: ratio(j_lo, -jmin[i].found),
            inertia_max: ratio(jmax[i].found, j_hi),
            gravity: ratio(gmax[i].found, grav),
            coupling: ratio(cmax[i].found, coupling),
        },
        range: Some([model.joints[i].lower, model.joints[i].upper]),
    };
    let link_kp = cfg.link_gain * b.constants.k11 / b.inertia[1];
    b.constants.k31 = law::k31(&b, link_kp);
    b.constants.k31_prime = law::k31_prime(&b, link_kp);
    b
}
