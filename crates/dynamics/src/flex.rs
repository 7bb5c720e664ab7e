//! The harmonic-drive flexible joint of thesis chapter 3 (equations 3.3 to
//! 3.7), in our symbols (ARCHITECTURE.md maps them):
//!
//! ```text
//! delta = theta_m / N - q                       flexspline deflection
//! tau_f = K1 delta + K3 delta^3                 flexspline torque (3.4)
//! J_m theta_m'' + F_m(theta_m') + tau_f / N = tau_m       motor side (3.3)
//! M(q) q'' + C(q, q') q' + g(q) + F_l(q') + tau_d = tau_f  link side (3.5, coupled)
//! ```
//!
//! `N` is the input/output ratio (100 for the CSF drives). The link side is
//! the whole coupled multibody, not the decoupled `J_l q'' + m g l sin q` of
//! 3.5. Friction is viscous plus Coulomb plus a Stribeck rise at low speed,
//! `F_v v + (F_c + F_s exp(-(v / v_st)^2)) tanh(v / v_s)`, the sign smoothed
//! by `tanh`: it integrates with fixed-step RK4 where `sign(v)` would
//! chatter, and for `|v| >> v_st` it equals the thesis's viscous plus
//! Coulomb form (3.3, 3.5); the Stribeck part (breakaway `F_c + F_s` at
//! rest, falling to `F_c` over `v_st`) is what a harmonic drive shows at a
//! reversal and the thesis's linear fit of Fig. 3.6 leaves out. Its
//! stiffness near zero is `F_c / v_s`; with the default `v_s` (0.01 rad/s on
//! the motor and on the link) the fastest friction mode of the shipped
//! joints stays inside RK4's stable region at 10 kHz. (The link's was
//! 0.001 rad/s while its Coulomb level was read as the thesis's motor-side
//! 0.0187 N m; at the output that level is N times larger, and 0.01 rad/s,
//! half a degree per second, keeps its slope within the step.)

use mrr_catalog::Module;

/// Viscous plus smoothed Coulomb friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// Viscous coefficient, N m s/rad.
    pub viscous: f64,
    /// Coulomb level, N m.
    pub coulomb: f64,
    /// Smoothing velocity of the Coulomb part, rad/s.
    pub v_smooth: f64,
    /// Stribeck excess `F_s`: the breakaway torque at rest is
    /// `coulomb + stribeck`, N m (0: none).
    pub stribeck: f64,
    /// Stribeck velocity `v_st`, over which the excess decays, rad/s.
    pub v_stribeck: f64,
}

impl Friction {
    /// No friction.
    pub const NONE: Friction = Friction {
        viscous: 0.0,
        coulomb: 0.0,
        v_smooth: 1.0,
        stribeck: 0.0,
        v_stribeck: 1.0,
    };

    /// The friction torque at velocity `v` (opposing motion when subtracted).
    #[inline]
    pub fn torque(&self, v: f64) -> f64 {
        self.viscous * v + self.level(v) * saturating_tanh(v / self.v_smooth)
    }

    /// The Coulomb level at speed `v` with the Stribeck rise,
    /// `F_c + F_s exp(-(v / v_st)^2)`, N m.
    #[inline(always)]
    fn level(&self, v: f64) -> f64 {
        if self.stribeck == 0.0 {
            self.coulomb
        } else {
            let r = v / self.v_stribeck;
            self.coulomb + self.stribeck * (-r * r).exp()
        }
    }

    /// The largest magnitude of the non-viscous part over all speeds, N m:
    /// the breakaway torque `F_c + F_s` (the Stribeck excess is largest
    /// at rest and `|tanh| < 1`).
    pub fn breakaway(&self) -> f64 {
        self.coulomb + self.stribeck
    }

    /// [`Friction::torque`] with `1 / v_smooth` given: a product in place
    /// of a division, for the simulator's inner loop.
    #[inline(always)]
    pub(crate) fn torque_by(&self, v: f64, inv_v_smooth: f64) -> f64 {
        self.viscous * v + self.level(v) * saturating_tanh(v * inv_v_smooth)
    }
}

/// Beyond this argument `tanh` is 1 to the last bit: `1 - tanh(x)` is
/// about `2 exp(-2x)`, 8.5e-18 at 20, below half the spacing of doubles
/// just under 1 (5.6e-17), so it rounds to 1.
const TANH_SATURATED: f64 = 20.0;

/// `tanh(x)` to within 2 ulp of the C library's (a test holds it there),
/// at a fraction of its cost: the simulator's friction calls it 24 times a
/// step, and the library's `tanh` (through `expm1`) took a fifth of the
/// step's time.
///
/// Moshier's Cephes `tanh`: below |x| = 0.625 the odd rational form
/// `x + x^3 P(x^2) / Q(x^2)` (Cephes's minimax coefficients, relative
/// error 2.5e-16 over -2..2), above it `1 - 2 / (exp(2|x|) + 1)`, whose
/// value is at least 0.55, so the subtraction loses nothing; from
/// [`TANH_SATURATED`] on, exactly +-1.
#[inline(always)]
fn saturating_tanh(x: f64) -> f64 {
    const P: [f64; 3] = [
        -9.643_991_794_250_523e-1,
        -9.928_772_310_019_186e1,
        -1.614_687_684_417_084_5e3,
    ];
    const Q: [f64; 3] = [
        1.128_116_784_916_329_3e2,
        2.235_488_390_601_004_5e3,
        4.844_063_053_251_255e3,
    ];
    let z = x.abs();
    if z >= TANH_SATURATED {
        1.0f64.copysign(x)
    } else if z >= 0.625 {
        // 1 - 2 / (exp(2z) + 1) with exp(2z) = e / d: one division.
        let (e, d) = exp_mid_ratio(2.0 * z);
        (1.0 - 2.0 * d / (e + d)).copysign(x)
    } else {
        let s = x * x;
        let p = (P[0] * s + P[1]) * s + P[2];
        let q = ((s + Q[0]) * s + Q[1]) * s + Q[2];
        x + x * s * (p / q)
    }
}

/// `exp(x)` for `1.25 <= x < 40`, the range [`saturating_tanh`] needs, as
/// a ratio `(e, d)` with `exp(x) = e / d`, inlined (the library's `exp`,
/// through the PLT, was 2.6 % of the simulator step under `perf`, and
/// tanh's division then waited on exp's): Moshier's Cephes `exp`, `x = n ln 2 +
/// r` with `ln 2` in two parts, `exp(r) = (Q(r^2) + r P(r^2)) / (Q(r^2) -
/// r P(r^2))` (a Pade form, relative error 2e-16 on |r| <= ln 2 / 2), the
/// numerator times `2^n` set in the exponent bits (`n` stays below 60). A
/// test holds `e / d` within 2 ulp of the library's `exp` over the range;
/// `tanh`'s own test, within 2 ulp of the library's, holds too.
#[inline(always)]
fn exp_mid_ratio(x: f64) -> (f64, f64) {
    const P: [f64; 3] = [
        1.261_771_930_748_105_9e-4,
        3.029_944_077_074_419_6e-2,
        // Cephes's 9.99999999999999999910e-1, which rounds to 1.
        1.0,
    ];
    const Q: [f64; 4] = [
        3.001_985_051_386_644_5e-6,
        2.524_483_403_496_841e-3,
        2.272_655_482_081_550_3e-1,
        2.0,
    ];
    const C1: f64 = 6.931_457_519_531_25e-1;
    const C2: f64 = 1.428_606_820_309_417_2e-6;
    // n = round(x / ln 2); x > 0, so truncating x / ln 2 + 1/2 rounds.
    let n = (x * std::f64::consts::LOG2_E + 0.5) as i64;
    let nf = n as f64;
    let r = (x - nf * C1) - nf * C2;
    let rr = r * r;
    let px = r * ((P[0] * rr + P[1]) * rr + P[2]);
    let qx = ((Q[0] * rr + Q[1]) * rr + Q[2]) * rr + Q[3];
    (
        (qx + px) * f64::from_bits(((n + 1023) as u64) << 52),
        qx - px,
    )
}

/// One flexible joint: motor, harmonic drive and their friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexJoint {
    /// Reduction ratio N (input/output).
    pub ratio: f64,
    /// Linear flexspline stiffness K1, N m/rad.
    pub k1: f64,
    /// Cubic flexspline stiffness K3, N m/rad^3.
    pub k3: f64,
    /// Motor rotor plus wave generator inertia J_m, kg m^2 (motor side).
    pub motor_inertia: f64,
    /// Motor-side friction F_m.
    pub motor_friction: Friction,
    /// Link-side friction F_l.
    pub link_friction: Friction,
    /// Motor peak torque, N m: the saturation of the commanded torque.
    pub peak_torque: f64,
}

/// Default smoothing velocities of the Coulomb friction, rad/s.
pub const MOTOR_V_SMOOTH: f64 = 0.01;
/// See [`MOTOR_V_SMOOTH`].
pub const LINK_V_SMOOTH: f64 = 0.01;

impl FlexJoint {
    /// The flexible joint of a catalog joint module; `None` for a module
    /// that is not a joint.
    pub fn from_module(m: &Module) -> Option<FlexJoint> {
        let j = m.joint.as_ref()?;
        Some(FlexJoint {
            ratio: j.drive.ratio,
            k1: j.drive.k1,
            k3: j.drive.k3,
            motor_inertia: j.motor.rotor_inertia + j.drive.inertia,
            motor_friction: Friction {
                viscous: j.motor.viscous_friction,
                coulomb: j.motor.coulomb_friction,
                v_smooth: MOTOR_V_SMOOTH,
                stribeck: j.motor.stribeck_friction,
                v_stribeck: j.motor.stribeck_velocity,
            },
            link_friction: Friction {
                viscous: j.drive.viscous_friction,
                coulomb: j.drive.coulomb_friction,
                v_smooth: LINK_V_SMOOTH,
                stribeck: j.drive.stribeck_friction,
                v_stribeck: j.drive.stribeck_velocity,
            },
            peak_torque: j.motor.peak_torque,
        })
    }

    /// Flexspline torque at deflection `delta` (rad, link side).
    #[inline]
    pub fn spring_torque(&self, delta: f64) -> f64 {
        self.k1 * delta + self.k3 * delta * delta * delta
    }

    /// Stored spring energy at deflection `delta`.
    pub fn spring_energy(&self, delta: f64) -> f64 {
        let d2 = delta * delta;
        0.5 * self.k1 * d2 + 0.25 * self.k3 * d2 * d2
    }

    /// The same joint without friction.
    pub fn frictionless(mut self) -> Self {
        self.motor_friction = Friction::NONE;
        self.link_friction = Friction::NONE;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Stribeck law's limits, analytic: just past the smoothing speed
    /// and far below the Stribeck speed, the level is the breakaway
    /// `F_c + F_s`; far above it, viscous plus Coulomb; odd in `v`; with no
    /// excess, the old law to the bit.
    #[test]
    fn stribeck_friction_falls_from_breakaway_to_coulomb() {
        let f = Friction {
            viscous: 2.0,
            coulomb: 3.0,
            v_smooth: 1e-6,
            stribeck: 1.5,
            v_stribeck: 0.02,
        };
        assert_eq!(f.breakaway(), 4.5);
        let slow = 1e-4; // 100 v_smooth, v_stribeck / 200
        let want = 2.0 * slow + 3.0 + 1.5 * (-(slow / 0.02f64).powi(2)).exp();
        assert!((f.torque(slow) - want).abs() < 1e-12, "{}", f.torque(slow));
        assert!((f.torque(slow) - 4.5).abs() < 1e-3);
        let fast = 1.0; // 50 v_stribeck: exp(-2500) is 0
        assert!((f.torque(fast) - (2.0 + 3.0)).abs() < 1e-12);
        assert_eq!(f.torque(-0.01), -f.torque(0.01));
        let plain = Friction { stribeck: 0.0, ..f };
        for v in [-1.0, -1e-3, 0.0, 1e-7, 0.3] {
            assert_eq!(
                plain.torque(v),
                2.0 * v + 3.0 * saturating_tanh(v / 1e-6),
                "{v}"
            );
        }
    }

    /// The inlined `exp` of the mid range, `e / d`, within 2 ulp of the library's,
    /// on a dense grid over [1.25, 40).
    #[test]
    fn exp_mid_is_the_library_exp_within_two_ulp() {
        let exp_mid = |x: f64| {
            let (e, d) = exp_mid_ratio(x);
            e / d
        };
        let mut worst = 0;
        let mut x = 1.25f64;
        while x < 40.0 {
            let (got, want) = (exp_mid(x), x.exp());
            worst = worst.max((got.to_bits() as i64 - want.to_bits() as i64).unsigned_abs());
            x += 1.0 / 65536.0 + 1e-10;
        }
        assert!(worst <= 2, "worst {worst} ulp");
    }

    /// Within 2 ulp of the C library's `tanh` on a dense grid over the
    /// whole range (both branches and the switch between them), on tiny
    /// arguments, and exactly +-1 where saturated; NaN stays NaN.
    #[test]
    fn saturating_tanh_is_the_library_tanh_within_two_ulp() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        let mut worst = 0;
        let mut x = -30.0f64;
        while x <= 30.0 {
            let (got, want) = (saturating_tanh(x), x.tanh());
            assert_eq!(got.signum(), want.signum(), "{x}");
            worst = worst.max(ulps(got.abs(), want.abs()));
            x += 1.0 / 4096.0 + 1e-9;
        }
        for e in -300..0 {
            for m in [1.0, 3.7, 9.9] {
                let x = m * 10f64.powi(e);
                worst = worst.max(ulps(saturating_tanh(x), x.tanh()));
                worst = worst.max(ulps(-saturating_tanh(-x), x.tanh()));
            }
        }
        for x in [0.625, f64::from_bits(0.625f64.to_bits() - 1), 0.0] {
            worst = worst.max(ulps(saturating_tanh(x), x.tanh()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        for v in [TANH_SATURATED, 25.0, f64::INFINITY] {
            assert_eq!(saturating_tanh(v), 1.0);
            assert_eq!(saturating_tanh(-v), -1.0);
        }
        assert!(saturating_tanh(f64::NAN).is_nan());
    }
}
