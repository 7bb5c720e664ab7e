//! Proven extremes of the rigid-body terms a joint's controller is bounded
//! by: the diagonal inertia `M_ii` (eq. 4.8), the gravity torque `g_i` and
//! the coupling torque `sum_{j != i} M_ij qdd_j + c_i(q, qd)` (eq. 4.11),
//! over the whole joint box, the whole velocity and acceleration box and
//! every payload from 0 to its maximum.
//!
//! # Why it is a proof
//!
//! 1. **Every term is a trigonometric polynomial of degree at most 2 in each
//!    joint angle.** A body's position and axis are products of the joint
//!    rotations `Rz(q_k)`, each appearing once, so they are affine in each
//!    `(cos q_k, sin q_k)`. `M_ab = sum_l m_l (z_a x r_la) . (z_b x r_lb) +
//!    z_a . I_l z_b` multiplies two such factors (`I_l = R I R^T` is one
//!    too), so it has degree at most 2 in each angle; its derivatives, and
//!    with them the Christoffel symbols `Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j
//!    - dM_jk/dq_i) / 2` that make `c_i = sum_jk Gamma_ijk qd_j qd_k`, keep
//!    that degree; so does `g_i = z_i . (sum_l m_l r_li) x gamma`.
//! 2. **So five samples per angle give the term exactly.** A degree-2
//!    trigonometric polynomial is fixed by its values at `2 pi j / 5`,
//!    `j = 0..5` (a 5-point real DFT), and a tensor product of such grids
//!    fixes a term in `d` angles from `5^d` values. A term never depends on
//!    the angle of a joint `k <= min(a, b)` (`M_ab`) or `k = 0` (everything
//!    but gravity): every body it involves turns rigidly with it; those
//!    angles are left out. The tests check the representation against the
//!    rigid-body dynamics of `mrr-dynamics` at random points.
//! 3. **Over a box, a second-order Taylor model encloses the term.** The
//!    coefficients are contracted one angle at a time, each basis function
//!    written about the box's centre as `a + b h + q h^2 + e` with `|e|`
//!    bounded from the Taylor remainders of cos and sin (`local_basis`).
//!    The value, gradient and every second-order coefficient at the centre
//!    are carried exactly; the third-order products and the `e`s go into a
//!    remainder bounded in absolute value; the quadratic model's range is
//!    bounded per angle (a parabola) plus its mixed terms. The error is
//!    cubic in the box width, and no interval wraps. The result is
//!    intersected with Taylor's theorem with a global second-derivative
//!    bound, `|T(c + h) - T(c) - grad T(c) . h| <= 1/2 sum_km S_km |h_k|
//!    |h_m|`, `S_km = sum |coefficient| f_k f_m`, `f` the frequencies.
//!    An angle a term does not depend on (every coefficient with a nonzero
//!    frequency in it is round-off) is left out, those coefficients counted
//!    in the round-off allowance (a basis product is at most 1).
//! 4. **Over the velocity box**, with `qd_j = s_j u_j v_j`, `s_j = +-1`,
//!    `u_j in [0, 1]`, `qd^T H qd` is at most the sum of the positive parts
//!    of its coefficients `H_jj v_j^2` and `2 s_j s_k H_jk v_j v_k`; the
//!    largest such sum over the sign patterns `s` bounds the maximum, for
//!    `H` entries anywhere in their enclosures, and its mirror the minimum.
//!    The acceleration part is linear, so its maximum is `sum_{j != i}
//!    |M_ij| a_j`.
//! 5. **The payload** is a point mass at the tool centre point. Every term
//!    is affine in its mass, and the coupling for fixed `q` is a maximum of
//!    convex functions of it, so the extremes over the payload range are at
//!    its two ends. One search covers both: its boxes carry their end.
//!
//! A branch and bound keeps the boxes of both payload ends in a max-heap by
//! their upper bound and splits the highest along the angle with the
//! largest share of its enclosure's width (the terms' first- and
//! second-order parts, weighted as they enter the bound), until that bound
//! is within a quarter of the tolerance of the largest value found at a
//! box's centre, or the box budget (the work per end) is spent; a box
//! below the value found is dropped, so an end that does not hold the
//! maximum costs little. Either way the result is the highest upper bound
//! left, so the budget trades tightness, never soundness.
//! Round-off is covered by widening every enclosure by 1e-10 of the term's
//! coefficient sum plus 1e-12 (the sampled values carry relative errors of
//! about 1e-15 and the transform sums at most 5^6 of them; a term that is
//! zero, the gravity torque about a vertical axis, is round-off in any
//! library); the Taylor model's enclosure by ten times that, plus 1e-10 of
//! its own sums.

mod chain;
mod form;
mod search;
mod taylor;
#[cfg(test)]
mod tests;
mod trig;

pub(crate) use chain::Chain;
pub(crate) use search::{Extreme, Quantity, Search};

/// The most angles a term may depend on: `5^MAX_ANGLES` samples.
pub(crate) const MAX_ANGLES: usize = 6;

/// Index of `h_m h_p`, `m <= p`, among the quadratic terms.
pub(super) fn tri(m: usize, p: usize) -> usize {
    p * (p + 1) / 2 + m
}
