//! Desired joint motions with derivatives to the third order.

use serde::{Deserialize, Serialize};

/// A desired joint motion.
pub trait Trajectory {
    /// `[q, q', q'', q''']` at time `t`.
    fn sample(&self, t: f64) -> [f64; 4];
}

/// `offset + A sin(2 pi t / T)`: thesis eq. 5.3 (with `t = j / f`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sinusoid {
    /// Amplitude A, rad.
    pub amplitude: f64,
    /// Period T, s.
    pub period: f64,
    /// Centre, rad.
    pub offset: f64,
}

impl Trajectory for Sinusoid {
    fn sample(&self, t: f64) -> [f64; 4] {
        let w = std::f64::consts::TAU / self.period;
        let (s, c) = (w * t).sin_cos();
        let a = self.amplitude;
        [
            self.offset + a * s,
            a * w * c,
            -a * w * w * s,
            -a * w * w * w * c,
        ]
    }
}

/// A rest-to-rest move from `from` to `to` in `duration` seconds along the
/// septic polynomial whose velocity, acceleration and jerk vanish at both
/// ends, so its third derivative is continuous too. Holds `to` after.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointToPoint {
    /// Start, rad.
    pub from: f64,
    /// End, rad.
    pub to: f64,
    /// Duration, s.
    pub duration: f64,
}

impl Trajectory for PointToPoint {
    fn sample(&self, t: f64) -> [f64; 4] {
        let d = self.to - self.from;
        let tf = self.duration;
        let s = (t / tf).clamp(0.0, 1.0);
        // x(s) = 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7.
        let (s2, s3) = (s * s, s * s * s);
        let x = s2 * s2 * (35.0 - 84.0 * s + 70.0 * s2 - 20.0 * s3);
        let x1 = s3 * (140.0 - 420.0 * s + 420.0 * s2 - 140.0 * s3);
        let x2 = s2 * (420.0 - 1680.0 * s + 2100.0 * s2 - 840.0 * s3);
        let x3 = s * (840.0 - 5040.0 * s + 8400.0 * s2 - 4200.0 * s3);
        let inside = if t > 0.0 && t < tf { 1.0 } else { 0.0 };
        [
            self.from + d * x,
            inside * d * x1 / tf,
            inside * d * x2 / (tf * tf),
            inside * d * x3 / (tf * tf * tf),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_derivatives(tr: &impl Trajectory, ts: &[f64]) {
        let h = 1e-5;
        for &t in ts {
            let (a, b, c) = (tr.sample(t - h), tr.sample(t), tr.sample(t + h));
            for k in 0..3 {
                let fd = (c[k] - a[k]) / (2.0 * h);
                assert!(
                    (fd - b[k + 1]).abs() < 1e-5 * (1.0 + b[k + 1].abs()),
                    "t {t}, derivative {}: {fd} vs {}",
                    k + 1,
                    b[k + 1]
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        check_derivatives(
            &Sinusoid {
                amplitude: 1.5,
                period: 10.0,
                offset: 0.2,
            },
            &[0.0, 1.3, 4.0, 9.7],
        );
        check_derivatives(
            &PointToPoint {
                from: -0.5,
                to: 1.0,
                duration: 2.0,
            },
            &[0.1, 0.7, 1.0, 1.9],
        );
    }

    #[test]
    fn point_to_point_rests_at_both_ends() {
        let p = PointToPoint {
            from: -0.5,
            to: 1.0,
            duration: 2.0,
        };
        assert_eq!(p.sample(0.0), [-0.5, 0.0, 0.0, 0.0]);
        assert_eq!(p.sample(2.0)[0], 1.0);
        assert_eq!(p.sample(3.0), [1.0, 0.0, 0.0, 0.0]);
        assert!(
            (p.sample(1.0)[0] - 0.25).abs() < 1e-12,
            "symmetric about the midpoint"
        );
    }
}
