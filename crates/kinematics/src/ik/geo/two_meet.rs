//! The two-intersecting family: a 1-D search over the first angle.

use super::{Branch, Candidate, Chain, Pair, Place3, across, pair, rot_mat, turn};
use crate::ik::sp::{TINY, rot, sp1};
use crate::pose::Pose;
use nalgebra::{Matrix3, Vector3};

/// The 1-D search family: the last two axes meet, joints 2 to 4 place
/// their meeting point for each value of the first angle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TwoMeet {
    pub chain: Chain,
    place: Place3,
    /// The meeting point of axes 5 and 6 in the tool frame.
    point_tool: Vector3<f64>,
    /// Axis 6 made perpendicular to axis 5... the vector turned by joint 6.
    across6: Vector3<f64>,
}

/// Samples of the first angle over its range.
pub(crate) const SAMPLES: usize = 256;

/// A sample of the four branches: errors, least-squares flags, angles.
pub(super) type Samples = ([f64; 4], [bool; 4], [[f64; 3]; 4]);

impl TwoMeet {
    pub fn new(chain: Chain) -> Option<TwoMeet> {
        let l = &chain.lines;
        let Pair::Meet(c) = pair(&l[4], &l[5]) else {
            return None;
        };
        let place = Place3::new([l[1], l[2], l[3]], c)?;
        let k5 = l[5].1;
        let x = across(&k5, &l[4].1);
        let x = if x.norm() > TINY {
            x
        } else {
            across(&k5, &Vector3::new(k5.z, k5.x, k5.y))
        };
        Some(TwoMeet {
            chain,
            place,
            point_tool: chain.home.inverse().transform_point(&c),
            across6: x,
        })
    }

    pub fn steps(&self) -> Vec<String> {
        let mut s = vec![format!(
            "1-D search q1: {SAMPLES} samples of its range, zero crossings of the height error of axis 6 along axis 5, refined"
        )];
        s.extend(
            self.place
                .steps(2)
                .into_iter()
                .filter(|x| !x.is_empty())
                .map(|x| format!("{x} (where axes 5 and 6 meet)")),
        );
        s.push("SP1 q5: axis 6 about axis 5".into());
        s.push("SP1 q6: a vector across axis 6".into());
        s
    }

    /// The four branch errors at first angle `q0`, with the branches.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn errors(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        q0: f64,
        tol: f64,
        br: &mut [Branch; 4],
        e: &mut [f64; 4],
        only: Option<usize>,
    ) {
        let l = &self.chain.lines;
        let gp = turn(&l[0], -q0, g);
        self.place.solve_some(&gp, tol, br, only);
        // k5 . (R^T rt k6) - k5 . k6 with R the first four joints'
        // rotation: axis 5 turned by them, against rt k6.
        let (k4, k5) = (&l[4].1, &l[5].1);
        let w = rt * k5;
        let c = k4.dot(k5);
        for (i, (b, ei)) in br.iter().zip(e.iter_mut()).enumerate() {
            if only.is_some_and(|o| o != i) {
                continue;
            }
            let u = rot(&l[0].1, q0, &self.place.turn_vector(&b.q, k4));
            *ei = u.dot(&w) - c;
        }
    }

    /// The solution on branch `b` at first angle `q0`.
    pub(super) fn finish(
        &self,
        rt: &Matrix3<f64>,
        q0: f64,
        b: &Branch,
        ls: bool,
        tol: f64,
    ) -> Candidate {
        let l = &self.chain.lines;
        let r0 = rot_mat(&l[0].1, q0);
        let m = (r0 * self.place.rotation(&b.q)).transpose() * rt;
        let (k4, k5) = (&l[4].1, &l[5].1);
        let r4 = sp1(k4, k5, &(m * k5), tol);
        let y = rot(k4, -r4.a[0], &(m * self.across6));
        let r5 = sp1(k5, &self.across6, &y, tol);
        Candidate {
            q: [q0, b.q[0], b.q[1], b.q[2], r4.a[0], r5.a[0]],
            ls: ls || b.ls,
            free: b.free || r4.free || r5.free,
        }
    }

    /// Every candidate for the chain target `t` with the first angle in
    /// `range` (at most 16); returns how many. When no branch crosses
    /// zero, the sample of least error, flagged least-squares.
    pub fn solve(&self, t: &Pose, range: (f64, f64), tol: f64, out: &mut [Candidate; 16]) -> usize {
        let g = t.transform_point(&self.point_tool);
        let rt = t.rot * self.chain.home.rot.transpose();
        let (lo, hi) = range;
        let full = hi - lo >= std::f64::consts::TAU - 1e-12;
        let span = if full { std::f64::consts::TAU } else { hi - lo };
        // Full turn: samples at lo + span i / N, the last pair wrapping;
        // otherwise both ends sampled.
        let steps = if full { SAMPLES } else { SAMPLES - 1 };
        let at = |i: usize| lo + span * (i as f64) / (steps as f64);
        let mut br = [Branch::default(); 4];
        let mut n = 0;
        let mut best = (f64::INFINITY, 0.0, 0usize);
        let (mut prev, mut first) = (
            ([0.0; 4], [false; 4], [[0.0; 3]; 4]),
            ([0.0; 4], [false; 4], [[0.0; 3]; 4]),
        );
        let mut cur = ([0.0; 4], [false; 4], [[0.0; 3]; 4]);
        let mut before = cur;
        let last = if full { SAMPLES } else { SAMPLES - 1 };
        for i in 0..=last {
            let x = at(i);
            if full && i == SAMPLES {
                cur = first;
            } else {
                self.errors(&g, &rt, x, tol, &mut br, &mut cur.0, None);
                for b in 0..4 {
                    cur.1[b] = br[b].ls;
                    cur.2[b] = br[b].q;
                    if cur.0[b].abs() < best.0 {
                        best = (cur.0[b].abs(), x, b);
                    }
                }
            }
            if i == 0 {
                first = cur;
            } else {
                for b in 0..4 {
                    // A branch that shares its values with an earlier one
                    // (a single root fills two slots) is that branch.
                    if (0..b).any(|o| prev.0[o] == prev.0[b] && cur.0[o] == cur.0[b]) {
                        continue;
                    }
                    self.between(&g, &rt, b, (at(i - 1), x), (&prev, &cur), tol, out, &mut n);
                }
            }
            if i >= 2 {
                self.dips(
                    &g,
                    &rt,
                    [at(i - 2), at(i - 1), x],
                    [&before, &prev, &cur],
                    tol,
                    out,
                    &mut n,
                );
            }
            before = prev;
            prev = cur;
        }
        if n == 0 {
            let mut rb = [Branch::default(); 4];
            let mut re = [0.0; 4];
            self.errors(&g, &rt, best.1, tol, &mut rb, &mut re, None);
            out[0] = self.finish(&rt, best.1, &rb[best.2], true, tol);
            n = 1;
        }
        n
    }
}
