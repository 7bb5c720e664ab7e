//! The sine and cosine of a joint angle, for the kernels' inner loops.
//!
//! Every kernel starts from the joints' sines and cosines: on the 3-joint
//! `puma` the C library's `sincos` took a quarter of CRBA's instructions
//! (about 105 a call, through the PLT, with its wide-range reduction). A
//! joint angle is a few radians, so a short reduction does: this is
//! Moshier's Cephes `sin`/`cos` (reduction by pi/4 in three parts, the
//! minimax polynomials of degree 13 and 14 on [-pi/4, pi/4], peak relative
//! error 2.2e-16 over +-1e9), evaluated once for both and inlined. A test
//! holds it within 2 ulp of the library's `sin_cos` (1 ulp at all but one
//! of 163,840 points of a grid over +-40 rad) wherever that is above
//! 1e-9 in size, and within 1e-22 of it nearer the zeros.

/// Beyond this size the library's `sin_cos` is called: the three-part
/// reduction is exact while `y * DP1` is (DP1 has 24 significant bits, so
/// for `y < 2^29`); 1e6 rad, thousands of turns, is far inside that.
const FAST_RANGE: f64 = 1.0e6;

/// `(x.sin(), x.cos())`, as [`f64::sin_cos`] to within 2 ulp (a test), at
/// a fraction of its cost for |x| <= 1e6; beyond that, and for a
/// non-finite `x`, it is `f64::sin_cos`.
#[inline(always)]
// The constants as Cephes publishes them (each rounds to the same double).
#[allow(clippy::excessive_precision)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // pi/4 as DP1 + DP2 + DP3, each with few enough bits that y * DPk is
    // exact for the y of FAST_RANGE.
    const DP1: f64 = 7.853_981_256_484_985_351_56e-1;
    const DP2: f64 = 3.774_894_707_930_798_176_68e-8;
    const DP3: f64 = 2.695_151_429_079_059_526_45e-15;
    const FOUR_OVER_PI: f64 = 1.273_239_544_735_162_686_15;
    const SIN: [f64; 6] = [
        1.589_623_015_765_465_680_60e-10,
        -2.505_074_776_285_780_728_66e-8,
        2.755_731_362_138_572_452_13e-6,
        -1.984_126_982_958_953_859_96e-4,
        8.333_333_333_322_118_588_78e-3,
        -1.666_666_666_666_663_072_95e-1,
    ];
    const COS: [f64; 6] = [
        -1.135_853_652_138_768_173_00e-11,
        2.087_570_084_197_473_167_78e-9,
        -2.755_731_417_929_673_881_12e-7,
        2.480_158_728_885_170_453_48e-5,
        -1.388_888_888_887_305_641_16e-3,
        4.166_666_666_666_659_292_18e-2,
    ];
    let ax = x.abs();
    if ax > FAST_RANGE || ax.is_nan() {
        return x.sin_cos();
    }
    // The octant, rounded up to even: j = 2k, k the quadrant (truncation
    // is floor for ax >= 0, and needs no SSE4.1 `roundsd`).
    let j = ((ax * FOUR_OVER_PI) as i64 + 1) & !1;
    let y = j as f64;
    let z = ((ax - y * DP1) - y * DP2) - y * DP3;
    let zz = z * z;
    let poly =
        |c: &[f64; 6]| ((((c[0] * zz + c[1]) * zz + c[2]) * zz + c[3]) * zz + c[4]) * zz + c[5];
    let s = z + z * zz * poly(&SIN);
    let c = 1.0 - 0.5 * zz + zz * zz * poly(&COS);
    // sin and cos of ax = k pi/2 + z by the quadrant.
    let k = (j >> 1) & 3;
    let (sa, ca) = if k & 1 == 0 { (s, c) } else { (c, -s) };
    let (sa, ca) = if k & 2 == 0 { (sa, ca) } else { (-sa, -ca) };
    (if x.is_sign_negative() { -sa } else { sa }, ca)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        if a.signum() != b.signum() {
            return u64::MAX;
        }
        (a.abs().to_bits() as i64 - b.abs().to_bits() as i64).unsigned_abs()
    }

    /// Within 2 ulp of the library's `sin_cos` on a dense grid over
    /// +-40 rad (every octant's boundaries, many times), on joint-sized
    /// random angles, on large angles up to the fast range, and at the
    /// octant boundaries themselves; near a zero of sin or cos (a value
    /// below 1e-9) within 1e-22 absolute, the reduction's error there;
    /// the library's own result beyond the range and for non-finite input.
    #[test]
    fn sin_cos_is_the_library_sin_cos_within_two_ulp() {
        let mut worst = 0u64;
        let mut worst_abs = 0.0f64;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (ws, wc) = x.sin_cos();
            for (got, want) in [(s, ws), (c, wc)] {
                if want.abs() < 1e-9 {
                    worst_abs = worst_abs.max((got - want).abs());
                } else {
                    worst = worst.max(ulps(got, want));
                }
            }
        };
        // The grid, where the library's value is above 1e-9: 1 ulp at all
        // but one of its 163,840 points.
        let (mut grid, mut over_one) = (0, 0);
        let mut x = -40.0f64;
        while x <= 40.0 {
            check(x);
            let ((s, c), (ws, wc)) = (sin_cos(x), x.sin_cos());
            for (got, want) in [(s, ws), (c, wc)] {
                if want.abs() >= 1e-9 {
                    grid += 1;
                    over_one += usize::from(ulps(got, want) > 1);
                }
            }
            x += 1.0 / 1024.0 + 1e-9;
        }
        assert_eq!(grid, 163_840);
        assert!(over_one <= 1, "{over_one} grid points over 1 ulp");
        // A seeded linear congruential walk over joint-sized and large
        // angles.
        let mut u: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..200_000 {
            u = u
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let r = (u >> 11) as f64 / (1u64 << 53) as f64;
            check((r - 0.5) * 8.0);
            check((r - 0.5) * 2.0 * FAST_RANGE);
        }
        for k in -64..=64 {
            let b = f64::from(k) * std::f64::consts::FRAC_PI_4;
            for x in [
                b,
                f64::from_bits(b.to_bits() + 1),
                f64::from_bits(b.to_bits().max(1) - 1),
            ] {
                check(x);
            }
        }
        for x in [0.0, -0.0, 1e-300, -1e-300, 1e-8, FAST_RANGE, -FAST_RANGE] {
            check(x);
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert!(worst_abs <= 1e-22, "worst near a zero {worst_abs:e}");
        for x in [2.0 * FAST_RANGE, -1e12, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            let (ws, wc) = x.sin_cos();
            assert!(
                s.to_bits() == ws.to_bits() && c.to_bits() == wc.to_bits(),
                "{x}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
    }
}
