//! Discrete-time stability of one joint under the robust law: the
//! linearized flexible joint (link, flexspline, motor) sampled with a
//! zero-order hold at the control rate, the law's linear part, and the
//! velocities it differences from the encoders.
//!
//! The model, about a moving operating point (so Coulomb friction adds no
//! slope; the cubic spring term and gravity are linearized away):
//!
//! ```text
//! J q''     = K1s (theta / N - q) - F_ld q'
//! J_m theta'' = tau - F_md theta' - K1s / N (theta / N - q)
//! ```
//!
//! with `J` the real link inertia, anywhere in `[J_min, J_max]`. The law
//! (see [`crate::Robust::step`]) at instant k reads `q_k` and `theta_k`,
//! differences them over the period `T`, and holds
//!
//! ```text
//! tau_k = J_m (K3 e2 + K4 e2') + c e2'
//! e2  = N (1 - g) q_k - theta_k
//! e2' = N (1 - g) (q_k - q_(k-1)) / T - (theta_k - theta_(k-1)) / T
//! ```
//!
//! where `g` is the link gain as a multiple of the collocated one (with
//! `K2 = K12 / J_max` the link velocity terms of `phi` cancel, leaving
//! `phi = (1 - g) q`), and `c = K33 K20 / K32` is the slope of the
//! saturation term at the operating point (its other factors vanish
//! there). The closed loop on `z_k = [q, q', theta, theta', q_(k-1),
//! theta_(k-1)]` is `z_(k+1) = F z_k`; it is stable when the spectral
//! radius of `F` is below 1.

use crate::{JointBounds, RobustParams};
use nalgebra::{Matrix5, Matrix6};

/// The spectral radius of the sampled closed loop of one joint with bounds
/// `b` and parameters `p` at `rate_hz`, for a real link inertia `j`
/// (kg m^2): below 1, the linearized loop is stable.
pub fn spectral_radius(b: &JointBounds, p: &RobustParams, rate_hz: f64, j: f64) -> f64 {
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
    let c = p.k33 * b.constants.k20 / p.k32.max(1e-12);
    let d = (jm * p.k4 + c) / t;
    let kp = jm * p.k3;
    let (gq, gqp, gt, gtp) = ((kp + d) * link, -d * link, -(kp + d), d);
    let mut f = Matrix6::<f64>::zeros();
    for r in 0..4 {
        for col in 0..4 {
            f[(r, col)] = e[(r, col)];
        }
        // Gamma tau_k, tau_k = gq q + gqp q_prev + gt theta + gtp theta_prev.
        let gamma = e[(r, 4)];
        f[(r, 0)] += gamma * gq;
        f[(r, 2)] += gamma * gt;
        f[(r, 4)] += gamma * gqp;
        f[(r, 5)] += gamma * gtp;
    }
    f[(4, 0)] = 1.0;
    f[(5, 2)] = 1.0;
    f.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// The largest [`spectral_radius`] over the joint's link inertia range
/// `[J_min, J_max]`, on nine evenly spaced inertias (the ends included).
pub fn worst_spectral_radius(b: &JointBounds, p: &RobustParams, rate_hz: f64) -> f64 {
    let [lo, hi] = b.inertia;
    (0..9)
        .map(|k| spectral_radius(b, p, rate_hz, lo + (hi - lo) * f64::from(k) / 8.0))
        .fold(0.0, f64::max)
}

/// The lowest of `rates_hz` from which the linearized loop is stable at
/// every listed rate above it too ([`worst_spectral_radius`] below 1), or
/// `None` when it is not stable at the highest.
pub fn lowest_stable_rate(b: &JointBounds, p: &RobustParams, rates_hz: &[f64]) -> Option<f64> {
    let mut rates = rates_hz.to_vec();
    rates.sort_by(|x, y| y.total_cmp(x));
    let mut lowest = None;
    for r in rates {
        if worst_spectral_radius(b, p, r) < 1.0 {
            lowest = Some(r);
        } else {
            break;
        }
    }
    lowest
}
