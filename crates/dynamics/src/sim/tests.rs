//! The carried sines and cosines against `sin_cos`.

use super::rk4::{RECOMPUTE_SIN_COS, SMALL_TURN, turned};
use super::{SimConfig, Simulator};
use mrr_kinematics::{Model, sin_cos};

/// The series turn against `sin_cos` of the turned angle: within a few
/// ulp over the increments RK4's stages take and up to the series'
/// limit, on angles across several turns; beyond the limit it is
/// mrr's `sin_cos` itself.
#[test]
fn turned_angles_equal_sin_cos() {
    let mut worst = 0.0f64;
    for i in 0..2000 {
        let q0 = -20.0 + 0.0201 * i as f64;
        let base = q0.sin_cos();
        for d in [0.0, 1e-9, -3e-6, 1e-4, -2.5e-3, 0.03, -SMALL_TURN] {
            let q = q0 + d;
            let (s, c) = turned(base, q, q0);
            let (ws, wc) = q.sin_cos();
            worst = worst.max((s - ws).abs()).max((c - wc).abs());
        }
        let far = q0 + 0.5;
        assert_eq!(turned(base, far, q0), sin_cos(far));
    }
    assert!(worst < 1e-15, "worst {worst:e}");
}

/// The sines and cosines a step carries over to the next stay within
/// 2e-15 of `sin_cos` of the state's angles over a fast swing of
/// puma6 (2 rad/s at every joint, 5,000 steps), and `set_state`
/// makes the next step compute them afresh.
#[test]
fn carried_sines_and_cosines_stay_with_sin_cos() {
    let cat = mrr_catalog::embedded().unwrap();
    let m = Model::new(&mrr_assembly::resolve(&cat, "puma6").unwrap()).unwrap();
    let joints = crate::flex_joints(&m, &cat).unwrap();
    let n = m.dof();
    let mut sim = Simulator::new(&m, None, joints, SimConfig::default());
    let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
    sim.set_rest(&q);
    let (theta, qd) = (sim.theta().to_vec(), vec![2.0; n]);
    let theta_d: Vec<f64> = sim.joints().iter().map(|j| 2.0 * j.ratio).collect();
    sim.set_state(&q, &qd, &theta, &theta_d);
    let mut worst = 0.0f64;
    for _ in 0..5000 {
        sim.step();
        for (sc, q) in sim.sc0.iter().zip(sim.q()) {
            let (s, c) = q.sin_cos();
            worst = worst.max((sc.0 - s).abs()).max((sc.1 - c).abs());
        }
    }
    // 1.1e-15 here; with RECOMPUTE_SIN_COS raised to 1e6 (no
    // recomputing) the values drift to 5e-15 and this fails.
    assert!(worst < 2e-15, "worst {worst:e}");
    assert!(worst > 0.0, "the carry is exercised");
    sim.set_state(&q, &qd, &theta, &theta_d);
    assert_eq!(sim.carried, RECOMPUTE_SIN_COS);
}
