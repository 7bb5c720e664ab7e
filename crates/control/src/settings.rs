//! A controller's whole configuration: the law, its parameters per joint,
//! the rate they are for and the supervision (`ControllerSettings`), with
//! the joint bounds it runs on (`BoundsFile`, what `mrr bounds` writes and
//! every loop reads).

use crate::{Config, JointBounds, MotionBounds, PidGains, RobustParams, SineSpec};
use serde::{Deserialize, Serialize};

fn default_tolerance() -> f64 {
    Config::TOLERANCE
}

/// Which law a controller runs on every joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// The PID baseline.
    Pid,
    /// The robust law of eqs. 4.21 and 4.43.
    Robust,
}

/// What a controller watches, and how it reacts (the fail-loudly settings).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supervision {
    /// Seconds without feedback before a quick stop.
    pub watchdog_s: f64,
    /// Heartbeat consumer timeout, s.
    pub heartbeat_timeout_s: f64,
    /// Seconds after a reaction to try a fault reset; absent: stay stopped.
    #[serde(default)]
    pub fault_reset_s: Option<f64>,
    /// How long to wait for each SDO answer at boot before asking again, s.
    pub sdo_timeout_s: f64,
    /// The largest tracking error a joint may show, deg: past it the
    /// controller stops every drive (reaction `tracking_error`).
    #[serde(default = "default_max_error")]
    pub max_error_deg: f64,
    /// The following-error window, deg (CiA 402's 0x6065 on the link
    /// side): a joint outside it for longer than
    /// `following_error_timeout_s` (0x6066) stops every drive (reaction
    /// `following_error`).
    #[serde(default = "default_following_error")]
    pub following_error_deg: f64,
    /// See `following_error_deg`, s.
    #[serde(default = "default_following_error_timeout")]
    pub following_error_timeout_s: f64,
}

/// The default largest tracking error, deg: three times the largest error
/// a shipped demo shows in operation (puma6 at 632 Hz with the default
/// gains: between 8 and 10 deg; the others under 2 deg), far below the
/// 148 deg a loop run at a rate its gains were not made for reached
/// before it was supervised.
pub const MAX_ERROR_DEG: f64 = 30.0;

/// The default following-error window, deg, and its time-out, s: half the
/// largest error, held for a fifth of a second (100 cycles at 500 Hz), so
/// a sustained divergence stops the loop before it reaches the limit.
pub const FOLLOWING_ERROR: (f64, f64) = (15.0, 0.2);

fn default_max_error() -> f64 {
    MAX_ERROR_DEG
}

fn default_following_error() -> f64 {
    FOLLOWING_ERROR.0
}

fn default_following_error_timeout() -> f64 {
    FOLLOWING_ERROR.1
}

impl Supervision {
    /// The watchdog in control cycles at `rate_hz`: `watchdog_s` rounded
    /// up, and at least 3 (one lost frame must not stop the loop).
    pub fn watchdog_cycles(&self, rate_hz: f64) -> u32 {
        ((self.watchdog_s * rate_hz).ceil() as u32).max(3)
    }
}

/// A controller's settings besides the bounds: the law, its parameters
/// per joint, the rate they are for, and the supervision. With the bounds
/// they are the whole configuration: every loop that reads a
/// [`BoundsFile`] (experiment, demo, `control run`) runs this controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSettings {
    /// Control rate the parameters are for, Hz.
    pub rate_hz: f64,
    /// The law every joint runs.
    pub law: LawKind,
    /// PID gains per joint, in chain order.
    pub pid: Vec<PidGains>,
    /// Robust-law parameters per joint, in chain order.
    pub robust: Vec<RobustParams>,
    /// Supervision.
    pub supervision: Supervision,
}

impl ControllerSettings {
    /// Every value out of range for `n` joints, as `controller.field: why`.
    pub fn problems(&self, n: usize) -> Vec<String> {
        let mut out = Vec::new();
        let mut need = |field: &str, v: f64, ok: bool| {
            if !(v.is_finite() && ok) {
                out.push(format!("controller.{field}: {v} is out of range"));
            }
        };
        need("rate_hz", self.rate_hz, self.rate_hz > 0.0);
        let s = &self.supervision;
        need("supervision.watchdog_s", s.watchdog_s, s.watchdog_s > 0.0);
        need(
            "supervision.heartbeat_timeout_s",
            s.heartbeat_timeout_s,
            s.heartbeat_timeout_s > 0.0,
        );
        need(
            "supervision.sdo_timeout_s",
            s.sdo_timeout_s,
            s.sdo_timeout_s > 0.0,
        );
        if let Some(r) = s.fault_reset_s {
            need("supervision.fault_reset_s", r, r > 0.0);
        }
        need(
            "supervision.max_error_deg",
            s.max_error_deg,
            s.max_error_deg > 0.0,
        );
        need(
            "supervision.following_error_deg",
            s.following_error_deg,
            s.following_error_deg > 0.0,
        );
        need(
            "supervision.following_error_timeout_s",
            s.following_error_timeout_s,
            s.following_error_timeout_s > 0.0,
        );
        for (i, g) in self.pid.iter().enumerate() {
            for (f, v) in [("kp", g.kp), ("ki", g.ki), ("kd", g.kd), ("tf", g.tf)] {
                need(&format!("pid[{i}].{f}"), v, v >= 0.0);
            }
        }
        for (i, p) in self.robust.iter().enumerate() {
            out.extend(
                p.problems()
                    .into_iter()
                    .map(|e| format!("controller.robust[{i}].{e}")),
            );
        }
        for (field, len) in [("pid", self.pid.len()), ("robust", self.robust.len())] {
            if len != n {
                out.push(format!("controller.{field}: {len} entries for {n} joints"));
            }
        }
        out
    }
}

/// The document `mrr bounds` writes and every loop reads (`mrr experiment
/// run`, `mrr demo`, `mrr control run`, each with `--bounds`): an
/// assembly's joint bounds with what they were computed for, and the
/// controller they configure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsFile {
    /// Assembly id.
    pub assembly: String,
    /// Largest payload the bounds cover, kg.
    pub payload_max_kg: f64,
    /// The trajectory they were computed for, as given (`sine:A_DEG,T_S`).
    pub trajectory: String,
    /// Its motion bounds.
    pub motion: MotionBounds,
    /// The search's relative tolerance.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// The search's work per bound.
    pub work: usize,
    /// One per joint, in chain order.
    pub joints: Vec<JointBounds>,
    /// The controller.
    pub controller: ControllerSettings,
}

impl BoundsFile {
    /// The file's trajectory once every value is in range: `Err` with
    /// every problem ([`BoundsFile::problems`]) joined by `; ` otherwise.
    /// What every loop that runs a bounds file checks first.
    pub fn checked_trajectory(&self) -> Result<SineSpec, String> {
        let problems = self.problems();
        if !problems.is_empty() {
            return Err(problems.join("; "));
        }
        self.trajectory
            .parse::<SineSpec>()
            .map_err(|e| format!("trajectory: {e}"))
    }

    /// Every value a controller relies on that is out of range, as
    /// `joints[i].field: why`; empty when the file can be used.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.joints.is_empty() {
            out.push("joints: no joint".into());
        }
        let mut top = |field: &str, v: f64, ok: bool| {
            if !(v.is_finite() && ok) {
                out.push(format!("{field}: {v} is out of range"));
            }
        };
        top(
            "payload_max_kg",
            self.payload_max_kg,
            self.payload_max_kg >= 0.0,
        );
        top(
            "motion.velocity",
            self.motion.velocity,
            self.motion.velocity >= 0.0,
        );
        top(
            "motion.acceleration",
            self.motion.acceleration,
            self.motion.acceleration >= 0.0,
        );
        top("motion.jerk", self.motion.jerk, self.motion.jerk >= 0.0);
        if let Err(e) = self.trajectory.parse::<SineSpec>() {
            out.push(format!("trajectory: {e}"));
        }
        for (i, b) in self.joints.iter().enumerate() {
            joint_problems(i, b, &mut out);
        }
        out.extend(self.controller.problems(self.joints.len()));
        out
    }
}

/// The values of joint `i`'s bounds `b` that are out of range, as
/// `joints[i] (name).field: why`, into `out`.
fn joint_problems(i: usize, b: &JointBounds, out: &mut Vec<String>) {
    let mut need = |field: &str, v: f64, ok: bool| {
        if !(v.is_finite() && ok) {
            out.push(format!(
                "joints[{i}] ({}).{field}: {v} is out of range",
                b.joint
            ));
        }
    };
    need("ratio", b.ratio, b.ratio >= 1.0);
    need("torque_limit", b.torque_limit, b.torque_limit > 0.0);
    need("motor_inertia", b.motor_inertia, b.motor_inertia > 0.0);
    need("inertia[0]", b.inertia[0], b.inertia[0] > 0.0);
    need("inertia[1]", b.inertia[1], b.inertia[1] >= b.inertia[0]);
    need("gravity", b.gravity, b.gravity >= 0.0);
    need("stiffness[0]", b.stiffness[0], b.stiffness[0] > 0.0);
    need("constants.k11", b.constants.k11, b.constants.k11 > 0.0);
    // Every other figure a law reads: finite, and not negative
    // where it is a magnitude.
    let c = &b.constants;
    for (field, v) in [
        ("motion.velocity", b.motion.velocity),
        ("motion.acceleration", b.motion.acceleration),
        ("motion.jerk", b.motion.jerk),
        ("coupling", b.coupling),
        ("disturbance", b.disturbance),
        ("friction.coulomb", b.friction.coulomb),
        ("friction.viscous", b.friction.viscous),
        ("motor_friction.coulomb", b.motor_friction.coulomb),
        ("motor_friction.viscous", b.motor_friction.viscous),
        ("stiffness[1]", b.stiffness[1]),
        ("deflection", b.deflection),
        ("deflection_rate", b.deflection_rate),
        ("constants.k10", c.k10),
        ("constants.k12", c.k12),
        ("constants.k13", c.k13),
        ("constants.k20", c.k20),
        ("constants.k21", c.k21),
        ("constants.k22", c.k22),
        ("constants.k23", c.k23),
        ("constants.link_kd", c.link_kd),
        ("constants.k30", c.k30),
        ("constants.k31", c.k31),
        ("constants.k30_prime", c.k30_prime),
        ("constants.k31_prime", c.k31_prime),
    ] {
        need(field, v, v >= 0.0);
    }
    if let Some([lo, hi]) = b.range {
        need("range[0]", lo, lo < hi);
        need("range[1]", hi, hi > lo);
    }
    out.extend(b.tube.problems(&format!("joints[{i}] ({}).tube.", b.joint)));
    if !(b.friction_spread.is_finite() && (0.0..1.0).contains(&b.friction_spread)) {
        out.push(format!(
            "joints[{i}] ({}).friction_spread: {} is out of range",
            b.joint, b.friction_spread
        ));
    }
}
