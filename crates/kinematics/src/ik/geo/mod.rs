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

mod chain;
mod place3;
mod roots;
mod spherical;
mod two_meet;

pub(crate) use chain::{Candidate, Chain};
pub(crate) use place3::{Branch, Place3};
pub(crate) use spherical::Spherical;
pub(crate) use two_meet::TwoMeet;

use super::sp::rot;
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
