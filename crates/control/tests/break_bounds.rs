//! Try to break the proven bounds: for every joint and every bounded
//! quantity, climb from seeded random starts toward the quantity's maximum
//! (a pattern search over the joint angles, the joint velocities and both
//! payload ends) with the rigid-body dynamics of `mrr-dynamics`, which the
//! bound search does not use. No climb may pass its bound, and the best
//! climb shows how tight the bound is.
//!
//! Assemblies: the 14 non-singular thesis port assemblies, `puma`, `puma6`
//! and both ESI configurations.

use mrr_control::{Config, JointBounds, MotionBounds, joint_bounds};
use mrr_dynamics::{Payload, Rigid};
use mrr_kinematics::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Clone, Copy, Debug)]
enum Quantity {
    InertiaMax,
    InertiaMin,
    Gravity,
    Coupling,
}

const QUANTITIES: [Quantity; 4] = [
    Quantity::InertiaMax,
    Quantity::InertiaMin,
    Quantity::Gravity,
    Quantity::Coupling,
];

/// The quantity at angles `x[..n]` and velocities `x[n..]`, to be maximised
/// (the smallest inertia as its negative). The coupling takes the
/// accelerations that maximise its linear part: `sign(M_ij) a_j`.
fn value(rigid: &mut Rigid, i: usize, quantity: Quantity, x: &[f64], accel: &[f64]) -> f64 {
    let n = rigid.dof();
    let q = &x[..n];
    match quantity {
        Quantity::InertiaMax => rigid.mass_matrix(q)[(i, i)],
        Quantity::InertiaMin => -rigid.mass_matrix(q)[(i, i)],
        Quantity::Gravity => {
            let mut g = vec![0.0; n];
            rigid.gravity_torques(q, &mut g);
            g[i].abs()
        }
        Quantity::Coupling => {
            let mut c = vec![0.0; n];
            rigid.coriolis(q, &x[n..], &mut c);
            let m = rigid.mass_matrix(q);
            let inertial: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| m[(i, j)].abs() * accel[j])
                .sum();
            inertial + c[i].abs()
        }
    }
}

/// Pattern search from `x` inside `[lo, hi]`: try a step up and down on each
/// coordinate, keep what climbs, halve the steps when nothing does.
fn climb(f: &mut dyn FnMut(&[f64]) -> f64, x: &mut [f64], lo: &[f64], hi: &[f64]) -> f64 {
    let mut best = f(x);
    let mut step: Vec<f64> = lo.iter().zip(hi).map(|(a, b)| 0.25 * (b - a)).collect();
    for _ in 0..40 {
        let mut moved = false;
        for k in 0..x.len() {
            if step[k] <= 0.0 {
                continue;
            }
            for dir in [1.0, -1.0] {
                let old = x[k];
                x[k] = (old + dir * step[k]).clamp(lo[k], hi[k]);
                let v = f(x);
                if v > best {
                    best = v;
                    moved = true;
                    break;
                }
                x[k] = old;
            }
        }
        if !moved {
            step.iter_mut().for_each(|s| *s *= 0.5);
            if step.iter().all(|&s| s < 1e-6) {
                break;
            }
        }
    }
    best
}

/// The bound a quantity must stay within (the smallest inertia negated).
fn bound_of(b: &JointBounds, quantity: Quantity) -> f64 {
    match quantity {
        Quantity::InertiaMax => b.inertia[1],
        Quantity::InertiaMin => -b.inertia[0],
        Quantity::Gravity => b.gravity,
        Quantity::Coupling => b.coupling,
    }
}

/// Climb every quantity of every joint; panic on a violation. Returns the
/// lowest ratio of the best climb to its bound.
fn try_to_break(model: &Model, cfg: &Config, bounds: &[JointBounds], starts: usize) -> f64 {
    let n = model.dof();
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let velocity: Vec<f64> = cfg.motion.iter().map(|m| m.velocity).collect();
    let accel: Vec<f64> = cfg.motion.iter().map(|m| m.acceleration).collect();
    let lo: Vec<f64> = limits
        .iter()
        .map(|l| l.0)
        .chain(velocity.iter().map(|v| -v))
        .collect();
    let hi: Vec<f64> = limits
        .iter()
        .map(|l| l.1)
        .chain(velocity.iter().copied())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // The best climb per joint and quantity, over both payloads.
    let mut best_of = vec![[f64::NEG_INFINITY; 4]; n];
    for payload in [0.0, cfg.payload_max] {
        let load = (payload > 0.0).then(|| Payload::point(payload));
        let mut rigid = Rigid::new(model, load.as_ref());
        for (i, b) in bounds.iter().enumerate() {
            for (qi, quantity) in QUANTITIES.into_iter().enumerate() {
                let bound = bound_of(b, quantity);
                let mut best = f64::NEG_INFINITY;
                for _ in 0..starts {
                    let mut x: Vec<f64> = lo
                        .iter()
                        .zip(&hi)
                        .map(|(&a, &h)| if h > a { rng.random_range(a..=h) } else { a })
                        .collect();
                    let mut f = |x: &[f64]| value(&mut rigid, i, quantity, x, &accel);
                    let v = climb(&mut f, &mut x, &lo, &hi);
                    assert!(
                        v <= bound + 1e-9 * (1.0 + bound.abs()),
                        "{} {} {quantity:?} payload {payload}: {v} passes the bound {bound} at {x:?}",
                        model.id,
                        b.joint
                    );
                    best = best.max(v);
                }
                best_of[i][qi] = best_of[i][qi].max(best);
            }
        }
    }
    let mut worst_ratio = f64::INFINITY;
    for (b, best) in bounds.iter().zip(&best_of) {
        for (qi, quantity) in QUANTITIES.into_iter().enumerate() {
            let bound = bound_of(b, quantity);
            if bound.abs() > 1e-6 {
                let ratio = if bound > 0.0 {
                    best[qi] / bound
                } else {
                    bound / best[qi]
                };
                worst_ratio = worst_ratio.min(ratio);
            }
        }
    }
    worst_ratio
}

fn config(model: &Model) -> Config {
    Config::for_sinusoid(model.dof(), 90f64.to_radians(), 10.0)
}

#[test]
fn no_climb_passes_a_bound_on_the_thesis_assemblies() {
    let cat = mrr_catalog::embedded().unwrap();
    let e = mrr_assembly::Enumeration::new(&cat, "thesis").unwrap();
    let ids = mrr_screening::regular_ids(&e).unwrap();
    assert_eq!(ids.len(), 14, "{ids:?}");
    for id in &ids {
        let model = Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        let cfg = config(&model);
        let b = joint_bounds(&model, &cat, &cfg).unwrap();
        try_to_break(&model, &cfg, &b, 4);
    }
}

#[test]
fn no_climb_passes_a_bound_on_puma_puma6_and_the_esi_arms() {
    let cat = mrr_catalog::embedded().unwrap();
    for id in ["puma", "esi-config1", "esi-config2"] {
        let model = Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        let cfg = config(&model);
        let b = joint_bounds(&model, &cat, &cfg).unwrap();
        let ratio = try_to_break(&model, &cfg, &b, 6);
        // The 3- and 4-joint arms' bounds are within a few tens of percent
        // of what a climb reaches.
        assert!(
            ratio > 0.5,
            "{id}: the best climb reaches only {ratio} of a bound"
        );
    }
}

/// `puma6`'s terms depend on five or six angles, where a loose enclosure
/// or a missed corner would hide best: many more starts, and every bound
/// within 2x of what the climbs reach.
#[test]
fn no_climb_passes_a_bound_on_puma6() {
    let cat = mrr_catalog::embedded().unwrap();
    let model = Model::new(&mrr_assembly::resolve(&cat, "puma6").unwrap()).unwrap();
    let cfg = config(&model);
    let b = joint_bounds(&model, &cat, &cfg).unwrap();
    let ratio = try_to_break(&model, &cfg, &b, 32);
    assert!(
        ratio > 0.5,
        "puma6: the best climb reaches only {ratio} of a bound"
    );
}

/// A search that is stopped at once still proves a bound, just a looser one:
/// the budget trades tightness, never soundness.
#[test]
fn a_small_budget_gives_looser_bounds_that_still_hold() {
    let cat = mrr_catalog::embedded().unwrap();
    let model = Model::new(&mrr_assembly::resolve(&cat, "esi-config1").unwrap()).unwrap();
    let full = config(&model);
    let small = Config {
        work: 1,
        ..full.clone()
    };
    let (bf, bs) = (
        joint_bounds(&model, &cat, &full).unwrap(),
        joint_bounds(&model, &cat, &small).unwrap(),
    );
    for (f, s) in bf.iter().zip(&bs) {
        assert!(s.coupling >= f.coupling && s.gravity >= f.gravity - 1e-9);
        assert!(s.inertia[1] >= f.inertia[1] && s.inertia[0] <= f.inertia[0]);
    }
    try_to_break(&model, &small, &bs, 3);
    // Still, the motion bounds are what the coupling is proven for: a
    // faster motion raises it.
    let faster = Config {
        motion: vec![MotionBounds::sinusoid(90f64.to_radians(), 5.0); model.dof()],
        ..full
    };
    let bq = joint_bounds(&model, &cat, &faster).unwrap();
    assert!(bq[1].coupling > bf[1].coupling);
}
