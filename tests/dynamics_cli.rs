//! `mrr dynamics`, `mrr calibrate` and `mrr simulate` end to end.

use crate::common;
use common::{json, mrr};

use serde_json::Value;

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("mrr-dyn-{}-{name}", std::process::id()))
}

/// Virtual work: a point mass m at the tool loads joint i with
/// `J_v[z][i] m g` (gravity along -z). The Jacobian comes from `mrr jacobian`.
#[test]
fn payload_gravity_is_the_jacobian_transpose_of_its_weight() {
    let q = "0.4,0.6,-0.5";
    let bare = json(&["dynamics", "--assembly", "puma", "--q", q]);
    let loaded = json(&[
        "dynamics",
        "--assembly",
        "puma",
        "--q",
        q,
        "--payload",
        "13.6",
    ]);
    let jac = json(&["jacobian", "--assembly", "puma", "--q", q]);
    let jz = nums(&jac["jacobian"][2]);
    let (g0, g1) = (nums(&bare["gravity"]), nums(&loaded["gravity"]));
    for i in 0..3 {
        let expected = jz[i] * 13.6 * 9.80665;
        assert!(
            (g1[i] - g0[i] - expected).abs() < 1e-9 * (1.0 + expected.abs()),
            "joint {i}: {} vs {expected}",
            g1[i] - g0[i]
        );
    }
    // At rest, tau is gravity; M is symmetric.
    assert_eq!(nums(&bare["tau"]), nums(&bare["gravity"]));
    let m = &bare["mass_matrix"];
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(m[i][j], m[j][i]);
        }
    }
    assert_eq!(bare["assembly"], "thesis:AA-RR-RR");
}

#[test]
fn dynamics_tau_is_m_qdd_plus_bias() {
    let q = "0.1,0.2,0.3";
    let a = json(&[
        "dynamics",
        "--assembly",
        "puma",
        "--q",
        q,
        "--qd",
        "0.3,-0.2,0.5",
        "--qdd",
        "1,-2,0.5",
    ]);
    let m = &a["mass_matrix"];
    let (tau, g, c) = (nums(&a["tau"]), nums(&a["gravity"]), nums(&a["coriolis"]));
    let qdd = [1.0, -2.0, 0.5];
    for i in 0..3 {
        let mq: f64 = (0..3).map(|j| m[i][j].as_f64().unwrap() * qdd[j]).sum();
        assert!((tau[i] - mq - g[i] - c[i]).abs() < 1e-9);
    }
}

#[test]
fn calibration_round_trip_recovers_the_catalog_figures() {
    let (st, fr) = (tmp("st.csv"), tmp("fr.csv"));
    let (code, _, err) = mrr(&[
        "calibrate",
        "synth",
        "--kind",
        "stiffness",
        "--max",
        "0.05",
        "--noise",
        "0.5",
        "--seed",
        "4",
        "-o",
        st.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let s = json(&["calibrate", "stiffness", st.to_str().unwrap()]);
    let k1 = nums(&s["k1_ci"]);
    assert!(k1[0] <= 4.0e4 && 4.0e4 <= k1[1], "K1 interval {k1:?}");
    for key in ["k1", "k3", "k1_ci", "k3_ci", "rms_residual"] {
        assert!(!s[key].is_null(), "{key}");
    }
    let svg = std::fs::read_to_string(st.with_extension("svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("torsion (rad)"));
    // The default output is a catalog YAML fragment that parses.
    let (_, yaml, _) = mrr(&["calibrate", "stiffness", st.to_str().unwrap()]);
    let frag: serde_yaml::Value = serde_yaml::from_str(&yaml).unwrap();
    assert!(frag["stiffness_k1_nm_per_rad"].as_f64().unwrap() > 3.9e4);
    mrr(&[
        "calibrate",
        "synth",
        "--kind",
        "friction",
        "--seed",
        "2",
        "-o",
        fr.to_str().unwrap(),
    ]);
    let f = json(&["calibrate", "friction", fr.to_str().unwrap()]);
    let (v, c) = (nums(&f["viscous_ci"]), nums(&f["coulomb_ci"]));
    assert!(
        // Section 3.2.2's figures at the output of the CSF-32 (x N = 100).
        v[0] <= 22.6 && 22.6 <= v[1] && c[0] <= 1.87 && 1.87 <= c[1],
        "{f}"
    );
    assert_eq!(f["asymmetric"], false);
    assert!(f.get("positive").is_none());
    for p in [&st, &fr] {
        std::fs::remove_file(p).ok();
        std::fs::remove_file(p.with_extension("svg")).ok();
    }
}

/// The SVG's title: its first text element.
fn svg_title(svg: &str) -> String {
    let t = svg.split("<text").nth(1).unwrap();
    let t = &t[t.find('>').unwrap() + 1..];
    t[..t.find("</text>").unwrap()].trim().to_owned()
}

/// The README tour's `calibrate synth` then `calibrate stiffness`: the
/// small joint's default torsions cannot identify K3 (its 95 % interval,
/// in the JSON, contains zero), so the fragment leaves it out, and the
/// plot's title and fit line must too; `--force` writes it in both, and
/// larger torsions identify it.
#[test]
fn the_stiffness_plot_shows_no_coefficient_the_fit_cannot_identify() {
    let csv = tmp("k3.csv");
    let c = csv.to_str().unwrap();
    let synth = |extra: &[&str]| {
        let mut a = vec![
            "calibrate",
            "synth",
            "--kind",
            "stiffness",
            "--joint",
            "small",
        ];
        a.extend(extra);
        a.extend(["-o", c]);
        let (code, _, err) = mrr(&a);
        assert_eq!(code, 0, "{err}");
    };
    let svg = || std::fs::read_to_string(csv.with_extension("svg")).unwrap();
    synth(&["--seed", "1"]);
    let s = json(&["calibrate", "stiffness", c]);
    let k3 = nums(&s["k3_ci"]);
    assert!(
        k3[0] <= 0.0 && 0.0 <= k3[1],
        "this data leaves K3 open: {k3:?}"
    );
    assert!(s["k3_not_identified"].is_string(), "{s}");
    let (_, yaml, _) = mrr(&["calibrate", "stiffness", c]);
    let frag: serde_yaml::Value = serde_yaml::from_str(&yaml).unwrap();
    assert!(frag.get("stiffness_k3_nm_per_rad3").is_none(), "{yaml}");
    let plot = svg();
    let title = svg_title(&plot);
    let k1 = format!("K1 = {:.4e} N m/rad", s["k1"].as_f64().unwrap());
    assert!(title.contains(&k1), "{title}");
    assert!(!title.contains("K3 ="), "{title}");
    assert!(title.contains("K3 not identifiable"), "{title}");
    assert!(plot.contains("\nfit without K3\n"), "the fit line's legend");
    // --force writes K3 into the fragment, and the plot says so.
    let (_, yaml, _) = mrr(&["calibrate", "stiffness", c, "--force"]);
    assert!(yaml.contains("stiffness_k3_nm_per_rad3:"), "{yaml}");
    let title = svg_title(&svg());
    assert!(
        title.contains("K3 =") && title.contains("--force"),
        "{title}"
    );
    // Torsions to 0.05 rad identify K3: title and fragment both carry it.
    synth(&["--max", "0.05", "--noise", "0.5", "--seed", "4"]);
    let s = json(&["calibrate", "stiffness", c]);
    assert!(s.get("k3_not_identified").is_none(), "{s}");
    let title = svg_title(&svg());
    let k3 = format!("K3 = {:.4e} N m/rad^3", s["k3"].as_f64().unwrap());
    assert!(
        title.contains(&k3) && !title.contains("not identifiable"),
        "{title}"
    );
    std::fs::remove_file(&csv).ok();
    std::fs::remove_file(csv.with_extension("svg")).ok();
}

#[test]
fn bad_or_degenerate_calibration_data_exits_2_naming_the_line() {
    for (file, kind, words) in [
        (
            "not_a_number",
            "stiffness",
            "not_a_number.csv:3: column `torsion_rad`: `abc` is not a number",
        ),
        ("short_row", "stiffness", "short_row.csv:3:"),
        (
            "wrong_header",
            "stiffness",
            "wrong_header.csv:1: header has no column `torque_nm`",
        ),
        (
            "non_finite",
            "stiffness",
            "non_finite.csv:3: column `torsion_rad`: `inf` is not finite",
        ),
        ("empty", "stiffness", "empty.csv:1: no data rows"),
        ("one_velocity", "friction", "one velocity only"),
        ("no_torque_range", "stiffness", "torque has no range"),
    ] {
        let path = format!("tests/fixtures/csv/{file}.csv");
        let (code, _, err) = mrr(&[
            "calibrate",
            kind,
            &path,
            "--svg",
            tmp("x.svg").to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{file}: {err}");
        assert!(
            err.contains(words) && !err.contains("panicked"),
            "{file}: {err}"
        );
    }
}

#[test]
fn simulate_writes_states_deterministically_and_balances_energy() {
    let csv = tmp("sim.csv");
    let args = [
        "simulate",
        "--assembly",
        "puma",
        "--q0",
        "0,0.3,0.2",
        "--duration",
        "0.2",
        "--torque",
        "0.5,-0.5,0.2",
        "--sine",
        "5",
        "--sample",
        "100",
        "-o",
        csv.to_str().unwrap(),
    ];
    let a = json(&args);
    let first = std::fs::read_to_string(&csv).unwrap();
    let b = json(&args);
    let second = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_file(&csv).ok();
    assert_eq!(first, second, "same inputs, same bytes");
    assert_eq!(a, b);
    let lines: Vec<&str> = first.lines().collect();
    assert_eq!(
        lines[0],
        "t_s,q1,q2,q3,qd1,qd2,qd3,theta_m1,theta_m2,theta_m3,tau_f1,tau_f2,tau_f3,tau_m1,tau_m2,tau_m3"
    );
    assert_eq!(lines.len(), 1 + 21, "0.2 s at 100 rows/s, both ends");
    assert_eq!(a["steps"], 2000);
    assert!(a["energy_balance_error_j"].as_f64().unwrap().abs() < 1e-6);
    assert!(a["dissipated_j"].as_f64().unwrap() > 0.0);
    // Held at rest, the arm stays put.
    let held = json(&[
        "simulate",
        "--assembly",
        "puma",
        "--q0",
        "0,0.3,0.2",
        "--duration",
        "0.2",
        "--hold",
    ]);
    let q = nums(&held["final_q"]);
    assert!(
        (q[1] - 0.3).abs() < 1e-9 && (q[2] - 0.2).abs() < 1e-9,
        "{q:?}"
    );
}

#[test]
fn bounds_json_carries_every_joint_and_refuses_bad_trajectories() {
    let v = json(&["bounds", "--assembly", "esi-config1", "--payload", "13.6"]);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 4);
    for j in joints {
        let i = nums(&j["inertia"]);
        assert!(0.0 < i[0] && i[0] <= i[1]);
        for key in [
            "k10",
            "k11",
            "k12",
            "k13",
            "k20",
            "k21",
            "k22",
            "k23",
            "k30",
            "k31",
            "k30_prime",
            "k31_prime",
            "link_kd",
        ] {
            assert!(j["constants"][key].as_f64().unwrap().is_finite(), "{key}");
        }
        // Proven bounds come with their tightness: found / bound in (0, 1].
        let t = j["tightness"]["coupling"].as_f64().unwrap();
        assert!(0.5 < t && t <= 1.0, "{t}");
    }
    // Table 5.2: joints 1 and 2 have 160:1 drives, 3 and 4 100:1.
    let ratios: Vec<f64> = joints
        .iter()
        .map(|j| j["ratio"].as_f64().unwrap())
        .collect();
    assert_eq!(ratios, [160.0, 160.0, 100.0, 100.0]);
    for bad in ["sine:90", "ramp:1,2", "sine:-1,10"] {
        let (code, _, err) = mrr(&["bounds", "--assembly", "puma", "--trajectory", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
    }
    // Every setting out of range at once, each by name, before any work.
    let (code, out, err) = mrr(&[
        "bounds",
        "--assembly",
        "puma",
        "--rate",
        "0",
        "--work",
        "0",
        "--payload",
        "-1",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty(), "{out}");
    for field in ["payload_kg: ", "work: ", "rate_hz: "] {
        assert!(err.contains(field), "{field} in {err}");
    }
}

/// A step RK4 cannot take is refused up front (exit 2) with the lowest
/// rate that works, instead of printing NaN.
#[test]
fn simulate_refuses_a_rate_below_the_integrators_limit() {
    let (code, out, err) = mrr(&[
        "simulate",
        "--assembly",
        "puma",
        "--q0",
        "0,0.3,0.2",
        "--rate",
        "100",
        "--duration",
        "1",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty() && !out.contains("NaN"), "{out}");
    assert!(
        err.contains("unstable for this plant below") && err.contains(" Hz"),
        "{err}"
    );
}

/// The plant has end stops at each joint's range: the run, and a
/// constant torque that drives joint 2 into its stop, never take a joint
/// past its range by more than the contact's give (about 2 deg on impact,
/// falling into it under gravity and 2 N m; at rest a torque over K1, a
/// few mrad), and the energy still balances with the contact in it.
/// Without the stops the first run ended at q2 = -5.03 rad.
#[test]
fn simulated_joints_stay_within_their_ranges_at_the_end_stops() {
    // puma's joints 2 and 3 are pivotal, +-65 deg (modules-catalog/joints.yaml).
    let range = 65f64.to_radians();
    for (torque, sine) in [("0.5,-0.5,0.2", Some("2")), ("0,-2,0", None)] {
        let csv = tmp(&format!("stops-{}.csv", torque.replace(',', "_")));
        let mut args = vec![
            "simulate",
            "--assembly",
            "puma",
            "--torque",
            torque,
            "--duration",
            "2",
            "--sample",
            "1000",
            "-o",
            csv.to_str().unwrap(),
        ];
        if let Some(s) = sine {
            args.extend(["--sine", s]);
        }
        let a = json(&args);
        let text = std::fs::read_to_string(&csv).unwrap();
        std::fs::remove_file(&csv).ok();
        let mut deepest = 0.0f64;
        for line in text.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            for q in &v[2..4] {
                deepest = deepest.max(q.abs());
            }
        }
        assert!(deepest < range + 0.05, "{torque}: |q| reached {deepest}");
        let e = a["energy_balance_error_j"].as_f64().unwrap().abs();
        let w = a["motor_work_j"].as_f64().unwrap().abs();
        assert!(e < 1e-4 * w.max(1.0), "{torque}: balance {e} of {w} J");
        if sine.is_none() {
            let q2 = nums(&a["final_q"])[1];
            assert!(q2 < -range && q2 > -range - 0.02, "at the stop: {q2}");
        }
    }
}

/// A cubic term the data cannot identify (its interval contains zero, or
/// it has the wrong sign) stays out of the catalog fragment with the
/// reason, unless --force; the JSON says why. The synthetic set of seed 1
/// (61 points to the default torsion) is such a case: at its size the
/// cubic term adds about 1e-3 N m at rated torque.
#[test]
fn calibration_leaves_an_unidentifiable_coefficient_out_of_the_fragment() {
    let csv = tmp("k3.csv");
    let (code, data, err) = mrr(&["calibrate", "synth", "--kind", "stiffness", "--seed", "1"]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&csv, data).unwrap();
    let path = csv.to_str().unwrap();
    let (code, out, err) = mrr(&["calibrate", "stiffness", path]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\nstiffness_k1_nm_per_rad: "), "{out}");
    assert!(
        out.contains("# stiffness_k3_nm_per_rad3: not identifiable from this data")
            && !out.contains("\nstiffness_k3_nm_per_rad3:"),
        "{out}"
    );
    let v = json(&["calibrate", "stiffness", path]);
    let why = v["k3_not_identified"].as_str().unwrap();
    assert!(why.contains("contains zero"), "{why}");
    assert!(v.get("k1_not_identified").is_none(), "{v}");
    let (_, forced, _) = mrr(&["calibrate", "stiffness", path, "--force"]);
    assert!(forced.contains("\nstiffness_k3_nm_per_rad3: "), "{forced}");
    std::fs::remove_file(&csv).ok();
    std::fs::remove_file(csv.with_extension("svg")).ok();
}
