//! Discrete-time stability of one joint under the robust law or the PID:
//! the linearized flexible joint (link, flexspline, motor) sampled with a
//! zero-order hold at the control rate, the law's linear part, the
//! velocities it differences from the encoders and filters, and optionally
//! one period of delay between reading and applying.
//!
//! What this proves: the linearized sampled loop about a moving operating
//! point is stable (its spectral radius below 1) for every link inertia in
//! the bounds' range `[J_min, J_max]` checked (nine, the ends included)
//! and every slope of the saturation term between `beta = K20` and
//! [`crate::beta_max`] (five). It is not a proof for the nonlinear loop:
//! Coulomb friction, the cubic spring and the torque limit are left out.
//!
//! The model, about a moving operating point (so Coulomb friction adds no
//! slope; the cubic spring term and gravity are linearized away):
//!
//! ```text
//! J q''       = K1s (theta / N - q) - F_ld q'
//! J_m theta'' = tau - F_md theta' - K1s / N (theta / N - q)
//! ```
//!
//! with `J` the real link inertia, anywhere in `[J_min, J_max]`. The law
//! (see [`crate::Robust::step`]) at instant k reads `q_k` and `theta_k`,
//! differences them over the period `T`, and computes
//!
//! ```text
//! tau_k = J_m (K3 e2 + K4 e2') + c e2'
//! e2  = N (1 - g) q_k - theta_k
//! e2' = N (1 - g) (q_k - q_(k-1)) / T - (theta_k - theta_(k-1)) / T
//! ```
//!
//! where `g` is the link gain as a multiple of the collocated one (with
//! `K2 = K12 / J_max` the link velocity terms of `phi` cancel, leaving
//! `phi = (1 - g) q` up to known terms), and `c = K33 beta / K32` is the
//! slope of the saturation term at the operating point (its other factors
//! vanish there). `beta` (4.27) grows with the motor speed, from `K20` at
//! rest to [`crate::beta_max`] at the fastest motion, so `c` is checked at
//! both ends and between. The torque applies over the next period, or,
//! with one period of delay (a bus loop that reads at one SYNC and applies
//! at the next), over the one after.
//!
//! The velocities are the differences over the period, filtered by a
//! first-order lag `v_k = a v_(k-1) + (1 - a) (x_k - x_(k-1)) / T`
//! (`a = 0`: none). The closed loop on `z_k = [q, q', theta, theta',
//! q_(k-1), theta_(k-1), v_q(k-1), v_theta(k-1), tau_(k-1)]` is `z_(k+1) = F
//! z_k`; it is stable when the spectral radius of `F` is below 1.
//!
//! The PID ([`pid_spectral_radius`]) reads the link angle, differences its
//! error with its own derivative filter and integrates it; its state is
//! `[q, q', theta, theta', q_(k-1), D_(k-1), I_(k-1), tau_(k-1)]`.

use crate::{JointBounds, PidGains, RobustParams, beta_max};
use nalgebra::{DMatrix, Matrix5};

/// How the loop is timed: when the torque computed at one instant applies,
/// and how the velocities are filtered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// The torque applies one period late: read at one SYNC, applied at
    /// the next (a bus loop); otherwise over the period that follows the
    /// reading.
    pub delay: bool,
    /// The velocity filter's coefficient `a` (0: none).
    pub velocity_filter: f64,
}

impl Timing {
    /// Applied over the period that follows the reading, no filter.
    pub const IMMEDIATE: Timing = Timing {
        delay: false,
        velocity_filter: 0.0,
    };
    /// Applied one period late, no filter.
    pub const ONE_PERIOD: Timing = Timing {
        delay: true,
        velocity_filter: 0.0,
    };
}

/// The plant `[q, q', theta, theta']` sampled with a zero-order hold of
/// `t` s: `(Phi, Gamma)` from one exponential of the input-augmented
/// matrix.
fn sampled_plant(b: &JointBounds, j: f64, t: f64) -> Matrix5<f64> {
    let (n, k1s, jm) = (b.ratio, b.stiffness[0], b.motor_inertia);
    let (fl, fm) = (b.friction.viscous, b.motor_friction.viscous);
    let mut a = Matrix5::<f64>::zeros();
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -k1s / j;
    a[(1, 1)] = -fl / j;
    a[(1, 2)] = k1s / (n * j);
    a[(2, 3)] = 1.0;
    a[(3, 0)] = k1s / (n * jm);
    a[(3, 2)] = -k1s / (n * n * jm);
    a[(3, 3)] = -fm / jm;
    a[(3, 4)] = 1.0 / jm;
    (a * t).exp()
}

/// The closed loop of a plant sampled as `e` (Phi and Gamma in one), a law
/// `tau_k = gain . z_k` and the law's own states' updates `law_rows` (rows
/// 4 to K - 2 of `F`, the last one being `tau_(k-1)`), with or without
/// one period of delay; its spectral radius.
fn closed_loop_radius<const K: usize>(
    e: &Matrix5<f64>,
    gain: &[f64; K],
    law_rows: &[[f64; K]],
    delay: bool,
) -> f64 {
    let mut f = DMatrix::<f64>::zeros(K, K);
    let last = K - 1;
    for r in 0..4 {
        for col in 0..4 {
            f[(r, col)] = e[(r, col)];
        }
        let gamma = e[(r, 4)];
        if delay {
            f[(r, last)] = gamma;
        } else {
            for (col, g) in gain.iter().enumerate() {
                f[(r, col)] += gamma * g;
            }
        }
    }
    for (k, row) in law_rows.iter().enumerate() {
        for (col, v) in row.iter().enumerate() {
            f[(4 + k, col)] = *v;
        }
    }
    for (col, g) in gain.iter().enumerate() {
        f[(last, col)] = *g;
    }
    f.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// The spectral radius of the sampled closed loop of one joint with bounds
/// `b` and parameters `p` at `rate_hz`, for a real link inertia `j`
/// (kg m^2) and a saturation-term `beta` (N m): below 1, the linearized
/// loop is stable.
pub fn spectral_radius(
    b: &JointBounds,
    p: &RobustParams,
    rate_hz: f64,
    j: f64,
    beta: f64,
    timing: Timing,
) -> f64 {
    let t = 1.0 / rate_hz;
    let e = sampled_plant(b, j, t);
    let n = b.ratio;
    let a = timing.velocity_filter.clamp(0.0, 1.0 - 1e-12);
    let bf = (1.0 - a) / t;
    // The law's linear gains: e2 = link q - theta on the angles, D on the
    // filtered velocities.
    let link = n * (1.0 - p.link_gain);
    let c = p.k33 * beta / p.k32.max(1e-12);
    let d = b.motor_inertia * p.k4 + c;
    let kp = b.motor_inertia * p.k3;
    // z = [q, q', theta, theta', q_(k-1), theta_(k-1), v_q, v_theta, tau_(k-1)];
    // v_k = a v_(k-1) + bf (x_k - x_(k-1)).
    let mut gain = [0.0; 9];
    gain[0] = kp * link + d * link * bf;
    gain[2] = -kp - d * bf;
    gain[4] = -d * link * bf;
    gain[5] = d * bf;
    gain[6] = d * link * a;
    gain[7] = -d * a;
    let mut rows = [[0.0; 9]; 4];
    rows[0][0] = 1.0;
    rows[1][2] = 1.0;
    rows[2] = [bf, 0.0, 0.0, 0.0, -bf, 0.0, a, 0.0, 0.0];
    rows[3] = [0.0, 0.0, bf, 0.0, 0.0, -bf, 0.0, a, 0.0];
    closed_loop_radius(&e, &gain, &rows, timing.delay)
}

/// The largest [`spectral_radius`] over the joint's link inertia range
/// `[J_min, J_max]` (nine evenly spaced inertias, the ends included) and
/// the saturation term's `beta` from `K20` to [`beta_max`] (five values).
pub fn worst_spectral_radius(
    b: &JointBounds,
    p: &RobustParams,
    rate_hz: f64,
    timing: Timing,
) -> f64 {
    let (b0, b1) = (b.constants.k20, beta_max(b));
    over_inertias(b, |j| {
        (0..5)
            .map(|m| {
                let beta = b0 + (b1 - b0) * f64::from(m) / 4.0;
                spectral_radius(b, p, rate_hz, j, beta, timing)
            })
            .fold(0.0, f64::max)
    })
}

/// The largest of `f(J)` over nine evenly spaced inertias of the joint's
/// range, the ends included.
fn over_inertias(b: &JointBounds, f: impl Fn(f64) -> f64) -> f64 {
    let [lo, hi] = b.inertia;
    (0..9)
        .map(|k| f(lo + (hi - lo) * f64::from(k) / 8.0))
        .fold(0.0, f64::max)
}

/// The spectral radius of the sampled closed loop of one joint under the
/// PID ([`crate::Pid`]: link angle error, derivative filtered with `tf`,
/// link torque over the ratio at the motor), for a real link inertia `j`.
/// The anti-windup is left out (it acts only at the torque limit).
pub fn pid_spectral_radius(
    b: &JointBounds,
    g: &PidGains,
    rate_hz: f64,
    j: f64,
    timing: Timing,
) -> f64 {
    let t = 1.0 / rate_hz;
    let e = sampled_plant(b, j, t);
    let n = b.ratio;
    let ap = (-t / g.tf.max(1e-9)).exp();
    let bd = (1.0 - ap) / t;
    // z = [q, q', theta, theta', q_(k-1), D_(k-1), I_(k-1), tau_(k-1)];
    // e_k = -q_k, D_k = ap D_(k-1) + bd (e_k - e_(k-1)), I_k = I_(k-1) + e_k T,
    // tau_k = (kp e_k + ki I_k + kd D_k) / N.
    let mut gain = [0.0; 8];
    gain[0] = -(g.kp + g.ki * t + g.kd * bd) / n;
    gain[4] = g.kd * bd / n;
    gain[5] = g.kd * ap / n;
    gain[6] = g.ki / n;
    let mut rows = [[0.0; 8]; 3];
    rows[0][0] = 1.0;
    rows[1] = [-bd, 0.0, 0.0, 0.0, bd, ap, 0.0, 0.0];
    rows[2] = [-t, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    closed_loop_radius(&e, &gain, &rows, timing.delay)
}

/// The largest [`pid_spectral_radius`] over the joint's link inertia range.
pub fn worst_pid_spectral_radius(
    b: &JointBounds,
    g: &PidGains,
    rate_hz: f64,
    timing: Timing,
) -> f64 {
    over_inertias(b, |j| pid_spectral_radius(b, g, rate_hz, j, timing))
}

/// The lowest of `rates_hz` from which the linearized loop is stable at
/// every listed rate above it too ([`worst_spectral_radius`] below 1), with
/// the parameters `params(rate)` give at each rate; `None` when it is not
/// stable at the highest.
pub fn lowest_stable_rate(
    b: &JointBounds,
    params: impl Fn(f64) -> RobustParams,
    rates_hz: &[f64],
    timing: Timing,
) -> Option<f64> {
    let mut rates = rates_hz.to_vec();
    rates.sort_by(|x, y| y.total_cmp(x));
    let mut lowest = None;
    for r in rates {
        if worst_spectral_radius(b, &params(r), r, timing) < 1.0 {
            lowest = Some(r);
        } else {
            break;
        }
    }
    lowest
}
