//! MoveIt Setup Assistant's disabled-collision pairs from the collision
//! model, for the SRDF.

use super::Collider;
use mrr_kinematics::Model;

/// Why a pair of parts need not be checked for collision, as MoveIt Setup
/// Assistant decides it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PairReason {
    /// Joined directly, or through parts without geometry.
    Adjacent,
    /// In collision at the home pose (q = 0, within the limits).
    Default,
    /// In collision at none of the samples.
    Never,
}

/// The pairs of parts whose collision checks a planner may skip.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CollisionMatrix {
    /// Pairs of parts (indices into `Model::parts`, the lower first) with
    /// their reasons, in part order.
    pub pairs: Vec<(usize, usize, PairReason)>,
    /// Pairs of parts with geometry in all.
    pub total: usize,
    /// Joint-space samples drawn.
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// How far every shape was padded, m.
    pub padding: f64,
}

/// Which parts with geometry are joined directly or through parts without
/// geometry (MoveIt's connection graph does the same), by part index.
fn adjacency(model: &Model) -> Vec<Vec<bool>> {
    let n = model.parts.len();
    let has = |k: usize| model.parts[k].geometry.is_some();
    // Neighbours in the part tree.
    let mut nb = vec![Vec::new(); n];
    for (k, p) in model.parts.iter().enumerate() {
        if let Some(q) = p.parent {
            nb[k].push(q);
            nb[q].push(k);
        }
    }
    let mut adjacent = vec![vec![false; n]; n];
    for a in (0..n).filter(|&a| has(a)) {
        let (mut stack, mut seen) = (nb[a].clone(), vec![false; n]);
        seen[a] = true;
        while let Some(k) = stack.pop() {
            if std::mem::replace(&mut seen[k], true) {
                continue;
            }
            if has(k) {
                adjacent[a][k] = true;
            } else {
                stack.extend(nb[k].iter().copied());
            }
        }
    }
    adjacent
}

/// MoveIt Setup Assistant's disabled-collision pairs, from our collision
/// model: every pair of parts with geometry is **adjacent** when joined
/// directly or through parts without geometry, **default** when it meets
/// at the home pose, **never** when it meets at none of `samples` uniform
/// joint-space samples (ChaCha8 from `seed`); every other pair stays
/// checked. Shapes are padded by `padding` (m) on every side, so a pair
/// called "never" kept at least twice that apart in every sample, and
/// parts that touch by design (mated faces on one body) are "default".
pub fn collision_matrix(model: &Model, samples: usize, seed: u64, padding: f64) -> CollisionMatrix {
    use rand::{RngExt, SeedableRng};
    let n = model.parts.len();
    let has = |k: usize| model.parts[k].geometry.is_some();
    let adjacent = adjacency(model);
    let mut c = Collider::with_pairs(model, -padding, &|a, b| !adjacent[a][b]);
    let tested: Vec<(usize, usize)> = c.pairs().collect();
    let mut pairs: Vec<(usize, usize, PairReason)> = Vec::new();
    for a in (0..n).filter(|&a| has(a)) {
        for b in (a + 1..n).filter(|&b| has(b) && adjacent[a][b]) {
            pairs.push((a, b, PairReason::Adjacent));
        }
    }
    let home: Vec<f64> = model
        .joints
        .iter()
        .map(|j| 0.0_f64.clamp(j.lower, j.upper))
        .collect();
    let mut hit = vec![false; tested.len()];
    c.meeting_pairs(model, &home, &vec![true; tested.len()], &mut hit);
    // Candidates for "never": the pairs apart at home, until one meets.
    let mut never: Vec<bool> = hit.iter().map(|h| !h).collect();
    for (k, &(a, b)) in tested.iter().enumerate() {
        if hit[k] {
            pairs.push((a, b, PairReason::Default));
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut q = vec![0.0; model.dof()];
    let mut met = vec![false; tested.len()];
    for _ in 0..samples {
        for (x, j) in q.iter_mut().zip(&model.joints) {
            *x = if j.upper > j.lower {
                rng.random_range(j.lower..=j.upper)
            } else {
                j.lower
            };
        }
        c.meeting_pairs(model, &q, &never, &mut met);
        for (nv, m) in never.iter_mut().zip(&met) {
            *nv &= !m;
        }
    }
    for (k, &(a, b)) in tested.iter().enumerate() {
        if never[k] {
            pairs.push((a, b, PairReason::Never));
        }
    }
    pairs.sort_by_key(|&(a, b, _)| (a, b));
    let total = (0..n).filter(|&k| has(k)).count();
    CollisionMatrix {
        pairs,
        total: total * total.saturating_sub(1) / 2,
        samples,
        seed,
        padding,
    }
}
