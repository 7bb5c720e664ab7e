//! What a run measures, summed cycle by cycle.

use super::RunResult;
use mrr_control::JointBounds;

/// Running sums of the position error, per controlled joint.
pub(super) struct Tally {
    pub(super) out: RunResult,
    sum: Vec<f64>,
    sum2: Vec<f64>,
    last_tau: Vec<Option<f64>>,
    /// Sums of `u1^2` and of `tau^2` (robust law).
    u1_sq: Vec<f64>,
    tau_sq: Vec<f64>,
}

impl Tally {
    pub(super) fn new(bounds: &[JointBounds], m: usize) -> Self {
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
    #[inline]
    pub(super) fn robust_term(&mut self, i: usize, tau: f64, u1: f64, beta: f64) {
        self.u1_sq[i] += u1 * u1;
        self.tau_sq[i] += tau * tau;
        let b = self.out.beta_max[i].get_or_insert(0.0);
        *b = b.max(beta);
    }

    /// Eq. 5.4 on the true link angle, which the simulation knows.
    #[inline]
    pub(super) fn error(&mut self, i: usize, e_deg: f64) {
        self.sum[i] += e_deg;
        self.sum2[i] += e_deg * e_deg;
        self.out.max_error_deg[i] = self.out.max_error_deg[i].max(e_deg.abs());
    }

    #[inline]
    pub(super) fn torque(&mut self, i: usize, tau: f64, limit: f64) {
        self.out.max_torque[i] = self.out.max_torque[i].max(tau.abs());
        if let Some(last) = self.last_tau[i].replace(tau) {
            self.out.torque_variation[i] += (tau - last).abs();
        }
        if tau.abs() >= limit {
            self.out.saturated_fraction[i] += 1.0;
        }
    }

    pub(super) fn finish(mut self, cycles: usize, dt: f64) -> RunResult {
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
