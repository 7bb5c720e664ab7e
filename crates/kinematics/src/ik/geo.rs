//! Geometric inverse kinematics by subproblem decomposition (the method of
//! Elias and Wen's IK-Geo, with the automatic choice of family of
//! Ostermeier, Külz and Althoff's EAIK), on the joint screws at q = 0.
//!
//! A revolute chain is `T(q) = A_1(q_1) ... A_n(q_n) H`, `A_i` the turn
//! about joint i's axis line at q = 0 and `H` the tool pose at q = 0 (the
//! product of exponentials). The axes are classified once per model: which
//! pairs meet, which are parallel (within [`GEO_TOL`]). Then:
//!
//! - **Position of a point by three joints** ([`Place3`]): when two
//!   neighbouring axes meet, the point's distance from where they meet is
//!   fixed by the third joint alone (SP3), and the two turns that remain
//!   are an SP2; when two neighbours are parallel, the point's height along
//!   them is fixed by the third (SP4), its distance from the pair's first
//!   axis by the second (SP3), and the last is an SP1. At most 4 answers.
//!   Three skew axes take a 1-D search over the first angle.
//! - **Spherical wrist** (the last three axes meet): the wrist centre is
//!   fixed in the tool frame, the first three joints place it
//!   ([`Place3`]), and the wrist's orientation is an SP2 (SP4 then SP1) and
//!   an SP1. At most 8 solutions, in closed form.
//! - **Two intersecting** (the last two axes meet): the meeting point is
//!   fixed in the tool frame; for each value of the first angle, joints 2
//!   to 4 place it in closed form ([`Place3`]), and joints 5 and 6 must
//!   then turn axis 6 onto where the orientation wants it, which they can
//!   only when its height along axis 5 is right: that height's error is a
//!   function of the first angle alone, and its zero crossings on a fine
//!   sample, refined, are the solutions. At most 16.
//! - Either of the last two with base and tool swapped (the first three
//!   axes meet, or the first two): the chain read backwards,
//!   `T^-1 = B_n(-q_n) ... B_1(-q_1) H^-1` with `B_i` axis i seen from
//!   the tool at q = 0, is of the same form.
//!
//! Every other 6-joint arm, and every arm of another length, has no
//! decomposition here: the caller's numeric search takes it.

use super::sp::{Roots, TINY, rot, sp1, sp2, sp3, sp4};
use crate::pose::Pose;
use nalgebra::{Matrix3, Vector3};

/// Axes closer than this meet, m; directions closer than this (the sine
/// of their angle) are parallel.
pub const GEO_TOL: f64 = 1e-9;

/// An axis line: a point on it and its unit direction.
pub(crate) type Line = (Vector3<f64>, Vector3<f64>);

/// How two axis lines lie.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Pair {
    /// They cross at this point.
    Meet(Vector3<f64>),
    /// Parallel, apart.
    Parallel,
    /// One line.
    Same,
    /// Neither meet nor parallel.
    Skew,
}

/// How `a` and `b` lie, within [`GEO_TOL`].
pub(crate) fn pair(a: &Line, b: &Line) -> Pair {
    let n = a.1.cross(&b.1);
    let w = b.0 - a.0;
    if n.norm() < GEO_TOL {
        if w.cross(&a.1).norm() < GEO_TOL {
            Pair::Same
        } else {
            Pair::Parallel
        }
    } else if (w.dot(&n) / n.norm()).abs() < GEO_TOL {
        // The midpoint of the common perpendicular.
        let (u, v) = (a.1, b.1);
        let w0 = a.0 - b.0;
        let (uv, uw, vw) = (u.dot(&v), u.dot(&w0), v.dot(&w0));
        let den = 1.0 - uv * uv;
        let s = (uv * vw - uw) / den;
        let t = (vw - uv * uw) / den;
        Pair::Meet(0.5 * ((a.0 + u * s) + (b.0 + v * t)))
    } else {
        Pair::Skew
    }
}

/// The rotation by `t` about unit `k`.
#[inline]
pub(crate) fn rot_mat(k: &Vector3<f64>, t: f64) -> Matrix3<f64> {
    let (s, c) = crate::trig::sin_cos(t);
    let v = 1.0 - c;
    Matrix3::new(
        c + k.x * k.x * v,
        k.x * k.y * v - k.z * s,
        k.x * k.z * v + k.y * s,
        k.y * k.x * v + k.z * s,
        c + k.y * k.y * v,
        k.y * k.z * v - k.x * s,
        k.z * k.x * v - k.y * s,
        k.z * k.y * v + k.x * s,
        c + k.z * k.z * v,
    )
}

/// Point `x` turned by `t` about line `l`.
#[inline]
fn turn(l: &Line, t: f64, x: &Vector3<f64>) -> Vector3<f64> {
    rot(&l.1, t, &(x - l.0)) + l.0
}

/// `v` less its part along unit `k`.
#[inline]
fn across(k: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    v - k * k.dot(v)
}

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
        let skip = |i: usize| only.is_some_and(|b| b / 2 != i);
        let [l0, l1, l2] = &self.lines;
        let c = &self.point;
        let fill = |out: &mut [Branch; 4], i: usize, r: &Roots| -> [f64; 2] {
            let a = [r.a[0], if r.n > 1 { r.a[1] } else { r.a[0] }];
            for j in 0..2 {
                out[2 * i + j].ls = r.ls;
                out[2 * i + j].free = r.free;
            }
            a
        };
        match self.how {
            How3::Meet01(o) => {
                let r = sp3(&l2.1, &(c - l2.0), &(o - l2.0), (g - o).norm());
                let t2 = fill(out, 0, &r);
                out[2] = out[0];
                out[3] = out[1];
                for (i, &t) in t2.iter().enumerate() {
                    if skip(i) {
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
            How3::Meet12(o) => {
                let r = sp3(&l0.1, &(g - l0.0), &(o - l0.0), (c - o).norm());
                let t0 = fill(out, 0, &r);
                out[2] = out[0];
                out[3] = out[1];
                for (i, &t) in t0.iter().enumerate() {
                    if skip(i) {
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
            How3::Par01 => {
                let k = l0.1;
                let r = sp4(&k, &l2.1, &(c - l2.0), k.dot(&(g - l2.0)));
                let t2 = fill(out, 0, &r);
                out[2] = out[0];
                out[3] = out[1];
                for (i, &t) in t2.iter().enumerate() {
                    if skip(i) {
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
            How3::Par12 => {
                let k = l1.1;
                let r = sp4(&k, &l0.1, &(g - l0.0), k.dot(&(c - l0.0)));
                let t0 = fill(out, 0, &r);
                out[2] = out[0];
                out[3] = out[1];
                for (i, &t) in t0.iter().enumerate() {
                    if skip(i) {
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

/// The decomposition families.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Three joints placing the tool centre point (a position target).
    Position3,
    /// Six joints, the last three axes meeting (or, mirrored, the first
    /// three): closed form, at most 8 solutions.
    SphericalWrist,
    /// Six joints, the last two axes meeting (or, mirrored, the first two)
    /// and the three before them placing that point in closed form: a 1-D
    /// search over the first angle, at most 16 solutions.
    TwoIntersecting,
    /// No decomposition: damped least squares from many starts.
    General,
}

impl Family {
    /// `position-3r`, `spherical-wrist`, `two-intersecting` or `general`.
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Position3 => "position-3r",
            Family::SphericalWrist => "spherical-wrist",
            Family::TwoIntersecting => "two-intersecting",
            Family::General => "general",
        }
    }

    /// The most solutions a target can have in this family (0: no bound
    /// known here).
    pub fn max_solutions(self) -> usize {
        match self {
            Family::Position3 => 4,
            Family::SphericalWrist => 8,
            Family::TwoIntersecting => 16,
            Family::General => 0,
        }
    }
}

/// A 6-joint chain in product-of-exponentials form, possibly read
/// backwards.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chain {
    pub lines: [Line; 6],
    pub home: Pose,
    /// Read from the tool: chain joint i is model joint 6 - i, with the
    /// opposite sign, and targets are inverted.
    pub mirrored: bool,
}

impl Chain {
    pub fn new(lines: [Line; 6], home: Pose) -> Chain {
        Chain {
            lines,
            home,
            mirrored: false,
        }
    }

    /// The same arm read from the tool: `B_i` is axis `7 - i` seen from
    /// the tool frame at q = 0.
    pub fn mirror(&self) -> Chain {
        let inv = self.home.inverse();
        let mut lines = self.lines;
        for (i, l) in lines.iter_mut().enumerate() {
            let (p, k) = self.lines[5 - i];
            *l = (inv.transform_point(&p), inv.rot * k);
        }
        Chain {
            lines,
            home: inv,
            mirrored: !self.mirrored,
        }
    }

    /// The chain's target for a model's target.
    pub fn target(&self, t: &Pose) -> Pose {
        if self.mirrored { t.inverse() } else { *t }
    }

    /// A chain joint vector as the model's.
    pub fn model_q(&self, q: &[f64; 6]) -> [f64; 6] {
        if self.mirrored {
            let mut m = [0.0; 6];
            for i in 0..6 {
                m[i] = -q[5 - i];
            }
            m
        } else {
            *q
        }
    }

    /// The model joint index of chain joint `i`.
    pub fn model_joint(&self, i: usize) -> usize {
        if self.mirrored { 5 - i } else { i }
    }
}

/// A candidate solution in chain joint order.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Candidate {
    pub q: [f64; 6],
    pub ls: bool,
    pub free: bool,
}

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

/// The largest turn of a branch's angle between two samples before the
/// interval is cut finer, rad.
const MAX_SWING: f64 = 0.03;

/// `a` wrapped into `[-pi, pi]`.
#[inline]
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - (a / t).round() * t
}

/// A sample of the four branches: errors, least-squares flags, angles.
type Samples = ([f64; 4], [bool; 4], [[f64; 3]; 4]);

/// Sub-samples between a sample and the end of its branch.
const EDGE_SAMPLES: usize = 12;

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
    fn errors(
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
    fn finish(&self, rt: &Matrix3<f64>, q0: f64, b: &Branch, ls: bool, tol: f64) -> Candidate {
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
                    let (xa, xb) = (at(i - 1), x);
                    let (ea, eb) = (prev.0[b], cur.0[b]);
                    match (prev.1[b], cur.1[b]) {
                        // No exact answer at either end: the least-squares
                        // stand-in may jump; nothing to find.
                        (true, true) => continue,
                        (false, false) => {
                            // Where the branch's angles swing fast (near a
                            // singularity of the placing joints) the error
                            // may cross zero twice between samples: finer
                            // steps there.
                            let swing = (0..3)
                                .map(|k| wrap(cur.2[b][k] - prev.2[b][k]).abs())
                                .fold(0.0, f64::max);
                            if swing > MAX_SWING {
                                let m = ((swing / MAX_SWING).ceil() as usize).min(128);
                                let (mut px, mut pe) = (xa, ea);
                                let mut sub = [Branch::default(); 4];
                                let mut se = [0.0; 4];
                                for k in 1..=m {
                                    let x = xa + (xb - xa) * k as f64 / m as f64;
                                    let ex = if k == m {
                                        eb
                                    } else {
                                        self.errors(&g, &rt, x, tol, &mut sub, &mut se, Some(b));
                                        se[b]
                                    };
                                    if (pe < 0.0) != (ex < 0.0) {
                                        let root = self.refine(&g, &rt, b, px, x, pe, ex, tol);
                                        self.root_at(&g, &rt, b, root, tol, out, &mut n);
                                    }
                                    (px, pe) = (x, ex);
                                }
                                continue;
                            }
                        }
                        // The branch ends inside: where (by bisection), and
                        // its error there, next to the exact end.
                        (ls_a, _) => {
                            // The error has a square-root end there (two
                            // roots merge), steep and often turning back
                            // just before it: sub-samples crowd towards it.
                            let (xe, ee) = self.edge(&g, &rt, b, xa, xb, ls_a, tol);
                            let (xs, es) = if ls_a { (xb, eb) } else { (xa, ea) };
                            if ee.abs() < 1e-6 {
                                self.root_at(&g, &rt, b, xe, tol, out, &mut n);
                            }
                            let (mut px, mut pe) = (xe, ee);
                            let mut sub = [Branch::default(); 4];
                            let mut se = [0.0; 4];
                            for k in 1..=EDGE_SAMPLES {
                                let f = k as f64 / EDGE_SAMPLES as f64;
                                let x = xe + (xs - xe) * f * f;
                                let ex = if k == EDGE_SAMPLES {
                                    es
                                } else {
                                    self.errors(&g, &rt, x, tol, &mut sub, &mut se, Some(b));
                                    se[b]
                                };
                                if (pe < 0.0) != (ex < 0.0) {
                                    let root = self.refine(&g, &rt, b, px, x, pe, ex, tol);
                                    self.root_at(&g, &rt, b, root, tol, out, &mut n);
                                }
                                (px, pe) = (x, ex);
                            }
                            continue;
                        }
                    }
                    if (ea < 0.0) == (eb < 0.0) && eb != 0.0 || n >= out.len() {
                        continue;
                    }
                    let root = self.refine(&g, &rt, b, xa, xb, ea, eb, tol);
                    self.root_at(&g, &rt, b, root, tol, out, &mut n);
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

    /// Two roots, or a double one, between three samples whose errors keep
    /// one sign but dip towards zero in the middle: where the parabola
    /// through them turns, the error is evaluated; a sign change there
    /// brackets a root on each side, a near-zero value is a double root.
    #[allow(clippy::too_many_arguments)]
    fn dips(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        x: [f64; 3],
        s: [&Samples; 3],
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        for b in 0..4 {
            if (0..b).any(|o| (0..3).all(|k| s[k].0[o] == s[k].0[b])) {
                continue;
            }
            let y = [s[0].0[b], s[1].0[b], s[2].0[b]];
            if s.iter().any(|v| v.1[b])
                || (y[0] < 0.0) != (y[1] < 0.0)
                || (y[1] < 0.0) != (y[2] < 0.0)
                || y[1].abs() >= y[0].abs()
                || y[1].abs() >= y[2].abs()
            {
                continue;
            }
            let curv = y[0] - 2.0 * y[1] + y[2];
            if curv == 0.0 {
                continue;
            }
            let h = x[1] - x[0];
            let yv = y[1] - (y[0] - y[2]) * (y[0] - y[2]) / (8.0 * curv);
            // Only a dip that the parabola takes to zero or near it.
            if (yv < 0.0) == (y[1] < 0.0) && yv.abs() > 0.25 * y[1].abs() {
                continue;
            }
            let xv = (x[1] + h * (y[0] - y[2]) / (2.0 * curv)).clamp(x[0], x[2]);
            let mut br = [Branch::default(); 4];
            let mut e = [0.0; 4];
            self.errors(g, rt, xv, tol, &mut br, &mut e, Some(b));
            if br[b].ls {
                continue;
            }
            let ev = e[b];
            if (ev < 0.0) != (y[1] < 0.0) {
                let r1 = self.refine(g, rt, b, x[0], xv, y[0], ev, tol);
                self.root_at(g, rt, b, r1, tol, out, n);
                let r2 = self.refine(g, rt, b, xv, x[2], ev, y[2], tol);
                self.root_at(g, rt, b, r2, tol, out, n);
            } else if ev.abs() < 1e-9 {
                self.root_at(g, rt, b, xv, tol, out, n);
            }
        }
    }

    /// The solution on branch `b` at `x`, into `out[*n]` unless the branch
    /// has no exact answer there or `out` is full.
    #[allow(clippy::too_many_arguments)]
    fn root_at(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        x: f64,
        tol: f64,
        out: &mut [Candidate; 16],
        n: &mut usize,
    ) {
        if *n >= out.len() {
            return;
        }
        let mut rb = [Branch::default(); 4];
        let mut re = [0.0; 4];
        self.errors(g, rt, x, tol, &mut rb, &mut re, Some(b));
        if !rb[b].ls {
            out[*n] = self.finish(rt, x, &rb[b], false, tol);
            *n += 1;
        }
    }

    /// Where branch `b` stops having an exact answer between `a` and `c`
    /// (`a` is the least-squares end when `ls_a`), by bisection: the last
    /// exact point found and the branch's error there.
    #[allow(clippy::too_many_arguments)]
    fn edge(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        a: f64,
        c: f64,
        ls_a: bool,
        tol: f64,
    ) -> (f64, f64) {
        let (mut ls_end, mut exact_end) = if ls_a { (a, c) } else { (c, a) };
        let mut br = [Branch::default(); 4];
        let mut e = [0.0; 4];
        self.errors(g, rt, exact_end, tol, &mut br, &mut e, Some(b));
        let mut ee = e[b];
        for _ in 0..16 {
            let m = 0.5 * (ls_end + exact_end);
            if m == ls_end || m == exact_end {
                break;
            }
            self.errors(g, rt, m, tol, &mut br, &mut e, Some(b));
            if br[b].ls {
                ls_end = m;
            } else {
                (exact_end, ee) = (m, e[b]);
            }
        }
        (exact_end, ee)
    }

    /// The root of branch `b`'s error between `a` (error `fa`) and `c`
    /// (error `fc`), of opposite signs: regula falsi (Illinois) with
    /// bisection when it stalls, to the last bits.
    #[allow(clippy::too_many_arguments)]
    fn refine(
        &self,
        g: &Vector3<f64>,
        rt: &Matrix3<f64>,
        b: usize,
        mut a: f64,
        mut c: f64,
        mut fa: f64,
        mut fc: f64,
        tol: f64,
    ) -> f64 {
        if fc == 0.0 {
            return c;
        }
        let mut br = [Branch::default(); 4];
        let mut e = [0.0; 4];
        let mut side = 0i8;
        for _ in 0..40 {
            let x = if (fc - fa).abs() > 0.0 {
                (a * fc - c * fa) / (fc - fa)
            } else {
                0.5 * (a + c)
            };
            let x = if x > a.min(c) && x < a.max(c) {
                x
            } else {
                0.5 * (a + c)
            };
            self.errors(g, rt, x, tol, &mut br, &mut e, Some(b));
            let fx = e[b];
            if fx == 0.0 || (c - a).abs() < 1e-11 {
                return x;
            }
            if (fx < 0.0) == (fc < 0.0) {
                c = x;
                fc = fx;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = x;
                fa = fx;
                if side == 1 {
                    fc *= 0.5;
                }
                side = 1;
            }
            if fx.abs() < 1e-14 {
                return x;
            }
        }
        if fa.abs() < fc.abs() { a } else { c }
    }
}
