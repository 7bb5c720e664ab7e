//! Discrete-time stability of one joint under the robust law: the
//! linearized flexible joint (link, flexspline, motor) sampled with a
//! zero-order hold at the control rate, the law's linear part, the
//! velocities it differences from the encoders, and optionally one period
//! of delay between reading and applying.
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
//! The closed loop on `z_k = [q, q', theta, theta', q_(k-1), theta_(k-1),
//! tau_(k-1)]` is `z_(k+1) = F z_k`; it is stable when the spectral radius
//! of `F` is below 1.

use crate::{JointBounds, RobustParams, beta_max};
use nalgebra::{Matrix5, SMatrix};

/// Where the torque computed at one instant applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// Over the period that follows the reading (the in-process experiment).
    Immediate,
    /// Over the period after that: one period of delay (read at one SYNC,
    /// applied at the next).
    OnePeriod,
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
    let (n, k1s, jm) = (b.ratio, b.stiffness[0], b.motor_inertia);
    let (fl, fm) = (b.friction.viscous, b.motor_friction.viscous);
    // Continuous plant on [q, q', theta, theta'] with input tau, augmented
    // by the input so that one exponential gives both Phi and Gamma.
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
    let e = (a * t).exp();
    // The law's linear gains on q_k, q_(k-1), theta_k, theta_(k-1).
    let link = n * (1.0 - p.link_gain);
    let c = p.k33 * beta / p.k32.max(1e-12);
    let d = (jm * p.k4 + c) / t;
    let kp = jm * p.k3;
    // tau_k = gain . z_k
    let mut gain = [0.0; 7];
    gain[0] = (kp + d) * link;
    gain[2] = -(kp + d);
    gain[4] = -d * link;
    gain[5] = d;
    let mut f = SMatrix::<f64, 7, 7>::zeros();
    for r in 0..4 {
        for col in 0..4 {
            f[(r, col)] = e[(r, col)];
        }
        let gamma = e[(r, 4)];
        match timing {
            Timing::Immediate => {
                for (col, g) in gain.iter().enumerate() {
                    f[(r, col)] += gamma * g;
                }
            }
            Timing::OnePeriod => f[(r, 6)] = gamma,
        }
    }
    f[(4, 0)] = 1.0;
    f[(5, 2)] = 1.0;
    if timing == Timing::OnePeriod {
        for (col, g) in gain.iter().enumerate() {
            f[(6, col)] = *g;
        }
    }
    f.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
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
    let [lo, hi] = b.inertia;
    let (b0, b1) = (b.constants.k20, beta_max(b));
    let mut worst: f64 = 0.0;
    for k in 0..9 {
        let j = lo + (hi - lo) * f64::from(k) / 8.0;
        for m in 0..5 {
            let beta = b0 + (b1 - b0) * f64::from(m) / 4.0;
            worst = worst.max(spectral_radius(b, p, rate_hz, j, beta, timing));
        }
    }
    worst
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
