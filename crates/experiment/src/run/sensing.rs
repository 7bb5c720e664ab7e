//! What the controller reads of each joint at a control instant.

use super::{LINK_COUNTS, Run};
use mrr_dynamics::{Reading, Simulator};

/// What the controller reads of one joint at a control instant, and the
/// encoder differences it takes its velocities from.
pub(super) struct Sensing {
    pub(super) reading: Reading,
    pub(super) theta0: Vec<f64>,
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
    pub(super) fn new(sim: &Simulator, ratios: Vec<f64>, run: &Run, dt: f64) -> Sensing {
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
    #[inline]
    pub(super) fn joint(&mut self, sim: &Simulator, i: usize, first: bool) -> (f64, f64, f64, f64) {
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
