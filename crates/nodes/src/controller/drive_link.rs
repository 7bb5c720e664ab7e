//! One drive as the controller sees it: the joint it moves, what the boot
//! read from it, its boot progress, this cycle's feedback, its law and its
//! supervision, kept together.

use super::boot::BootProgress;
use super::supervise::Limits;
use super::{ControlledJoint, ReactionKind};
use mrr_canopen::cia402::State;
use mrr_control::{JointLaw, JointState, Pid, Robust, Sinusoid, Trajectory, Tube};

/// One cycle's feedback of a drive: statusword, motor encoder counts, and
/// the link encoder's counts if the joint needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Feedback {
    pub(super) statusword: u16,
    pub(super) counts: i32,
    pub(super) link_counts: Option<i32>,
}

/// The tracking error the controller measured on a joint: sum of squares
/// (deg^2), largest |error| (deg), samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Tracking {
    pub(super) sum_sq: f64,
    pub(super) max: f64,
    pub(super) samples: u64,
}

impl Tracking {
    fn add(&mut self, e: f64) {
        self.sum_sq += e * e;
        self.max = self.max.max(e.abs());
        self.samples += 1;
    }
}

/// One drive the controller talks to.
#[derive(Debug, Clone)]
pub(super) struct DriveLink {
    /// Its node id.
    pub(super) node: u8,
    /// Reduction ratio N.
    pub(super) ratio: f64,
    /// The joint's range, for the software position limits.
    pub(super) range: Option<[f64; 2]>,
    /// Under the robust law, so fed by the link encoder too.
    pub(super) link: bool,
    /// The law, and the law as configured (a fault reset starts afresh).
    pub(super) law: JointLaw,
    pub(super) law0: JointLaw,
    /// Read at boot: rated torque (N m) and encoder counts per radian.
    pub(super) rated: f64,
    pub(super) counts_per_rad: f64,
    pub(super) boot: BootProgress,
    /// This cycle's TPDO1 (statusword, motor counts) and TPDO2 (link counts).
    pub(super) fresh: Option<(u16, i32)>,
    pub(super) fresh_link: Option<i32>,
    /// When its last complete feedback was used (s). The watchdog
    /// measures silence in time, not in cycles, so cycles dropped by an
    /// overrun count for what they lasted.
    pub(super) fed_at: f64,
    pub(super) last_heartbeat: f64,
    /// The motor and link angles at the start of operation.
    pub(super) theta0: Option<f64>,
    pub(super) link0: Option<f64>,
    /// Last cycle's (link angle, motor angle), for velocities.
    pub(super) last: Option<(f64, f64)>,
    pub(super) limits: Limits,
    /// Since when its error has been outside the following-error window (s).
    pub(super) outside_since: Option<f64>,
    pub(super) tracking: Tracking,
    /// The error tube it is supervised on, if any.
    pub(super) tube: Option<Tube>,
    /// Last cycle's velocity error (rad/s), for the acceleration error.
    pub(super) last_velocity_error: Option<f64>,
    /// The largest |error| of position (rad), velocity (rad/s) and
    /// acceleration (rad/s^2) the controller measured.
    pub(super) excursion: [f64; 3],
}

impl DriveLink {
    /// The drive of `joint` at `node`, its law run every `period` s.
    pub(super) fn new(node: u8, joint: &ControlledJoint, period: f64, limits: Limits) -> Self {
        let law = match &joint.robust {
            Some(r) => JointLaw::Robust(Robust::new(&r.0, r.1)),
            None => JointLaw::Pid(Pid::new(joint.pid, joint.ratio, joint.torque_limit, period)),
        };
        DriveLink {
            node,
            ratio: joint.ratio,
            range: joint.range,
            link: joint.robust.is_some(),
            law0: law.clone(),
            law,
            rated: 0.0,
            counts_per_rad: 0.0,
            boot: BootProgress::default(),
            fresh: None,
            fresh_link: None,
            fed_at: 0.0,
            last_heartbeat: 0.0,
            theta0: None,
            link0: None,
            last: None,
            limits,
            outside_since: None,
            tracking: Tracking::default(),
            tube: joint.tube.filter(|t| *t != Tube::NONE),
            last_velocity_error: None,
            excursion: [0.0; 3],
        }
    }

    /// This cycle's feedback: TPDO1, and TPDO2 if the joint needs the link.
    pub(super) fn feedback(&self) -> Option<Feedback> {
        let (statusword, counts) = self.fresh?;
        let link_counts = if self.link {
            Some(self.fresh_link?)
        } else {
            None
        };
        Some(Feedback {
            statusword,
            counts,
            link_counts,
        })
    }

    /// The start of operation is the trajectory's origin, once: the link
    /// and motor angles the drive reports then.
    pub(super) fn mark_origin(&mut self) {
        let cpr = self.counts_per_rad;
        if self.link0.is_none() {
            self.link0 = Some(self.fresh_link.map_or(0.0, |c| f64::from(c) / cpr));
        }
        if self.theta0.is_none() {
            self.theta0 = Some(self.fresh.map_or(0.0, |(_, c)| f64::from(c) / cpr));
        }
    }

    /// The joint's link angle when operation began (rad, on the drive's
    /// encoder scale): the link encoder's if the joint has one, else the
    /// motor's over the ratio. `None` before operation.
    pub(super) fn start_angle(&self) -> Option<f64> {
        if self.link {
            self.link0
        } else {
            self.theta0.map(|t| t / self.ratio)
        }
    }

    /// A cycle without fresh feedback: nothing is computed from old data,
    /// and the next velocity is not taken across the gap.
    pub(super) fn missed(&mut self) {
        self.last = None;
        self.last_velocity_error = None;
    }

    /// Back to the configuration's law, with no history, fed as of `now`.
    pub(super) fn restart(&mut self, now: f64) {
        self.fed_at = now;
        self.outside_since = None;
        self.law.clone_from(&self.law0);
        self.last = None;
        self.last_velocity_error = None;
    }

    /// The joint's target torque (per mille of the rated torque) from this
    /// cycle's feedback at `now`, following `traj` at its time `t`; the
    /// reaction instead when the drive is not in operation enabled or the
    /// joint left its supervision's limits.
    pub(super) fn command(
        &mut self,
        fb: Feedback,
        now: f64,
        (t, traj): (f64, &Sinusoid),
        period: f64,
    ) -> Result<i16, ReactionKind> {
        self.fed_at = now;
        match State::from_statusword(fb.statusword) {
            Some(State::OperationEnabled) => {}
            Some(State::Fault) => return Err(ReactionKind::DriveFault),
            // Torque off on one joint: stop the others too.
            _ => return Err(ReactionKind::DriveStopped),
        }
        let (q, theta) = self.angles(fb, traj);
        let d = traj.sample(t);
        let e = (d[0] - q).to_degrees();
        self.tracking.add(e);
        self.supervise(e.abs(), now)?;
        // Velocities by difference over the period; the first
        // cycle (no previous sample) takes the desired ones.
        let measured = self
            .last
            .map(|(q1, t1)| ((q - q1) / period, (theta - t1) / period));
        let (qd, theta_d) = measured.unwrap_or((d[1], self.ratio * d[1]));
        self.last = Some((q, theta));
        // The tube on what was measured: the velocity error only from a
        // measured velocity, the acceleration error only from two.
        let ev = measured.map(|(qd, _)| d[1] - qd);
        let ea = ev
            .zip(self.last_velocity_error)
            .map(|(ev, ev1)| (ev - ev1) / period);
        self.last_velocity_error = ev;
        self.supervise_tube([Some(d[0] - q), ev, ea])?;
        let tau = self.law.step(
            &d,
            &JointState {
                q,
                qd,
                theta,
                theta_d,
            },
        );
        Ok((tau / self.rated * 1000.0).round().clamp(-32768.0, 32767.0) as i16)
    }

    /// The link angle `q` and the motor angle on the law's scale.
    fn angles(&self, fb: Feedback, traj: &Sinusoid) -> (f64, f64) {
        // Link angle from the link encoder if there is one, else
        // the motor encoder over the ratio; relative to the start.
        let theta = f64::from(fb.counts) / self.counts_per_rad;
        let theta0 = self.theta0.unwrap_or(theta);
        let q = match fb.link_counts {
            Some(c) => {
                let l = f64::from(c) / self.counts_per_rad;
                traj.offset + l - self.link0.unwrap_or(l)
            }
            None => traj.offset + (theta - theta0) / self.ratio,
        };
        // The motor angle on the law's scale. With a link encoder
        // both are absolute (theta = N (q + delta) on the drive),
        // so shifting them by the same link-side origin keeps the
        // flexspline deflection theta / N - q true; without one,
        // N q at the start.
        let theta = match (fb.link_counts, self.link0) {
            (Some(_), Some(z)) => theta - self.ratio * (z - traj.offset),
            _ => theta - theta0 + self.ratio * traj.offset,
        };
        (q, theta)
    }
}
