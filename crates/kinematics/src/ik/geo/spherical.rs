//! The spherical wrist, in closed form.

use super::{Branch, Candidate, Chain, GEO_TOL, Pair, Place3, across, pair};
use crate::ik::sp::{TINY, rot, sp1, sp4};
use crate::pose::Pose;
use nalgebra::{Matrix3, Vector3};

/// The closed-form spherical wrist: the first three joints place the
/// wrist centre, the last three turn the tool.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Spherical {
    pub chain: Chain,
    place: Place3,
    /// The wrist centre in the tool frame.
    centre_tool: Vector3<f64>,
}

impl Spherical {
    pub fn new(chain: Chain) -> Option<Spherical> {
        let l = &chain.lines;
        // Axes 4 and 5 meet, and axis 6 passes where they meet (at q = 0
        // it may lie along axis 4: the wrist's singular home).
        let (Pair::Meet(c), Pair::Meet(_)) = (pair(&l[3], &l[4]), pair(&l[4], &l[5])) else {
            return None;
        };
        if across(&l[5].1, &(c - l[5].0)).norm() > GEO_TOL {
            return None;
        }
        let place = Place3::new([l[0], l[1], l[2]], c)?;
        Some(Spherical {
            chain,
            place,
            centre_tool: chain.home.inverse().transform_point(&c),
        })
    }

    pub fn steps(&self) -> Vec<String> {
        let mut s: Vec<String> = self
            .place
            .steps(1)
            .into_iter()
            .filter(|x| !x.is_empty())
            .map(|x| format!("{x} (wrist centre)"))
            .collect();
        s.push("SP4 q5: height of axis 6 along axis 4 (SP2 on joints 4 and 5)".into());
        s.push("SP1 q4: axis 6 about axis 4".into());
        s.push("SP1 q6: a vector across axis 6".into());
        s
    }

    /// Every candidate for the chain target `t` (at most 8), into `out`;
    /// returns how many.
    pub fn solve(&self, t: &Pose, tol: f64, out: &mut [Candidate; 16]) -> usize {
        let g = t.transform_point(&self.centre_tool);
        let mut br = [Branch::default(); 4];
        self.place.solve(&g, tol, &mut br);
        let rt = t.rot * self.chain.home.rot.transpose();
        let l = &self.chain.lines;
        let mut n = 0;
        for b in &br {
            let w = self.place.rotation(&b.q).transpose() * rt;
            let (ws, m) = wrist([&l[3].1, &l[4].1, &l[5].1], &w, tol);
            for (q3, ls, free) in &ws[..m] {
                out[n] = Candidate {
                    q: [b.q[0], b.q[1], b.q[2], q3[0], q3[1], q3[2]],
                    ls: *ls || b.ls,
                    free: *free || b.free,
                };
                n += 1;
            }
        }
        n
    }
}

/// The three wrist angles with `R(k0, a) R(k1, b) R(k2, c) = w`, axes
/// through one point: at most 2, each with its least-squares and free
/// flags.
type WristAnswer = ([f64; 3], bool, bool);

fn wrist(k: [&Vector3<f64>; 3], w: &Matrix3<f64>, tol: f64) -> ([WristAnswer; 2], usize) {
    // R1 k2 = R0^T w k2: the height of k2 along k0 fixes b (SP4), then a
    // turns R1 k2 onto w k2 (SP1), then c a vector across k2 (SP1).
    let wk2 = w * k[2];
    let r1 = sp4(k[0], k[1], k[2], k[0].dot(&wk2));
    let x = across(k[2], k[1]);
    let x = if x.norm() > TINY {
        x
    } else {
        across(k[2], &Vector3::new(k[2].z, k[2].x, k[2].y))
    };
    let wx = w * x;
    let mut out = [([0.0; 3], false, false); 2];
    for (o, &b) in out.iter_mut().zip(r1.as_slice()) {
        let mut b = b;
        let mut v = rot(k[1], b, k[2]);
        let mut r0 = sp1(k[0], &v, &wk2, tol);
        if r0.free {
            // Singular: axis 6 turned onto axis 4's line. The tangent root
            // of the SP4 carries the acos's error (about 1e-8); the turn
            // that puts k2 exactly onto +-k0 is an SP1.
            let target = k[0] * k[0].dot(&wk2).signum();
            b = sp1(k[1], k[2], &target, tol).a[0];
            v = rot(k[1], b, k[2]);
            r0 = sp1(k[0], &v, &wk2, tol);
            r0.free = true;
        }
        let a = r0.a[0];
        // R2 x = R1^T R0^T w x.
        let y = rot(k[1], -b, &rot(k[0], -a, &wx));
        let r2 = sp1(k[2], &x, &y, tol);
        *o = ([a, b, r2.a[0]], r1.ls, r0.free || r2.free);
    }
    (out, r1.n)
}
