//! The branch and bound over the joint box and the payload ends.

#[cfg(doc)]
use super::MAX_ANGLES;
use super::chain::Chain;
use super::form::{form_bound, form_found};
use super::taylor::Workspace;
use super::tri;
use super::trig::TrigPoly;
use std::collections::BinaryHeap;

/// A proven bound on the maximum of a quantity, and the largest value of it
/// found at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Extreme {
    pub bound: f64,
    pub found: f64,
}

/// The quantity of one joint a search bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Quantity {
    /// `max M_ii`.
    InertiaMax,
    /// `max -M_ii`, so `min M_ii = -bound`.
    InertiaMin,
    /// `max |g_i|`.
    Gravity,
    /// `max |sum_{j != i} M_ij qdd_j + c_i|` over the motion box.
    Coupling,
}

/// What a search needs besides the chain.
pub(crate) struct Search<'a> {
    pub limits: &'a [(f64, f64)],
    pub payload_max: f64,
    pub velocity: &'a [f64],
    pub acceleration: &'a [f64],
    pub tolerance: f64,
    pub work: usize,
}

struct Node {
    upper: f64,
    /// The payload end.
    end: usize,
    split: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.upper.total_cmp(&o.upper).is_eq()
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

impl Chain {
    /// The joints whose angle `quantity` of joint `i` depends on.
    pub(super) fn angles(&self, i: usize, quantity: Quantity) -> Vec<usize> {
        (0..self.n)
            .filter(|&k| match quantity {
                Quantity::InertiaMax | Quantity::InertiaMin => k > i,
                Quantity::Gravity => true,
                Quantity::Coupling => k > 0,
            })
            .collect()
    }

    /// Each term of `quantity` as a trigonometric polynomial in `angles`.
    pub(super) fn polys(
        &self,
        i: usize,
        quantity: Quantity,
        angles: &[usize],
        payload: f64,
    ) -> Vec<TrigPoly> {
        let d = angles.len();
        let size = 5usize.pow(d as u32);
        let mut q = vec![0.0; self.n];
        let mut out = Vec::new();
        let mut samples: Vec<Vec<f64>> = Vec::new();
        for idx in 0..size {
            let mut r = idx;
            for &k in angles {
                q[k] = std::f64::consts::TAU * (r % 5) as f64 / 5.0;
                r /= 5;
            }
            self.frames(&q, payload).terms(i, quantity, &mut out);
            if samples.is_empty() {
                samples = vec![Vec::with_capacity(size); out.len()];
            }
            for (s, &v) in samples.iter_mut().zip(&out) {
                s.push(v);
            }
        }
        samples
            .into_iter()
            .map(|s| TrigPoly::from_samples(d, s))
            .collect()
    }

    /// Branch and bound for `quantity` of joint `i` (a term may depend on at
    /// most [`MAX_ANGLES`] angles).
    pub fn extreme(&self, i: usize, quantity: Quantity, s: &Search) -> Extreme {
        let ends: &[f64] = if s.payload_max > 0.0 {
            &[0.0, s.payload_max]
        } else {
            &[0.0]
        };
        self.search(i, quantity, s, ends)
    }

    /// One branch and bound over the boxes of every payload end: a box of
    /// an end whose bound falls below what another end reaches is never
    /// split, so the budget goes where the maximum is.
    fn search(&self, i: usize, quantity: Quantity, s: &Search, ends: &[f64]) -> Extreme {
        let angles = self.angles(i, quantity);
        let d = angles.len();
        let ends: Vec<Vec<TrigPoly>> = ends
            .iter()
            .map(|&payload| self.polys(i, quantity, &angles, payload))
            .collect();
        // The work budget, per payload end: a box costs a pass over every
        // coefficient.
        let per_box: usize = ends
            .iter()
            .map(|polys| polys.iter().map(TrigPoly::len).sum::<usize>())
            .max()
            .unwrap_or(1);
        let boxes = ends.len() * (s.work / per_box.max(1)).max(16);
        let mut box_bound = BoxBound::new(self.n, i, quantity, s, ends, d);
        let lo0: Vec<f64> = angles.iter().map(|&k| s.limits[k].0).collect();
        let hi0: Vec<f64> = angles.iter().map(|&k| s.limits[k].1).collect();
        let mut heap = BinaryHeap::new();
        let mut found = f64::NEG_INFINITY;
        let mut evaluations = 0;
        for end in 0..box_bound.ends.len() {
            let (upper, value, split) = box_bound.evaluate(end, &lo0, &hi0);
            evaluations += 1;
            found = found.max(value);
            heap.push(Node {
                upper,
                end,
                split,
                lo: lo0.clone(),
                hi: hi0.clone(),
            });
        }
        // A quantity that is zero (gravity about a vertical axis) is bounded
        // to this absolute tolerance.
        let atol = 1e-9;
        // The search refines to a quarter of the tolerance while the budget
        // lasts: a box is cheap where a term has few angles, and the bound
        // lands well inside the tolerance instead of at its edge.
        let gap = 0.25 * s.tolerance;
        while let Some(top) = heap.peek() {
            if top.upper - found <= gap * found.abs() + atol || evaluations + 2 > boxes {
                break;
            }
            let Some(node) = heap.pop() else { break };
            let k = node.split;
            if d == 0 || node.hi[k] <= node.lo[k] {
                heap.push(node);
                break;
            }
            let mid = 0.5 * (node.lo[k] + node.hi[k]);
            for (a, b) in [(node.lo[k], mid), (mid, node.hi[k])] {
                let (mut lo, mut hi) = (node.lo.clone(), node.hi.clone());
                (lo[k], hi[k]) = (a, b);
                let (upper, value, split) = box_bound.evaluate(node.end, &lo, &hi);
                evaluations += 1;
                found = found.max(value);
                if upper > found {
                    heap.push(Node {
                        upper,
                        end: node.end,
                        split,
                        lo,
                        hi,
                    });
                }
            }
        }
        let bound = heap.peek().map_or(found, |t| t.upper.max(found));
        Extreme { bound, found }
    }
}

/// The bound of quantity `quantity` of joint `i` over one box: every
/// term's enclosure, combined as the quantity combines the terms, with the
/// scratch kept from box to box.
struct BoxBound<'a> {
    n: usize,
    i: usize,
    quantity: Quantity,
    s: &'a Search<'a>,
    /// Each payload end's terms.
    ends: Vec<Vec<TrigPoly>>,
    /// Each term's weight in the bound: 1, or the acceleration and
    /// velocity bounds it is multiplied by in the coupling.
    weights: Vec<f64>,
    ws: Workspace,
    lo_t: Vec<f64>,
    hi_t: Vec<f64>,
    mid_t: Vec<f64>,
    full: Vec<f64>,
    qd: Vec<f64>,
    c: Vec<f64>,
    r: Vec<f64>,
    share: Vec<f64>,
}

impl<'a> BoxBound<'a> {
    fn new(
        n: usize,
        i: usize,
        quantity: Quantity,
        s: &'a Search<'a>,
        ends: Vec<Vec<TrigPoly>>,
        d: usize,
    ) -> BoxBound<'a> {
        let terms = ends[0].len();
        let weights: Vec<f64> = match quantity {
            Quantity::Coupling => (0..n)
                .map(|j| if j == i { 0.0 } else { s.acceleration[j] })
                .chain((0..n).flat_map(|k| {
                    (0..=k).map(move |j| {
                        let twice = if j == k { 1.0 } else { 2.0 };
                        twice * s.velocity[j] * s.velocity[k]
                    })
                }))
                .collect(),
            _ => vec![1.0],
        };
        BoxBound {
            n,
            i,
            quantity,
            s,
            ends,
            weights,
            ws: Workspace::new(),
            lo_t: vec![0.0; terms],
            hi_t: vec![0.0; terms],
            mid_t: vec![0.0; terms],
            full: vec![0.0; n * n],
            qd: vec![0.0; n],
            c: vec![0.0; d],
            r: vec![0.0; d],
            share: vec![0.0; d],
        }
    }

    /// The upper bound and the centre's value over the box `[lo, hi]` of
    /// payload end `end`, and the angle to split it along: the one with
    /// the largest share of the width.
    #[inline]
    fn evaluate(&mut self, end: usize, lo: &[f64], hi: &[f64]) -> (f64, f64, usize) {
        let BoxBound {
            ends,
            weights,
            ws,
            lo_t,
            hi_t,
            mid_t,
            c,
            r,
            share,
            ..
        } = self;
        let d = c.len();
        for k in 0..d {
            c[k] = 0.5 * (lo[k] + hi[k]);
            r[k] = 0.5 * (hi[k] - lo[k]);
        }
        share.iter_mut().for_each(|x| *x = 0.0);
        for (t, p) in ends[end].iter().enumerate() {
            let e = p.enclose(c, r, ws, weights[t], share);
            (lo_t[t], hi_t[t], mid_t[t]) = (e.lo, e.hi, e.mid);
        }
        let split = (0..d)
            .filter(|&k| r[k] > 0.0)
            .max_by(|&a, &b| share[a].total_cmp(&share[b]))
            .unwrap_or(0);
        let (upper, found) = self.combine();
        (upper, found, split)
    }

    /// The quantity's upper bound and its value at the centre, from the
    /// terms' enclosures.
    #[inline]
    fn combine(&mut self) -> (f64, f64) {
        let (n, i, s) = (self.n, self.i, self.s);
        let (lo_t, hi_t, mid_t) = (&self.lo_t, &self.hi_t, &self.mid_t);
        match self.quantity {
            Quantity::InertiaMax => (hi_t[0], mid_t[0]),
            Quantity::InertiaMin => (-lo_t[0], -mid_t[0]),
            Quantity::Gravity => (lo_t[0].abs().max(hi_t[0].abs()), mid_t[0].abs()),
            Quantity::Coupling => {
                let (mut upper, mut found) = (0.0, 0.0);
                for j in (0..n).filter(|&j| j != i) {
                    upper += lo_t[j].abs().max(hi_t[j].abs()) * s.acceleration[j];
                    found += mid_t[j].abs() * s.acceleration[j];
                }
                upper = upper * (1.0 + 1e-12) + form_bound(&lo_t[n..], &hi_t[n..], s.velocity);
                for k in 0..n {
                    for j in 0..=k {
                        self.full[j * n + k] = mid_t[n + tri(j, k)];
                        self.full[k * n + j] = mid_t[n + tri(j, k)];
                    }
                }
                (
                    upper,
                    found + form_found(&self.full, s.velocity, &mut self.qd),
                )
            }
        }
    }
}
