//! The representation against the rigid-body dynamics of `mrr-dynamics`,
//! and the enclosures and the velocity form's bound at points inside
//! their boxes.

use super::chain::Chain;
use super::form::{form_bound, form_found};
use super::search::Quantity;
use super::taylor::{Enclosure, Workspace};
use super::tri;
use mrr_dynamics::{Payload, Rigid};
use mrr_kinematics::Model;
use nalgebra::Vector3;

/// The trigonometric representation reproduces the rigid-body dynamics
/// of `mrr-dynamics` (an independent RNEA and CRBA) at random points:
/// the degree argument and the Christoffel symbols both hold.
#[test]
fn terms_match_the_rigid_body_dynamics_at_random_points() {
    let cat = mrr_catalog::embedded().unwrap();
    for id in ["puma", "esi-config1"] {
        let model = Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        let n = model.dof();
        let chain = Chain::new(&model, Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
        let payload = 7.0;
        let mut rigid = Rigid::new(&model, Some(&Payload::point(payload)));
        for i in 0..n {
            let polys = |q| {
                let a = chain.angles(i, q);
                (chain.polys(i, q, &a, payload), a)
            };
            let (mi, ai) = polys(Quantity::InertiaMax);
            let (gi, ag) = polys(Quantity::Gravity);
            let (ci, ac) = polys(Quantity::Coupling);
            let mut state = 12345u64 + i as u64;
            let mut rand = || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
            };
            for _ in 0..5 {
                let q: Vec<f64> = (0..n).map(|_| rand()).collect();
                let qd: Vec<f64> = (0..n).map(|_| rand()).collect();
                let at = |a: &[usize]| a.iter().map(|&k| q[k]).collect::<Vec<f64>>();
                let mut grad = vec![0.0; n];
                let m = rigid.mass_matrix(&q).clone();
                let mut g = vec![0.0; n];
                rigid.gravity_torques(&q, &mut g);
                let mut c = vec![0.0; n];
                rigid.coriolis(&q, &qd, &mut c);
                let mii = mi[0].eval(&at(&ai), &mut grad);
                assert!(
                    (mii - m[(i, i)]).abs() < 1e-9 * (1.0 + m[(i, i)].abs()),
                    "{id} M{i}{i}"
                );
                let gv = gi[0].eval(&at(&ag), &mut grad);
                assert!(
                    (gv.abs() - g[i].abs()).abs() < 1e-9 * (1.0 + g[i].abs()),
                    "{id} g{i}"
                );
                let xc = at(&ac);
                for j in (0..n).filter(|&j| j != i) {
                    let mij = ci[j].eval(&xc, &mut grad);
                    assert!(
                        (mij - m[(i, j)]).abs() < 1e-9 * (1.0 + m[(i, j)].abs()),
                        "{id} M{i}{j}"
                    );
                }
                let form: f64 = (0..n)
                    .flat_map(|j| (0..n).map(move |k| (j, k)))
                    .map(|(j, k)| {
                        ci[n + tri(j.min(k), j.max(k))].eval(&xc, &mut grad) * qd[j] * qd[k]
                    })
                    .sum();
                assert!(
                    (form - c[i]).abs() < 1e-9 * (1.0 + c[i].abs()),
                    "{id} c{i}: {form} vs {}",
                    c[i]
                );
            }
        }
    }
}

/// The Taylor enclosure holds at points inside a box and shrinks with it.
#[test]
fn enclosures_hold_and_shrink_with_the_box() {
    let cat = mrr_catalog::embedded().unwrap();
    let model = Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let chain = Chain::new(&model, Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
    let a = chain.angles(1, Quantity::Gravity);
    let p = &chain.polys(1, Quantity::Gravity, &a, 13.6)[0];
    let mut grad = vec![0.0; a.len()];
    let mut ws = Workspace::new();
    let centre = vec![0.2; a.len()];
    let mut spreads = Vec::new();
    for r in [0.2, 0.1, 0.05] {
        let half = vec![r; a.len()];
        let mut share = vec![0.0; a.len()];
        let e = p.enclose(&centre, &half, &mut ws, 1.0, &mut share);
        let (lo, hi) = (e.lo, e.hi);
        for s in 0..27 {
            let x: Vec<f64> = (0..a.len())
                .map(|k| 0.2 + r * (((s / 3usize.pow(k as u32)) % 3) as f64 - 1.0))
                .collect();
            let v = p.eval(&x, &mut grad);
            assert!(lo <= v && v <= hi);
        }
        spreads.push(hi - lo);
    }
    // First order dominates, so halving the box about halves the spread;
    // the second-order part falls by four.
    assert!(
        spreads[1] < 0.6 * spreads[0] && spreads[2] < 0.6 * spreads[1],
        "{spreads:?}"
    );
}

/// One box's enclosure of every term holds the term's values at random
/// points inside it: the representation's own values, and the mass
/// matrix, gravity torques and Coriolis torque of `mrr-dynamics`
/// (through the velocity form's bound), on boxes from the whole joint
/// box down to a few degrees.
#[test]
fn one_box_encloses_the_terms_at_random_points_inside_it() {
    let cat = mrr_catalog::embedded().unwrap();
    let mut state = 99u64;
    let mut rand = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for (id, points) in [("puma6", 40), ("puma", 200)] {
        let model = Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        let n = model.dof();
        let limits: Vec<(f64, f64)> = model.limits().collect();
        let chain = Chain::new(&model, Vector3::new(0.0, 0.0, -mrr_dynamics::G0));
        let payload = 13.6;
        let mut rigid = Rigid::new(&model, Some(&Payload::point(payload)));
        let mut ws = Workspace::new();
        let velocity = vec![0.8; n];
        for i in 0..n {
            for quantity in [Quantity::InertiaMax, Quantity::Gravity, Quantity::Coupling] {
                let angles = chain.angles(i, quantity);
                let d = angles.len();
                let polys = chain.polys(i, quantity, &angles, payload);
                for scale in [1.0, 0.4, 0.05] {
                    // A random box of `scale` times the joint box.
                    let (mut lo, mut hi) = (vec![0.0; d], vec![0.0; d]);
                    for (k, &a) in angles.iter().enumerate() {
                        let (l, h) = limits[a];
                        let w = scale * (h - l);
                        lo[k] = l + (h - l - w) * rand();
                        hi[k] = lo[k] + w;
                    }
                    let c: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();
                    let r: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (b - a)).collect();
                    let mut share = vec![0.0; d];
                    let e: Vec<Enclosure> = polys
                        .iter()
                        .map(|p| p.enclose(&c, &r, &mut ws, 1.0, &mut share))
                        .collect();
                    let lo_t: Vec<f64> = e.iter().map(|e| e.lo).collect();
                    let hi_t: Vec<f64> = e.iter().map(|e| e.hi).collect();
                    let mut grad = vec![0.0; d];
                    for _ in 0..points {
                        let x: Vec<f64> =
                            (0..d).map(|k| lo[k] + (hi[k] - lo[k]) * rand()).collect();
                        for (t, p) in polys.iter().enumerate() {
                            let v = p.eval(&x, &mut grad);
                            assert!(
                                lo_t[t] <= v && v <= hi_t[t],
                                "{id} joint {i} {quantity:?} term {t} scale {scale}: {v} outside [{}, {}]",
                                lo_t[t],
                                hi_t[t]
                            );
                        }
                        let mut q: Vec<f64> = (0..n).map(|_| 6.0 * rand() - 3.0).collect();
                        for (k, &a) in angles.iter().enumerate() {
                            q[a] = x[k];
                        }
                        let m = rigid.mass_matrix(&q).clone();
                        let inside = |t: usize, v: f64| {
                            let tol = 1e-9 * (1.0 + v.abs());
                            lo_t[t] - tol <= v && v <= hi_t[t] + tol
                        };
                        match quantity {
                            Quantity::InertiaMax => {
                                assert!(inside(0, m[(i, i)]), "{id} M{i}{i}")
                            }
                            Quantity::Gravity => {
                                let mut g = vec![0.0; n];
                                rigid.gravity_torques(&q, &mut g);
                                let b = lo_t[0].abs().max(hi_t[0].abs());
                                assert!(g[i].abs() <= b + 1e-9 * (1.0 + b), "{id} g{i}");
                            }
                            _ => {
                                for j in (0..n).filter(|&j| j != i) {
                                    assert!(inside(j, m[(i, j)]), "{id} M{i}{j}");
                                }
                                let qd: Vec<f64> =
                                    velocity.iter().map(|v| v * (2.0 * rand() - 1.0)).collect();
                                let mut cor = vec![0.0; n];
                                rigid.coriolis(&q, &qd, &mut cor);
                                let b = form_bound(&lo_t[n..], &hi_t[n..], &velocity);
                                assert!(
                                    cor[i].abs() <= b + 1e-9 * (1.0 + b),
                                    "{id} c{i}: {} > {b}",
                                    cor[i]
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The sign-pattern bound of the velocity form is exact for a fixed
/// matrix whose maximum is at a vertex, and never below a brute-force
/// search over a grid of the box.
#[test]
fn the_form_bound_holds_and_is_exact_at_vertices() {
    let n = 3;
    // H = [[1, -2, 0.5], [-2, 0, 1], [0.5, 1, -1]], packed upper.
    let full = [1.0, -2.0, 0.5, -2.0, 0.0, 1.0, 0.5, 1.0, -1.0];
    let mut packed = vec![0.0; 6];
    for k in 0..n {
        for j in 0..=k {
            packed[tri(j, k)] = full[j * n + k];
        }
    }
    let v = [1.0, 0.5, 2.0];
    let b = form_bound(&packed, &packed, &v);
    let mut best = 0.0f64;
    let steps = 40;
    for a in 0..=steps {
        for bb in 0..=steps {
            for cc in 0..=steps {
                let t = [a, bb, cc].map(|s| 2.0 * s as f64 / steps as f64 - 1.0);
                let qd: Vec<f64> = (0..n).map(|j| t[j] * v[j]).collect();
                let f: f64 = (0..n)
                    .flat_map(|j| (0..n).map(move |k| (j, k)))
                    .map(|(j, k)| full[j * n + k] * qd[j] * qd[k])
                    .sum();
                best = best.max(f.abs());
            }
        }
    }
    assert!(best <= b, "{best} > {b}");
    // Every pair's worst sign at once would give 1 + 2 * (1 + 2 + 2) = 11
    // for the maximum, or 4 + 11 = 15 with the negative diagonal; the
    // sign patterns find the vertex (1, -1, -1)'s value.
    assert!(b < 15.0 * (1.0 - 1e-9), "{b}");
    let mut qd = vec![0.0; n];
    let found = form_found(&full, &v, &mut qd);
    assert!(
        found <= b * (1.0 + 1e-12) && found > 0.8 * b,
        "{found} vs {b}"
    );
}
