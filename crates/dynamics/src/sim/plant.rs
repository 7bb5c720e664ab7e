//! The plant's right-hand side: the flexible joints, the end stops and
//! the rigid multibody.

use crate::flex::FlexJoint;
use crate::rigid::Rigid;

/// A joint's constants that the derivative divides by, as reciprocals:
/// a product takes a fraction of a division's time, and the derivative
/// runs four times a step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reciprocals {
    ratio: f64,
    motor_inertia: f64,
    motor_v_smooth: f64,
    link_v_smooth: f64,
}

impl Reciprocals {
    pub(super) fn of(j: &FlexJoint) -> Self {
        Reciprocals {
            ratio: 1.0 / j.ratio,
            motor_inertia: 1.0 / j.motor_inertia,
            motor_v_smooth: 1.0 / j.motor_friction.v_smooth,
            link_v_smooth: 1.0 / j.link_friction.v_smooth,
        }
    }
}

/// Right-hand side of the plant: dynamics plus held inputs and scratch.
#[derive(Debug, Clone)]
pub(super) struct Plant {
    pub(super) rigid: Rigid,
    pub(super) joints: Vec<FlexJoint>,
    pub(super) recip: Vec<Reciprocals>,
    pub(super) tau_m: Vec<f64>,
    pub(super) tau_d: Vec<f64>,
    pub(super) tau_link: Vec<f64>,
    pub(super) stops: Vec<EndStop>,
}

/// The end stops' damping ratio: a contact that rings down within a few
/// bounces (restitution about 0.37) without a damping slope that would
/// outgrow the flexspline mode in RK4's step limit (critical damping adds
/// twice the contact's frequency to it).
pub const END_STOP_DAMPING_RATIO: f64 = 0.3;

/// A joint's mechanical end stops: a stiff, damped contact at each end of
/// its range that pushes back (never pulls) once the link passes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndStop {
    /// The range, rad: contact below `lo` and above `hi`.
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
    /// Contact stiffness, N m/rad.
    pub stiffness: f64,
    /// Contact damping, N m s/rad.
    pub damping: f64,
}

impl EndStop {
    /// How far `q` is past the range (signed: negative below `lo`), rad.
    fn penetration(&self, q: f64) -> f64 {
        if q > self.hi {
            q - self.hi
        } else if q < self.lo {
            q - self.lo
        } else {
            0.0
        }
    }

    /// The contact's torque on the link at `(q, qd)`: spring and damper,
    /// clipped so the stop only pushes.
    fn torque(&self, q: f64, qd: f64) -> f64 {
        let p = self.penetration(q);
        let t = -self.stiffness * p - self.damping * qd;
        if p > 0.0 {
            t.min(0.0)
        } else if p < 0.0 {
            t.max(0.0)
        } else {
            0.0
        }
    }

    /// Energy stored in the contact, J.
    pub(super) fn energy(&self, q: f64) -> f64 {
        0.5 * self.stiffness * self.penetration(q).powi(2)
    }
}

impl Plant {
    /// `dx = f(x)`, state layout `[q, q', theta, theta', W_m, W_f, W_d]`.
    /// `sin_cos` holds the sines and cosines of `x`'s link angles.
    #[inline(always)]
    pub(super) fn deriv(&mut self, n: usize, x: &[f64], sin_cos: &[(f64, f64)], dx: &mut [f64]) {
        let (x, dx) = (&x[..4 * n + 3], &mut dx[..4 * n + 3]);
        let (joints, recip) = (&self.joints[..n], &self.recip[..n]);
        let (q, rest) = x.split_at(n);
        let (qd, rest) = rest.split_at(n);
        let (th, rest) = rest.split_at(n);
        let thd = &rest[..n];
        let (dq, rest) = dx.split_at_mut(n);
        let (dqd, rest) = rest.split_at_mut(n);
        let (dth, rest) = rest.split_at_mut(n);
        let (dthd, flows) = rest.split_at_mut(n);
        let (tau_m, tau_d, tau_link) =
            (&self.tau_m[..n], &self.tau_d[..n], &mut self.tau_link[..n]);
        let (mut pw, mut pf, mut pd) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (j, r) = (&joints[i], &recip[i]);
            let tau_f = j.spring_torque(th[i] * r.ratio - q[i]);
            let fl = j.link_friction.torque_by(qd[i], r.link_v_smooth);
            let fm = j.motor_friction.torque_by(thd[i], r.motor_v_smooth);
            // The end stop, if any: its damper and the clip dissipate
            // -(tau_stop + k p) q' (its spring stores k p^2 / 2).
            let stop = self.stops.get(i).map_or(0.0, |s| {
                let t = s.torque(q[i], qd[i]);
                pf -= (t + s.stiffness * s.penetration(q[i])) * qd[i];
                t
            });
            tau_link[i] = tau_f - fl - tau_d[i] + stop;
            dthd[i] = (tau_m[i] - fm - tau_f * r.ratio) * r.motor_inertia;
            pw += tau_m[i] * thd[i];
            pf += fm * thd[i] + fl * qd[i];
            pd += tau_d[i] * qd[i];
        }
        dth.copy_from_slice(thd);
        dq.copy_from_slice(qd);
        if !self.rigid.forward_sin_cos(&sin_cos[..n], qd, tau_link, dqd) {
            // No physical model gets here; a state that does is not
            // integrated on as if it had accelerations: the step's
            // finiteness check reports it.
            dqd.fill(f64::NAN);
        }
        flows[..3].copy_from_slice(&[pw, pf, pd]);
    }
}

/// The deflection whose spring torque is `tau` (Newton on K1 d + K3 d^3).
pub fn invert_spring(j: &FlexJoint, tau: f64) -> f64 {
    let mut d = tau / j.k1;
    for _ in 0..50 {
        let f = j.spring_torque(d) - tau;
        let df = j.k1 + 3.0 * j.k3 * d * d;
        let step = f / df;
        d -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    d
}
