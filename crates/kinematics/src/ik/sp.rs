//! The canonical subproblems of geometric inverse kinematics (Paden and
//! Kahan's, in the numbering of Elias and Wen's IK-Geo), each over unit
//! axes through the origin, each with every solution, and each saying when
//! it had to settle for the least-squares answer or when its angle is free.
//!
//! - SP1: the turn about `k` that carries `p` onto `q`.
//! - SP2: the turns about `k1` and `k2` that carry `p1` and `p2` onto one
//!   point.
//! - SP3: the turns about `k` that put `p1` at distance `d` from `p2`.
//! - SP4: the turns about `k` that give `p` the height `d` along `h`.
//!
//! SP3 and SP4 are one trigonometric equation, `a cos t + b sin t = c`
//! ([`trig`]); SP2 is an SP4 followed by an SP1.
//!
//! Nothing here allocates: answers come back in [`Roots`], at most two.

use nalgebra::Vector3;

/// Lengths below this are zero, m or (for unit vectors) 1.
pub(crate) const TINY: f64 = 1e-10;

/// A point this near its turn's axis (m, or 1 for unit vectors) makes the
/// angle free: a singularity. The acos of a root near a tangency carries
/// an error of the square root of the rounding, about 1e-8, so a point
/// that should lie on the axis lies up to that far from it.
const FREE: f64 = 1e-7;

/// Up to two angles, and what kind of answer they are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Roots {
    pub a: [f64; 2],
    pub n: usize,
    /// No exact solution: the angle(s) of the least error instead.
    pub ls: bool,
    /// The equation holds for every angle (or the solution is one of a
    /// continuum): one representative is given.
    pub free: bool,
}

impl Roots {
    fn one(a: f64, ls: bool, free: bool) -> Roots {
        Roots {
            a: [a, 0.0],
            n: 1,
            ls,
            free,
        }
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.a[..self.n]
    }
}

/// Every `t` with `a cos t + b sin t = c`: two (equal at tangency), or, when
/// `|c|` exceeds `hypot(a, b)`, the one `t` of least error, flagged; when
/// `a` and `b` both vanish, `t = 0`, flagged free (if `c` vanishes too) or
/// least-squares.
pub(crate) fn trig(a: f64, b: f64, c: f64) -> Roots {
    let r = a.hypot(b);
    if r < TINY {
        return Roots::one(0.0, c.abs() > TINY, c.abs() <= TINY);
    }
    let phi = b.atan2(a);
    let x = c / r;
    if x.abs() <= 1.0 {
        let d = x.acos();
        Roots {
            a: [phi + d, phi - d],
            n: 2,
            ls: false,
            free: false,
        }
    } else if x > 1.0 {
        Roots::one(phi, true, false)
    } else {
        Roots::one(phi + std::f64::consts::PI, true, false)
    }
}

/// `v` turned by `t` about unit `k` (Rodrigues).
#[inline]
pub(crate) fn rot(k: &Vector3<f64>, t: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = crate::trig::sin_cos(t);
    v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c))
}

/// SP1: the angle `t` that turns `p` about unit `k` onto `q` (or nearest
/// it). Least-squares when their heights along `k` or their distances from
/// it differ by more than `tol`; free when `p` lies on the axis.
pub(crate) fn sp1(k: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>, tol: f64) -> Roots {
    let (kp, kq) = (k.dot(p), k.dot(q));
    let (pp, qp) = (p - k * kp, q - k * kq);
    let (np, nq) = (pp.norm(), qp.norm());
    if np < TINY {
        return Roots::one(0.0, nq > tol || (kp - kq).abs() > tol, true);
    }
    let t = k.dot(&pp.cross(&qp)).atan2(pp.dot(&qp));
    Roots::one(t, (kp - kq).abs() > tol || (np - nq).abs() > tol, np < FREE)
}

/// SP4: every `t` with `h . rot(k, t, p) = d`.
pub(crate) fn sp4(h: &Vector3<f64>, k: &Vector3<f64>, p: &Vector3<f64>, d: f64) -> Roots {
    let kp = k.dot(p);
    let perp = p - k * kp;
    trig(h.dot(&perp), h.dot(&k.cross(p)), d - h.dot(k) * kp)
}

/// SP3: every `t` with `|rot(k, t, p1) - p2| = d`.
pub(crate) fn sp3(k: &Vector3<f64>, p1: &Vector3<f64>, p2: &Vector3<f64>, d: f64) -> Roots {
    // |R p1 - p2|^2 = |p1|^2 + |p2|^2 - 2 p2 . R p1: an SP4 on p2.
    let c = 0.5 * (p1.norm_squared() + p2.norm_squared() - d * d);
    sp4(p2, k, p1, c)
}

/// SP2: the pairs `(t1, t2)` with `rot(k1, t1, p1) = rot(k2, t2, p2)`, for
/// axes that are not parallel and `|p1| = |p2|`; at most two.
/// Least-squares when no pair is exact (the heights do not fit), free when
/// one of the turns does not matter (a point on its axis).
pub(crate) fn sp2(
    k1: &Vector3<f64>,
    k2: &Vector3<f64>,
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    tol: f64,
    out: &mut [(f64, f64); 2],
) -> (usize, bool, bool) {
    // The meeting point z keeps p1's height along k1: k1 . rot(k2, t2, p2)
    // = k1 . p1 (an SP4 in t2); then t1 turns p1 onto z (an SP1).
    // Exact when the SP4 is: the SP1 after it then turns between equal
    // heights, and the lengths are the caller's to make equal (a rounding
    // error there is no least-squares answer).
    let r2 = sp4(k1, k2, p2, k1.dot(p1));
    let (ls, mut free) = (r2.ls, r2.free);
    let mut n = 0;
    for &t2 in r2.as_slice() {
        let z = rot(k2, t2, p2);
        let r1 = sp1(k1, p1, &z, tol);
        free |= r1.free;
        out[n] = (r1.a[0], t2);
        n += 1;
    }
    (n, ls, free)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z).normalize()
    }

    fn turned(k: &Vector3<f64>, t: f64, v: &Vector3<f64>) -> Vector3<f64> {
        Rotation3::from_axis_angle(&Unit::new_unchecked(*k), t) * v
    }

    #[test]
    fn rodrigues_matches_nalgebras_rotation() {
        let k = unit(0.3, -0.2, 0.9);
        let v = Vector3::new(0.4, 1.0, -0.7);
        for t in [-3.0, -0.5, 0.0, 1.2, 3.1] {
            assert!((rot(&k, t, &v) - turned(&k, t, &v)).norm() < 1e-14);
        }
    }

    #[test]
    fn each_subproblem_recovers_the_angle_that_made_its_data() {
        let k1 = unit(0.3, -0.2, 0.9);
        let k2 = unit(-0.5, 0.8, 0.1);
        let p = Vector3::new(0.4, 1.0, -0.7);
        let h = unit(1.0, 0.5, -0.2);
        for t in [-2.9, -1.0, 0.2, 1.7, 3.0] {
            let q = turned(&k1, t, &p);
            let r = sp1(&k1, &p, &q, 1e-9);
            assert!(
                !r.ls && ((r.a[0] - t + 1.0).rem_euclid(std::f64::consts::TAU) - 1.0).abs() < 1e-12
            );
            // SP4 and SP3: the generating angle is one of the two roots.
            let has = |r: Roots| {
                r.as_slice().iter().any(|a| {
                    let d = (a - t).rem_euclid(std::f64::consts::TAU);
                    d.min(std::f64::consts::TAU - d) < 1e-9
                })
            };
            let r4 = sp4(&h, &k1, &p, h.dot(&q));
            assert!(!r4.ls && has(r4), "{r4:?} {t}");
            let p2 = Vector3::new(0.1, -0.3, 0.5);
            let r3 = sp3(&k1, &p, &p2, (q - p2).norm());
            assert!(!r3.ls && has(r3), "{r3:?} {t}");
            // Every root is a root.
            for a in r3.as_slice() {
                assert!(((rot(&k1, *a, &p) - p2).norm() - (q - p2).norm()).abs() < 1e-12);
            }
            // SP2 from a pair (t, 0.7 - t).
            let z = turned(&k2, 0.7 - t, &p);
            let p1 = turned(&k1, -t, &z);
            let mut out = [(0.0, 0.0); 2];
            let (n, ls, free) = sp2(&k1, &k2, &p1, &p, 1e-9, &mut out);
            assert!(!ls && !free && n == 2);
            for (a, b) in &out[..n] {
                assert!((rot(&k1, *a, &p1) - rot(&k2, *b, &p)).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn unreachable_data_give_the_least_squares_angle_flagged() {
        let k = Vector3::z();
        let p = Vector3::new(1.0, 0.0, 0.0);
        // Distance 3 from a point 1 away from a circle of radius 1: the
        // farthest point of the circle, flagged.
        let r = sp3(&k, &p, &Vector3::new(-1.0, 0.0, 0.0), 3.0);
        assert!(r.ls && r.n == 1);
        assert!((rot(&k, r.a[0], &p) - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        // A point on the axis: the angle is free.
        let r = sp1(
            &k,
            &Vector3::new(0.0, 0.0, 1.0),
            &Vector3::new(0.0, 0.0, 1.0),
            1e-9,
        );
        assert!(r.free && !r.ls);
    }
}
