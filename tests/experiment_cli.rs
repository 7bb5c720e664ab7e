//! `mrr experiment thesis` end to end: the JSON shape of the issue, the
//! closed loop stable with the tuned parameters on all four scenarios,
//! torque within limits, appendix A's statistics, and the HTML report.

use crate::common;
use common::json;

use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn thesis_experiment_reproduces_chapter_5_with_one_parameter_set() {
    let dir = std::env::temp_dir().join(format!("mrr-exp-{}", std::process::id()));
    let d = json(&[
        "experiment",
        "thesis",
        "--trials",
        "2",
        "--sweep",
        "1000",
        "--report",
        dir.to_str().unwrap(),
    ]);
    let scenarios = d["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 4);
    // Tables 5.3-5.6 as printed, beside ours.
    let thesis_first = [(0.2290, 0.1527, 33.32), (0.7023, 0.3668, 47.77)];
    for (k, s) in scenarios.iter().enumerate() {
        assert_eq!(f(&s["rate_hz"]), 1000.0);
        let load = f(&s["load_kg"]);
        assert_eq!(load == 0.0, k % 2 == 0);
        assert_eq!(s["configuration"].as_u64().unwrap(), 1 + k as u64 / 2);
        let joints = s["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 3);
        for j in joints {
            // Stable with the one parameter set in every scenario.
            let (p, r) = (f(&j["pid_mse_deg2"]), f(&j["robust_mse_deg2"]));
            assert!(p > 0.0 && r > 0.0 && p < 5.0 && r < 5.0, "{j}");
            let imp = f(&j["improvement_pct"]);
            assert!((imp - (p - r) / p * 100.0).abs() < 1e-9, "eq. 5.5: {j}");
            let limit = f(&j["torque_limit"]);
            assert!(f(&j["pid_max_torque"]) <= limit && f(&j["robust_max_torque"]) <= limit);
            for key in [
                "thesis_pid_mse",
                "thesis_robust_mse",
                "thesis_improvement_pct",
            ] {
                assert!(j[key].is_f64(), "{key}");
            }
            // Eq. 5.5 on the thesis's own MSEs, beside its printed figure.
            let (tp, tr) = (f(&j["thesis_pid_mse"]), f(&j["thesis_robust_mse"]));
            let from = f(&j["thesis_improvement_from_mse_pct"]);
            assert!((from - (tp - tr) / tp * 100.0).abs() < 1e-9, "{j}");
            assert!((f(&j["robust_over_tenth_of_thesis"]) - r / (tr / 10.0)).abs() < 1e-9);
            for key in ["pid_torque_variation", "robust_torque_variation"] {
                let v = f(&j[key]);
                assert!(v.is_finite() && v > 0.0, "{key}: {j}");
            }
            // The tuned robust law's sampled loop is stable, its term on.
            let rho = f(&j["spectral_radius"]);
            assert!(rho.is_finite() && rho > 0.0 && rho < 1.0, "{j}");
            assert!(f(&j["k33"]) > 0.0 && f(&j["robust_share"]) > 0.0, "{j}");
            for key in ["k30p", "k31p", "k32", "beta"] {
                assert!(f(&j[key]) > 0.0, "{key}: {j}");
            }
            // Each cell's four laws: every entry has its MSE or the reason
            // it has none, and its improvement is eq. 5.5 over the PID.
            let ab = &j["ablation"];
            assert_eq!(f(&ab["pid"]["mse_deg2"]), p);
            assert_eq!(f(&ab["robust"]["mse_deg2"]), r);
            for law in ["pid", "pd_ff", "robust", "thesis_5_7"] {
                let e = &ab[law];
                assert!(f(&e["spectral_radius"]) > 0.0, "{law}: {e}");
                match e["mse_deg2"].as_f64() {
                    Some(m) => {
                        let imp = f(&e["improvement_pct"]);
                        assert!((imp - (p - m) / p * 100.0).abs() < 1e-9, "{law}: {e}");
                        assert!(e["reason"].is_null(), "{law}: {e}");
                    }
                    None => assert!(e["reason"].is_string(), "{law}: {e}"),
                }
            }
        }
        // A law refused for its radius is refused because some joint's
        // radius is 1 or more.
        for law in ["pid", "pd_ff", "robust", "thesis_5_7"] {
            let refused = joints.iter().any(|j| {
                j["ablation"][law]["reason"]
                    .as_str()
                    .is_some_and(|r| r.starts_with("refused"))
            });
            let worst = joints
                .iter()
                .map(|j| f(&j["ablation"][law]["spectral_radius"]))
                .fold(0.0, f64::max);
            assert_eq!(refused, worst >= 1.0, "{law}: worst radius {worst}");
        }
        if k < 2 {
            let j1 = &joints[0];
            let (a, b, c) = thesis_first[k];
            assert_eq!(
                (
                    f(&j1["thesis_pid_mse"]),
                    f(&j1["thesis_robust_mse"]),
                    f(&j1["thesis_improvement_pct"])
                ),
                (a, b, c)
            );
        }
    }
    // The two printed improvements that do not follow from the thesis's
    // MSEs: table 5.4 joint 2 (31.70 printed, 31.07 computed) and table 5.5
    // joint 1 (18.75 printed, 18.59 computed).
    let pair = |s: usize, j: usize| {
        let row = &scenarios[s]["joints"][j];
        (
            f(&row["thesis_improvement_pct"]),
            (f(&row["thesis_improvement_from_mse_pct"]) * 100.0).round() / 100.0,
        )
    };
    assert_eq!(pair(1, 1), (31.70, 31.07));
    assert_eq!(pair(2, 0), (18.75, 18.59));
    // Appendix A: 2 trials of every law each scenario did not refuse; each
    // scenario's MSE is the mean of its trials'; std^2 = variance.
    let trials = d["trials"].as_array().unwrap();
    let run: usize = scenarios
        .iter()
        .map(|s| {
            ["pid", "pd_ff", "robust", "thesis_5_7"]
                .iter()
                .filter(|law| {
                    !s["joints"][0]["ablation"][**law]["reason"]
                        .as_str()
                        .is_some_and(|r| r.starts_with("refused"))
                })
                .count()
        })
        .sum();
    assert!(run >= 12, "PID, PD+FF and robust run in every scenario");
    assert_eq!(trials.len(), 2 * run);
    for (k, s) in scenarios.iter().enumerate() {
        for (ctrl, key) in [("pid", "pid_mse_deg2"), ("robust", "robust_mse_deg2")] {
            let mine: Vec<&Value> = trials
                .iter()
                .filter(|t| {
                    t["controller"] == ctrl
                        && t["configuration"] == s["configuration"]
                        && t["load_kg"] == s["load_kg"]
                })
                .collect();
            assert_eq!(mine.len(), 2, "scenario {k} {ctrl}");
            for j in 0..3 {
                let mean = mine
                    .iter()
                    .map(|t| f(&t["joints"][j]["mse_deg2"]))
                    .sum::<f64>()
                    / 2.0;
                let table = f(&s["joints"][j][key]);
                assert!((mean - table).abs() <= 1e-12 * table.max(1.0));
                for t in &mine {
                    let tj = &t["joints"][j];
                    assert!((f(&tj["std_deg"]).powi(2) - f(&tj["variance_deg2"])).abs() < 1e-12);
                }
            }
        }
    }
    // The sweep's 1 kHz point is the first trial (same seed, same rate).
    let sweep = d["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 4);
    let first = trials
        .iter()
        .find(|t| t["controller"] == "pid" && t["configuration"] == 1 && f(&t["load_kg"]) == 0.0)
        .unwrap();
    assert_eq!(
        f(&sweep[0]["pid_mse_deg2"][0]),
        f(&first["joints"][0]["mse_deg2"])
    );
    // Section 5.1: without and with 13.6 kg, the load costs tracking.
    let sj = d["single_joint"].as_array().unwrap();
    assert_eq!(sj.len(), 2);
    let mse = |i: usize| f(&sj[i]["result"]["mse_deg2"][0]);
    assert!(mse(0) < mse(1), "{} {}", mse(0), mse(1));
    assert!(sj[1]["result"]["trace"].as_array().unwrap().len() > 100);
    // The report: four tables, the sweep and section 5.1's four figures.
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for needle in [
        "Table 5.3",
        "Table 5.6",
        "Appendix A",
        "Figure 5.2",
        "Figure 5.5",
        "MSE against control rate",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
    assert_eq!(html.matches("<svg").count(), 4 + 4);
    // Read as a reader would: no small text, no minus zero, each law
    // spelled one way, no ticks over each other.
    let glitches = common::report_glitches("index.html", &html);
    assert!(glitches.is_empty(), "{glitches:#?}");
    for law in ["<td>PID</td>", "<td>PD+FF</td>", "<td>robust</td>"] {
        assert!(html.contains(law), "appendix A names {law}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
