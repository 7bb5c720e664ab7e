//! The fixed-step RK4 integration, with the link angles' sines and
//! cosines carried from stage to stage.

use super::simulator::Simulator;
use mrr_kinematics::sin_cos;

impl Simulator {
    /// One RK4 step of `dt()`.
    ///
    /// The link angles' sines and cosines at the step's start are the
    /// previous step's end turned by its small angle increment (a short
    /// series), computed by `sin_cos` afresh every 32 steps and after
    /// `set_state`; each later stage turns them the same way.
    pub fn step(&mut self) {
        // The step inlined per chain length: with the length a constant
        // the compiler unrolls the joint loops and drops the bounds checks.
        match self.n {
            3 => self.step_n(3),
            6 => self.step_n(6),
            n => self.step_n(n),
        }
    }

    /// [`Self::step`] for `n` joints.
    #[inline(always)]
    fn step_n(&mut self, n: usize) {
        let (h, hh, h6) = (self.dt, 0.5 * self.dt, self.dt / 6.0);
        let len = 4 * n + 3;
        let Simulator {
            plant,
            x,
            k,
            tmp,
            sc0,
            sc,
            carried,
            ..
        } = self;
        let [k1, k2, k3, k4] = k;
        let (k1, k2, k3, k4) = (
            &mut k1[..len],
            &mut k2[..len],
            &mut k3[..len],
            &mut k4[..len],
        );
        let (x, tmp, sc0, sc) = (&mut x[..len], &mut tmp[..len], &mut sc0[..n], &mut sc[..n]);
        if *carried >= RECOMPUTE_SIN_COS {
            for (sc, q) in sc0.iter_mut().zip(&x[..n]) {
                *sc = sin_cos(*q);
            }
            *carried = 0;
        }
        let sc0_now = &*sc0;
        plant.deriv(n, x, sc0_now, k1);
        rk4_stage(tmp, sc, x, sc0_now, k1, hh);
        plant.deriv(n, tmp, sc, k2);
        rk4_stage(tmp, sc, x, sc0_now, k2, hh);
        plant.deriv(n, tmp, sc, k3);
        rk4_stage(tmp, sc, x, sc0_now, k3, h);
        plant.deriv(n, tmp, sc, k4);
        for i in 0..len {
            let q0 = x[i];
            x[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            if i < n {
                // The next step's sines and cosines, turned from this
                // step's as the stages' are.
                sc0[i] = turned(sc0[i], x[i], q0);
            }
        }
        *carried += 1;
        self.time += h;
    }
}

/// One RK4 stage's state `x + a k` into `tmp`, and its link angles' sines
/// and cosines into `sc`, turned from the step's (`sc0`).
#[inline(always)]
fn rk4_stage(
    tmp: &mut [f64],
    sc: &mut [(f64, f64)],
    x: &[f64],
    sc0: &[(f64, f64)],
    k: &[f64],
    a: f64,
) {
    let (tmp, k) = (&mut tmp[..x.len()], &k[..x.len()]);
    for i in 0..x.len() {
        tmp[i] = x[i] + a * k[i];
    }
    let n = sc0.len();
    let (sc, tq, xq) = (&mut sc[..n], &tmp[..n], &x[..n]);
    for i in 0..n {
        sc[i] = turned(sc0[i], tq[i], xq[i]);
    }
}

/// How many steps in a row carry their sines and cosines over from the
/// previous step's by [`turned`] before one computes them by `sin_cos`
/// again. Each carry adds rounding of a few operations; recomputing keeps
/// the carried values within 2e-15 of `sin_cos`'s (a test; with this
/// constant raised to 1e6 the same run drifts to 5e-15 and fails it).
pub(super) const RECOMPUTE_SIN_COS: u32 = 32;

/// The largest angle increment [`turned`] takes by series, rad: RK4's
/// stages move a joint by `h q'` at most, 1e-3 rad at 10 rad/s and 10 kHz.
pub(super) const SMALL_TURN: f64 = 1.0 / 16.0;

/// `q.sin_cos()` from `base = q0.sin_cos()` for `q` near `q0`: the
/// angle-sum formulas with the increment `d = q - q0`'s sine and cosine
/// from their Taylor series. For `|d| <= SMALL_TURN` the series'
/// remainders (`d^11 / 11!` and `d^12 / 12!`) are below 1e-20 of the
/// terms, so the result carries `base`'s rounding and a few operations'
/// more, a few ulp, as accurate as `sin_cos`; a larger increment calls
/// `sin_cos`.
#[inline]
pub(super) fn turned(base: (f64, f64), q: f64, q0: f64) -> (f64, f64) {
    let d = q - q0;
    if d.abs() > SMALL_TURN || !d.is_finite() {
        return sin_cos(q);
    }
    // Horner in d^2, the coefficients' reciprocals as products (a
    // division takes several times a product's latency).
    const S: [f64; 4] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0];
    const C: [f64; 5] = [0.5, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0, 1.0 / 90.0];
    let d2 = d * d;
    let sd = d * (1.0 - d2 * S[0] * (1.0 - d2 * S[1] * (1.0 - d2 * S[2] * (1.0 - d2 * S[3]))));
    let cd = 1.0
        - d2 * C[0] * (1.0 - d2 * C[1] * (1.0 - d2 * C[2] * (1.0 - d2 * C[3] * (1.0 - d2 * C[4]))));
    let (s0, c0) = base;
    (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
}
