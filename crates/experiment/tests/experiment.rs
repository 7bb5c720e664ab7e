//! The chapter 5 experiment harness: stability of the default gains on
//! every non-singular thesis assembly, determinism, the tuning procedure,
//! refused settings, and the rate the faithful robust law needs.

use mrr_control::{JointBounds, Sinusoid};
use mrr_experiment::{
    Kind, Law, Run, RunResult, THESIS_LOAD_KG, bounds_for, initial, simulate, tune,
};

fn bounds(cat: &mrr_catalog::Catalog, run: &Run) -> Vec<JointBounds> {
    let model =
        mrr_kinematics::Model::new(&mrr_assembly::resolve(cat, &run.assembly).unwrap()).unwrap();
    bounds_for(cat, &model, &run.trajectory, run.controlled, THESIS_LOAD_KG).unwrap()
}

fn within_limits(r: &RunResult) {
    for (t, l) in r.max_torque.iter().zip(&r.torque_limit) {
        assert!(t <= l, "torque {t} over its limit {l}");
    }
}

#[test]
fn default_gains_are_stable_on_every_non_singular_thesis_assembly() {
    let cat = mrr_catalog::embedded().unwrap();
    let e = mrr_assembly::Enumeration::new(&cat, "thesis").unwrap();
    let ids = mrr_screening::regular_ids(&e).unwrap();
    assert!(ids.len() >= 10, "{ids:?}");
    for id in ids.iter().map(String::as_str) {
        let run = Run {
            trajectory: Sinusoid {
                amplitude: 0.3,
                period: 4.0,
                offset: 0.0,
            },
            duration: 4.0,
            ..Run::esi(id, 0.0, 1000.0, 3)
        };
        let b = bounds(&cat, &run);
        for kind in [Kind::Pid, Kind::Robust] {
            let r = simulate(&cat, &run, &initial(kind, &b, &run), &b).unwrap();
            assert!(r.stable, "{id} {kind:?}");
            within_limits(&r);
            for (j, e) in r.max_error_deg.iter().enumerate() {
                // Starting gains, not tuned ones: 4 Hz PID poles against the
                // drives' output friction leave a few degrees.
                assert!(*e < 10.0, "{id} {kind:?} joint {}: {e} deg", j + 1);
            }
        }
    }
}

fn short_esi_run(rate: f64, seed: u64) -> Run {
    Run {
        duration: 2.0,
        ..Run::esi("esi-config1", 0.0, rate, seed)
    }
}

#[test]
fn a_run_is_deterministic_per_seed_and_trials_differ() {
    let cat = mrr_catalog::embedded().unwrap();
    let run = short_esi_run(1000.0, 7);
    let b = bounds(&cat, &run);
    let law = initial(Kind::Robust, &b, &run);
    let (a, again) = (
        simulate(&cat, &run, &law, &b).unwrap(),
        simulate(&cat, &run, &law, &b).unwrap(),
    );
    assert_eq!(a, again);
    let other = simulate(&cat, &Run { seed: 8, ..run }, &law, &b).unwrap();
    assert_ne!(a.mse_deg2, other.mse_deg2);
    // Appendix A's statistics: variance = MSE - mean^2, per joint.
    for i in 0..3 {
        let v = a.mse_deg2[i] - a.mean_deg[i].powi(2);
        assert!((a.variance_deg2[i] - v).abs() < 1e-9 * a.mse_deg2[i].max(1.0));
    }
}

#[test]
fn the_tuning_procedure_lowers_the_error_of_its_scenario() {
    let cat = mrr_catalog::embedded().unwrap();
    let run = short_esi_run(1000.0, 0);
    let b = bounds(&cat, &run);
    let start = initial(Kind::Pid, &b[..3], &run);
    let before = simulate(&cat, &run, &start, &b).unwrap();
    let t = tune(&cat, &run, start.clone(), &b, None).unwrap();
    let after = t.mse_deg2.expect("the tuned loop is stable");
    assert!(t.runs > 10 && t.law != start);
    let ratio: f64 = (0..3).map(|i| after[i] / before.mse_deg2[i]).sum::<f64>() / 3.0;
    assert!(
        ratio < 0.8,
        "mean MSE ratio {ratio}: {after:?} vs {:?}",
        before.mse_deg2
    );
    // What the tuning reports is what a run with its parameters gives.
    assert_eq!(simulate(&cat, &run, &t.law, &b).unwrap().mse_deg2, after);
}

#[test]
fn bad_settings_are_refused() {
    let cat = mrr_catalog::embedded().unwrap();
    let run = short_esi_run(1000.0, 0);
    let b = bounds(&cat, &run);
    let law = initial(Kind::Pid, &b, &run);
    for bad in [
        Run {
            rate_hz: 3.0,
            ..run.clone()
        },
        Run {
            rate_hz: 20_000.0,
            ..run.clone()
        },
        Run {
            controlled: 0,
            ..run.clone()
        },
        Run {
            controlled: 5,
            ..run.clone()
        },
        // Less than one control cycle: no MSE to report.
        Run {
            duration: 0.0004,
            ..run.clone()
        },
        Run {
            duration: f64::NAN,
            ..run.clone()
        },
    ] {
        let e = simulate(&cat, &bad, &law, &b).unwrap_err().to_string();
        assert!(e.contains("setting"), "{e}");
    }
    assert!(simulate(&cat, &run, &law, &b[..2]).is_err());
    assert!(simulate(&cat, &run, &Law::Pid(vec![]), &b).is_err());
    let unknown = Run {
        assembly: "no-such-arm".into(),
        ..run.clone()
    };
    assert!(simulate(&cat, &unknown, &law, &b).is_err());
}

/// The discrete-time analysis (`mrr_control::stability`) against the
/// simulation. The robust law's linear part (K33 = 0) with its 1 kHz
/// starting gains (K4 = 200 /s, so `K4 dt` reaches 1 at 200 Hz) is run on
/// the nonlinear plant (gravity, Coulomb friction, coupling, quantized
/// encoders, the torque limit) at rates on both sides of the analysis's
/// boundary. Where a joint's spectral radius is well above 1 the torque
/// limit is what holds it: it rides the limit most of the run (a limit
/// cycle); where it is below 1 it touches the limit only in the start's
/// transient. Both classes occur, so the check cannot pass vacuously.
#[test]
fn the_stability_analysis_predicts_the_simulated_loop() {
    use mrr_control::{Timing, lowest_stable_rate, worst_spectral_radius};
    let cat = mrr_catalog::embedded().unwrap();
    let fast = short_esi_run(1000.0, 0);
    let b = bounds(&cat, &fast);
    let Law::Robust(mut p) = initial(Kind::Robust, &b, &fast) else {
        unreachable!()
    };
    for p in &mut p {
        p.k33 = 0.0;
    }
    let law = Law::Robust(p.clone());
    let (mut unstable, mut stable) = (0, 0);
    for rate in [100.0, 125.0, 500.0, 1000.0] {
        let run = Run {
            duration: 4.0,
            ..short_esi_run(rate, 0)
        };
        let r = simulate(&cat, &run, &law, &b).unwrap();
        within_limits(&r);
        for i in 0..3 {
            let rho = worst_spectral_radius(&b[i], &p[i], rate, Timing::IMMEDIATE);
            let sat = r.saturated_fraction[i];
            if rho > 1.25 {
                unstable += 1;
                assert!(
                    sat > 0.3,
                    "{rate} Hz joint {}: rho {rho}, saturated {sat}",
                    i + 1
                );
            } else if rho < 0.999 {
                stable += 1;
                assert!(
                    sat < 0.05,
                    "{rate} Hz joint {}: rho {rho}, saturated {sat}",
                    i + 1
                );
            } else {
                panic!(
                    "{rate} Hz joint {}: rho {rho} is too near 1 to judge",
                    i + 1
                );
            }
        }
    }
    assert_eq!((unstable, stable), (6, 6));
    // The lowest rate from which every listed rate is stable: the stable
    // class begins at 500 Hz on every joint.
    let rates = [100.0, 125.0, 500.0, 1000.0];
    for i in 0..3 {
        let lowest = lowest_stable_rate(&b[i], |_| p[i], &rates, Timing::IMMEDIATE);
        assert_eq!(lowest, Some(500.0), "joint {}", i + 1);
    }
}

/// One period of delay (a bus loop reading at one SYNC and applying at the
/// next) costs stability margin: the analysis's spectral radius with it is
/// larger, and at a rate where the immediate loop is stable the delayed
/// one need not be.
#[test]
fn one_period_of_delay_costs_margin() {
    use mrr_control::{Timing, worst_spectral_radius};
    let cat = mrr_catalog::embedded().unwrap();
    let fast = short_esi_run(1000.0, 0);
    let b = bounds(&cat, &fast);
    let Law::Robust(p) = initial(Kind::Robust, &b, &fast) else {
        unreachable!()
    };
    for rate in [250.0, 500.0, 1000.0] {
        for i in 0..3 {
            let now = worst_spectral_radius(&b[i], &p[i], rate, Timing::IMMEDIATE);
            let late = worst_spectral_radius(&b[i], &p[i], rate, Timing::ONE_PERIOD);
            assert!(
                late >= now - 1e-9,
                "{rate} Hz joint {}: {late} < {now}",
                i + 1
            );
        }
    }
}
