//! Three joints that place a point, in closed form.

use super::{GEO_TOL, Line, Pair, across, pair, rot_mat, turn};
use crate::ik::sp::{Roots, rot, sp1, sp2, sp3, sp4};
use nalgebra::{Matrix3, Vector3};

/// One answer of [`Place3`]: three angles, and whether they are exact.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Branch {
    pub q: [f64; 3],
    /// Least-squares: no exact answer on this branch.
    pub ls: bool,
    /// One of a continuum (an angle that does not matter).
    pub free: bool,
}

/// How [`Place3`] solves.
#[derive(Debug, Clone, Copy)]
enum How3 {
    /// Axes 1 and 2 meet at the point: SP3 on joint 3, SP2 on 1 and 2.
    Meet01(Vector3<f64>),
    /// Axes 2 and 3 meet: SP3 on joint 1, SP2 on 2 and 3.
    Meet12(Vector3<f64>),
    /// Axes 1 and 2 parallel: SP4 on 3, SP3 on 2, SP1 on 1.
    Par01,
    /// Axes 2 and 3 parallel: SP4 on 1, SP3 on 3, SP1 on 2.
    Par12,
}

/// Three joints that carry a point to a target position, in closed form:
/// every answer (at most 4), as four branches in a fixed order (2 x 2
/// roots; a single root fills both of its slots), so that each branch is a
/// continuous function of the target.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Place3 {
    lines: [Line; 3],
    point: Vector3<f64>,
    how: How3,
}

impl Place3 {
    /// The decomposition for these axes carrying `point`, or `None` when no
    /// two neighbours meet or are parallel (or two are one line).
    pub fn new(lines: [Line; 3], point: Vector3<f64>) -> Option<Place3> {
        let p01 = pair(&lines[0], &lines[1]);
        let p12 = pair(&lines[1], &lines[2]);
        if matches!(p01, Pair::Same) || matches!(p12, Pair::Same) {
            return None;
        }
        // A point on the last axis never moves with that joint: the three
        // cannot place it (two equations for two angles are left).
        if across(&lines[2].1, &(point - lines[2].0)).norm() < GEO_TOL {
            return None;
        }
        let par = |a: &Vector3<f64>, b: &Vector3<f64>| a.cross(b).norm() < GEO_TOL;
        let how = match (p01, p12) {
            (Pair::Meet(o), _) => How3::Meet01(o),
            (_, Pair::Meet(o)) => How3::Meet12(o),
            (Pair::Parallel, _) if !par(&lines[0].1, &lines[2].1) => How3::Par01,
            (_, Pair::Parallel) if !par(&lines[0].1, &lines[2].1) => How3::Par12,
            _ => return None,
        };
        Some(Place3 { lines, point, how })
    }

    /// The subproblems, in the order they are solved, joints numbered
    /// from `first` (1-based).
    pub fn steps(&self, first: usize) -> [String; 3] {
        let j = |i: usize| first + i;
        match self.how {
            How3::Meet01(_) => [
                format!(
                    "SP3 q{}: distance from where axes {} and {} meet",
                    j(2),
                    j(0),
                    j(1)
                ),
                format!("SP2 q{},q{}: two turns about meeting axes", j(0), j(1)),
                String::new(),
            ],
            How3::Meet12(_) => [
                format!(
                    "SP3 q{}: distance from where axes {} and {} meet",
                    j(0),
                    j(1),
                    j(2)
                ),
                format!("SP2 q{},q{}: two turns about meeting axes", j(1), j(2)),
                String::new(),
            ],
            How3::Par01 => [
                format!(
                    "SP4 q{}: height along parallel axes {} and {}",
                    j(2),
                    j(0),
                    j(1)
                ),
                format!("SP3 q{}: distance from axis {}", j(1), j(0)),
                format!("SP1 q{}", j(0)),
            ],
            How3::Par12 => [
                format!(
                    "SP4 q{}: height along parallel axes {} and {}",
                    j(0),
                    j(1),
                    j(2)
                ),
                format!("SP3 q{}: distance from axis {}", j(2), j(1)),
                format!("SP1 q{}", j(1)),
            ],
        }
    }

    /// The four branches that carry the point to `g`.
    pub fn solve(&self, g: &Vector3<f64>, tol: f64, out: &mut [Branch; 4]) {
        self.solve_some(g, tol, out, None);
    }

    /// [`Place3::solve`], only branch `only` (and its slot partner) when
    /// given; the other slots are left as they were.
    pub fn solve_some(
        &self,
        g: &Vector3<f64>,
        tol: f64,
        out: &mut [Branch; 4],
        only: Option<usize>,
    ) {
        match self.how {
            How3::Meet01(o) => self.meet01(&o, g, tol, out, only),
            How3::Meet12(o) => self.meet12(&o, g, tol, out, only),
            How3::Par01 => self.par01(g, tol, out, only),
            How3::Par12 => self.par12(g, tol, out, only),
        }
    }

    /// Axes 1 and 2 meet at `o`: SP3 on joint 3, SP2 on 1 and 2.
    #[inline]
    fn meet01(
        &self,
        o: &Vector3<f64>,
        g: &Vector3<f64>,
        tol: f64,
        out: &mut [Branch; 4],
        only: Option<usize>,
    ) {
        let [l0, l1, l2] = &self.lines;
        let c = &self.point;
        let r = sp3(&l2.1, &(c - l2.0), &(o - l2.0), (g - o).norm());
        let t2 = first(out, &r);
        for (i, &t) in t2.iter().enumerate() {
            if skip(only, i) {
                continue;
            }
            let y = turn(l2, t, c);
            let mut pr = [(0.0, 0.0); 2];
            let (n, ls, free) = sp2(&l0.1, &l1.1, &(g - o), &(y - o), tol, &mut pr);
            for j in 0..2 {
                let (a, b) = pr[j.min(n - 1)];
                let br = &mut out[2 * i + j];
                br.q = [-a, b, t];
                br.ls |= ls;
                br.free |= free;
            }
        }
    }

    /// Axes 2 and 3 meet at `o`: SP3 on joint 1, SP2 on 2 and 3.
    #[inline]
    fn meet12(
        &self,
        o: &Vector3<f64>,
        g: &Vector3<f64>,
        tol: f64,
        out: &mut [Branch; 4],
        only: Option<usize>,
    ) {
        let [l0, l1, l2] = &self.lines;
        let c = &self.point;
        let r = sp3(&l0.1, &(g - l0.0), &(o - l0.0), (c - o).norm());
        let t0 = first(out, &r);
        for (i, &t) in t0.iter().enumerate() {
            if skip(only, i) {
                continue;
            }
            let gp = turn(l0, t, g);
            let mut pr = [(0.0, 0.0); 2];
            let (n, ls, free) = sp2(&l1.1, &l2.1, &(gp - o), &(c - o), tol, &mut pr);
            for j in 0..2 {
                let (a, b) = pr[j.min(n - 1)];
                let br = &mut out[2 * i + j];
                br.q = [-t, -a, b];
                br.ls |= ls;
                br.free |= free;
            }
        }
    }

    /// Axes 1 and 2 parallel: SP4 on 3, SP3 on 2, SP1 on 1.
    #[inline]
    fn par01(&self, g: &Vector3<f64>, tol: f64, out: &mut [Branch; 4], only: Option<usize>) {
        let [l0, l1, l2] = &self.lines;
        let c = &self.point;
        let k = l0.1;
        let r = sp4(&k, &l2.1, &(c - l2.0), k.dot(&(g - l2.0)));
        let t2 = first(out, &r);
        for (i, &t) in t2.iter().enumerate() {
            if skip(only, i) {
                continue;
            }
            let y = turn(l2, t, c);
            let r1 = sp3(
                &k,
                &across(&k, &(y - l1.0)),
                &across(&k, &(l0.0 - l1.0)),
                across(&k, &(g - l0.0)).norm(),
            );
            for j in 0..2 {
                let a = r1.a[j.min(r1.n - 1)];
                let z = turn(l1, a, &y);
                let r0 = sp1(&k, &(z - l0.0), &(g - l0.0), tol);
                let br = &mut out[2 * i + j];
                br.q = [r0.a[0], a, t];
                br.ls |= r1.ls;
                br.free |= r1.free || r0.free;
            }
        }
    }

    /// Axes 2 and 3 parallel: SP4 on 1, SP3 on 3, SP1 on 2.
    #[inline]
    fn par12(&self, g: &Vector3<f64>, tol: f64, out: &mut [Branch; 4], only: Option<usize>) {
        let [l0, l1, l2] = &self.lines;
        let c = &self.point;
        let k = l1.1;
        let r = sp4(&k, &l0.1, &(g - l0.0), k.dot(&(c - l0.0)));
        let t0 = first(out, &r);
        for (i, &t) in t0.iter().enumerate() {
            if skip(only, i) {
                continue;
            }
            let gp = turn(l0, t, g);
            let r2 = sp3(
                &k,
                &across(&k, &(c - l2.0)),
                &across(&k, &(l1.0 - l2.0)),
                across(&k, &(gp - l1.0)).norm(),
            );
            for j in 0..2 {
                let b = r2.a[j.min(r2.n - 1)];
                let y = turn(l2, b, c);
                let r1 = sp1(&k, &(y - l1.0), &(gp - l1.0), tol);
                let br = &mut out[2 * i + j];
                br.q = [-t, r1.a[0], b];
                br.ls |= r2.ls;
                br.free |= r2.free || r1.free;
            }
        }
    }

    /// `v` turned by the three joints at `q`.
    #[inline]
    pub fn turn_vector(&self, q: &[f64; 3], v: &Vector3<f64>) -> Vector3<f64> {
        let [l0, l1, l2] = &self.lines;
        rot(&l0.1, q[0], &rot(&l1.1, q[1], &rot(&l2.1, q[2], v)))
    }

    /// The rotation of the three joints at `q`.
    pub fn rotation(&self, q: &[f64; 3]) -> Matrix3<f64> {
        rot_mat(&self.lines[0].1, q[0])
            * rot_mat(&self.lines[1].1, q[1])
            * rot_mat(&self.lines[2].1, q[2])
    }
}

/// Whether slot pair `i` is left as it was: only branch `only` is wanted,
/// and it is in the other pair.
#[inline]
fn skip(only: Option<usize>, i: usize) -> bool {
    only.is_some_and(|b| b / 2 != i)
}

/// The first subproblem's two roots (a single root twice), with its flags
/// in every slot: the second pair starts as a copy of the first.
#[inline]
fn first(out: &mut [Branch; 4], r: &Roots) -> [f64; 2] {
    let a = [r.a[0], if r.n > 1 { r.a[1] } else { r.a[0] }];
    for j in 0..2 {
        out[j].ls = r.ls;
        out[j].free = r.free;
    }
    out[2] = out[0];
    out[3] = out[1];
    a
}
