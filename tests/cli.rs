//! The CLI tour, end to end on the real binary: JSON shapes, angles, files,
//! and golden files for the human-facing DH table and URDF.
//!
//! Golden files are refreshed with `MRR_BLESS=1 cargo test --test cli`.

use crate::common;
use common::{json, mrr};

use serde_json::Value;

fn matrix4(v: &Value) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in v.as_array().unwrap().iter().enumerate() {
        for (j, x) in row.as_array().unwrap().iter().enumerate() {
            m[i][j] = x.as_f64().unwrap();
        }
    }
    m
}

#[test]
fn enumerate_lists_64_thesis_assemblies_with_ids_that_resolve() {
    let v = json(&["enumerate", "--layout", "thesis"]);
    assert_eq!(v["layout"], "thesis");
    assert_eq!(v["count"], 64);
    let list = v["assemblies"].as_array().unwrap();
    assert_eq!(list.len(), 64);
    let ids: std::collections::BTreeSet<&str> =
        list.iter().map(|a| a["id"].as_str().unwrap()).collect();
    for (i, a) in list.iter().enumerate() {
        assert_eq!(a["index"], i as u64);
        assert_eq!(a["ports"].as_array().unwrap().len(), 3);
        for k in a["joint_kinds"].as_array().unwrap() {
            assert!(k == "rotational" || k == "pivotal");
        }
        // An output port that is radial makes a pivotal joint.
        for (p, k) in a["ports"]
            .as_array()
            .unwrap()
            .iter()
            .zip(a["joint_kinds"].as_array().unwrap())
        {
            assert_eq!(p["output"] == "out_radial", k == "pivotal");
        }
    }
    assert_eq!(ids.len(), 64, "ids are unique");
    // Ids and LAYOUT#INDEX name the same assembly.
    let by_id = json(&["dh", "--assembly", list[27]["id"].as_str().unwrap()]);
    let by_index = json(&["dh", "--assembly", "thesis#27"]);
    assert_eq!(by_id, by_index);
}

#[test]
fn dh_json_shape_and_named_assemblies() {
    let v = json(&["dh", "--assembly", "puma"]);
    assert_eq!(v["assembly"], "thesis:AA-RR-RR");
    assert_eq!(v["convention"], "standard");
    assert_eq!(v["rows"].as_array().unwrap().len(), 3);
    for key in ["a", "alpha", "d", "theta_offset"] {
        assert!(v["rows"][0][key].is_f64(), "{key}");
    }
    assert_eq!(v["base"].as_array().unwrap().len(), 4);
    assert_eq!(v["tool"][3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
    let m = json(&["dh", "--assembly", "puma", "--modified"]);
    assert_eq!(m["convention"], "modified");
    // Modified row 2 carries standard row 1's a and alpha.
    assert_eq!(m["rows"][1]["alpha"], v["rows"][0]["alpha"]);
    assert_eq!(m["rows"][1]["a"], v["rows"][0]["a"]);
}

#[test]
fn fk_links_match_the_urdf_names_and_the_jacobian_matches_fk() {
    let v = json(&["fk", "--assembly", "puma", "--q=-0.5,0.3,0.2"]);
    assert_eq!(v["q"], serde_json::json!([-0.5, 0.3, 0.2]));
    assert_eq!(v["tool_link"], "tcp");
    let links = v["links"].as_object().unwrap();
    let (_, urdf, _) = mrr(&["urdf", "--assembly", "puma"]);
    let robot = urdf_rs::read_from_string(&urdf).unwrap();
    assert_eq!(robot.name, "puma");
    let (_, by_id, _) = mrr(&["urdf", "--assembly", "thesis:AA-RR-AR"]);
    let by_id = urdf_rs::read_from_string(&by_id).unwrap();
    assert_eq!(by_id.name, mrr_urdf::ros_name("thesis:AA-RR-AR"));
    assert!(
        by_id
            .name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    );
    let mut names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    names.sort();
    let mut keys: Vec<&str> = links.keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(names, keys);
    assert_eq!(matrix4(&v["tool"]), matrix4(&links["tcp"]));
    // Degrees and radians agree.
    let d = json(&["fk", "--assembly", "puma", "--deg", "--q=-30,20,10"]);
    let r = json(&[
        "fk",
        "--assembly",
        "puma",
        &format!(
            "--q={},{},{}",
            (-30f64).to_radians(),
            20f64.to_radians(),
            10f64.to_radians()
        ),
    ]);
    let (md, mr) = (matrix4(&d["tool"]), matrix4(&r["tool"]));
    for i in 0..4 {
        for j in 0..4 {
            assert!((md[i][j] - mr[i][j]).abs() < 1e-12);
        }
    }
    // Jacobian: finite difference of the tool position through the CLI.
    let q = [0.1, 0.2, 0.3];
    let jv = json(&["jacobian", "--assembly", "puma", "--q", "0.1,0.2,0.3"]);
    let jac = jv["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 6);
    let h = 1e-6;
    for c in 0..3 {
        let mut qp = q;
        qp[c] += h;
        let mut qm = q;
        qm[c] -= h;
        let f = |q: [f64; 3]| {
            matrix4(
                &json(&[
                    "fk",
                    "--assembly",
                    "puma",
                    &format!("--q={},{},{}", q[0], q[1], q[2]),
                ])["tool"],
            )
        };
        let (tp, tm) = (f(qp), f(qm));
        for r in 0..3 {
            let fd = (tp[r][3] - tm[r][3]) / (2.0 * h);
            assert!((jac[r][c].as_f64().unwrap() - fd).abs() < 1e-6);
        }
    }
}

/// A value the user gave that is negative but rounds to zero at a table's
/// precision prints `0.0000`, never `-0.0000`; the JSON keeps its sign.
#[test]
fn tables_print_no_minus_zero() {
    let q = "--q=-0.000001,0.2,0.1";
    let v = json(&["dynamics", "--assembly", "puma", q]);
    assert!(v["q"][0].as_f64().unwrap() < 0.0, "{v}");
    let (code, table, err) = mrr(&["dynamics", "--assembly", "puma", q]);
    assert_eq!(code, 0, "{err}");
    let row = table.lines().find(|l| l.starts_with("q (rad)")).unwrap();
    assert_eq!(row.split_whitespace().nth(2), Some("0.00000"), "{row}");
    let (code, table, err) = mrr(&["fk", "--assembly", "puma", "--deg", "--q=-0.00001,20,10"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        table.starts_with("thesis:AA-RR-RR at q = [0.0000, 20.0000, 10.0000] deg"),
        "{table}"
    );
    let minus_zero = table
        .split(|c: char| c.is_whitespace() || "[],".contains(c))
        .filter(|t| {
            t.len() > 1 && t.starts_with('-') && t[1..].chars().all(|c| c == '0' || c == '.')
        })
        .count();
    assert_eq!(minus_zero, 0, "{table}");
}

#[test]
fn yaml_output_parses_to_the_same_document() {
    let j = json(&["dh", "--assembly", "scara"]);
    let (code, out, _) = mrr(&["dh", "--assembly", "scara", "--format", "yaml"]);
    assert_eq!(code, 0);
    let y: Value = serde_yaml::from_str(&out).unwrap();
    // YAML floats round-trip to the last digit or so; compare as texts of numbers.
    assert!(
        same_with_tolerance(
            &j.to_string().replace(',', " "),
            &y.to_string().replace(',', " ")
        ),
        "{j}\n{y}"
    );
}

#[test]
fn urdf_to_a_file_equals_urdf_to_stdout() {
    let path = std::env::temp_dir().join(format!("mrr-cli-{}.urdf", std::process::id()));
    let (code, _, err) = mrr(&[
        "urdf",
        "--assembly",
        "esi-config1",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (_, stdout, _) = mrr(&["urdf", "--assembly", "esi-config1"]);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), stdout);
    std::fs::remove_file(path).ok();
}

#[test]
fn catalog_list_and_validate_on_the_embedded_catalog() {
    let v = json(&["catalog", "list"]);
    let names: Vec<&str> = v["modules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    for n in [
        "small",
        "medium",
        "large",
        "tube_lm",
        "tube_ms",
        "base_flange",
        "tool_flange",
        "esi_j1",
    ] {
        assert!(names.contains(&n), "{n}");
    }
    let layouts = v["layouts"].as_array().unwrap();
    let thesis = layouts.iter().find(|l| l["name"] == "thesis").unwrap();
    assert_eq!(thesis["port_assemblies"], 64);
    let v = json(&["catalog", "validate"]);
    assert_eq!(v["valid"], true);
}

/// Compare texts token by token, numbers within a tolerance.
fn same_with_tolerance(a: &str, b: &str) -> bool {
    let split = |s: &str| -> Vec<String> {
        s.split(|c: char| c.is_whitespace() || "\"[]{}:".contains(c))
            .filter(|t| !t.is_empty())
            .map(str::to_owned)
            .collect()
    };
    let (ta, tb) = (split(a), split(b));
    ta.len() == tb.len()
        && ta
            .iter()
            .zip(&tb)
            .all(|(x, y)| match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(u), Ok(v)) => (u - v).abs() <= 1e-9 * (1.0 + u.abs()),
                _ => x == y,
            })
}

fn golden(name: &str, args: &[&str]) {
    let (code, out, err) = mrr(args);
    assert_eq!(code, 0, "{err}");
    let path = std::path::Path::new("tests/golden").join(name);
    if std::env::var_os("MRR_BLESS").is_some() {
        std::fs::write(&path, &out).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!(
            "missing {}: run MRR_BLESS=1 cargo test --test cli",
            path.display()
        )
    });
    assert!(
        same_with_tolerance(&out, &want),
        "{} differs from `mrr {}`; refresh with MRR_BLESS=1 if intended\n--- got\n{out}",
        path.display(),
        args.join(" ")
    );
}

#[test]
fn golden_dh_tables_and_urdf() {
    golden("puma_dh.txt", &["dh", "--assembly", "puma"]);
    golden(
        "scara_dh_modified.txt",
        &["dh", "--assembly", "scara", "--modified"],
    );
    golden("esi-config1_dh.txt", &["dh", "--assembly", "esi-config1"]);
    golden("puma.urdf", &["urdf", "--assembly", "puma"]);
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::io::Read as _;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args(["enumerate", "--layout", "thesis-wrist", "--format", "json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The reader is gone, like `| head -c 16`.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !err.contains("panicked"),
        "{:?}: {err}",
        out.status
    );
}

#[test]
fn drive_eds_writes_the_dictionary_and_refuses_bad_nodes() {
    let path = std::env::temp_dir().join(format!("mrr-eds-{}.eds", std::process::id()));
    let (code, _, err) = mrr(&[
        "drive",
        "eds",
        "--node",
        "3",
        "--joint",
        "medium",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let eds = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    // 0x6076 carries the medium motor's 1.96 N m of table 2.1, in mN m.
    let rated = eds.split("[6076]").nth(1).unwrap();
    assert!(
        rated.contains(&format!("DefaultValue=0x{:X}", 1960)),
        "{rated}"
    );
    assert!(
        eds.contains("[1018sub4]")
            && eds
                .split("[1018sub4]")
                .nth(1)
                .unwrap()
                .contains("DefaultValue=0x3")
    );
    for bad in ["0", "128"] {
        let (code, _, _) = mrr(&["drive", "eds", "--node", bad]);
        assert_eq!(code, 2);
    }
}

#[test]
fn demo_json_has_the_documented_shape_and_reports_the_reaction() {
    // A reaction ends the run early: the report is printed, and exit 3.
    let v = common::json_exit(
        &[
            "demo",
            "--assembly",
            "puma",
            "--duration",
            "0.6",
            "--fault",
            "lost:2@0.3",
        ],
        3,
    );
    for key in [
        "rate_hz",
        "cycles",
        "deadline_misses",
        "bus_load",
        "latency_us",
        "joints",
        "faults",
        "reaction",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    assert_eq!(v["joints"].as_array().unwrap().len(), 3);
    assert!(v["joints"][0]["mse_deg2"].is_f64());
    assert_eq!(v["reaction"]["kind"], "missing_feedback");
    assert_eq!(v["reaction"]["node"], 2);
    for bad in [
        "bogus",
        "drop:0x999",
        "drop:0x182:2",
        "lost:0@1",
        "delay:0x182:-1",
        "bus-off:2@0.5..0.4",
        "bus-off:2@0.5..x",
        "inject:0x181:012@0.1",
        "inject:0x181:GG@0.1",
        "inject:all:01@0.1",
        "inject:0x181:01",
        "inject:0x181:0102030405060708AA@0.1",
    ] {
        let (code, _, err) = mrr(&["demo", "--duration", "0.1", "--fault", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains(bad), "{bad}: {err}");
    }
    for bad in [["--watchdog", "0"], ["--fault-reset", "-1"]] {
        let (code, _, err) = mrr(&["demo", "--duration", "0.1", bad[0], bad[1]]);
        assert_eq!(code, 2, "{bad:?}: {err}");
    }
    // A bus-off node that recovers, with a fault reset: both reported, and
    // the run still says it had a reaction.
    let v = common::json_exit(
        &[
            "demo",
            "--duration",
            "1",
            "--fault",
            "bus-off:2@0.4..0.5",
            "--fault-reset",
            "0.15",
            "--fault",
            "inject:0x182:01@0.2",
        ],
        3,
    );
    assert_eq!(v["reactions"].as_array().unwrap().len(), 1);
    assert_eq!(v["recovered_at"].as_array().unwrap().len(), 1);
    assert_eq!(v["bad_frames"], 1);
    assert!(
        v["final_states"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s == "OperationEnabled")
    );
}

#[test]
fn bus_serve_relays_frames_between_processes_on_loopback() {
    use embedded_can::Frame;
    let (mut server, addr) = common::serve("2");
    let addr: std::net::SocketAddr = addr.parse().unwrap();
    assert!(addr.ip().is_loopback());
    let mut a = mrr_transport::socketcand::Client::connect(addr, "can0").unwrap();
    let mut b = mrr_transport::socketcand::Client::connect(addr, "can0").unwrap();
    let f = mrr_canopen::CanFrame::standard(0x080, &[]).unwrap();
    a.send(&f).unwrap();
    let (got, _) = b
        .recv(std::time::Duration::from_secs(3))
        .unwrap()
        .expect("relayed");
    assert_eq!(got.raw_id(), 0x080);
    assert!(got.data().is_empty());
    let status = server.wait().unwrap();
    assert!(status.success());
    let (code, _, err) = mrr(&["bus", "serve", "--listen", "0.0.0.0:0", "--duration", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a loopback address"));
}

/// A controller with no drive on the bus could not start: exit 4, its
/// report printed, the node and the boot step named, and no MSE figure
/// for cycles that never ran.
#[test]
fn control_run_without_drives_exits_4_naming_the_node_and_step() {
    let dir = std::env::temp_dir().join(format!("mrr-nodrive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bounds = common::bounds_file(&dir, "puma", "sine:10,2");
    let (server, addr) = common::serve("10");
    let args = [
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--duration",
        "1",
        "--format",
        "json",
    ];
    let (code, out, err) = common::mrr(&args);
    common::stop(server);
    assert_eq!(code, 4, "{err}");
    assert!(
        err.contains("could not start") && err.contains("node 1") && err.contains("0x6076:00"),
        "{err}"
    );
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["cycles"], 0);
    assert_eq!(v["reaction"]["kind"], "boot_failed");
    assert_eq!(
        v["reaction"]["step"]["sdo_read"],
        serde_json::json!([0x6076, 0])
    );
    for j in v["joints"].as_array().unwrap() {
        assert!(
            j["mse_deg2"].is_null() && j["mse_missing"].is_string(),
            "{j}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A rate whose cycle the bus cannot carry is refused before anything
/// runs (exit 2), with the bus time it needs and the highest rate that fits.
#[test]
fn a_rate_the_bus_cannot_carry_is_refused_with_its_limit() {
    let (code, out, err) = mrr(&["demo", "--assembly", "puma6", "--rate", "1000"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("commands 474 us") && err.contains("highest rate that fits is 632 Hz"),
        "{err}"
    );
    // The highest rate that fits runs: boot, enable and every cycle.
    let (code, _, err) = mrr(&[
        "demo",
        "--assembly",
        "puma6",
        "--rate",
        "632",
        "--duration",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
}

/// The tracking supervision: past `--max-error` the loop stops at once
/// (reaction `tracking_error`); outside `--following-error` for
/// `--following-error-time` it stops then (`following_error`), not
/// before; both exit 3. A limit that is not a positive number exits 2.
#[test]
fn demo_stops_on_the_tracking_error_limit_and_the_following_error_window() {
    let v = common::json_exit(&["demo", "--duration", "1", "--max-error", "0.05"], 3);
    assert_eq!(v["reaction"]["kind"], "tracking_error", "{}", v["reaction"]);
    let v = common::json_exit(
        &[
            "demo",
            "--duration",
            "1",
            "--following-error",
            "0.05",
            "--following-error-time",
            "0.2",
        ],
        3,
    );
    assert_eq!(
        v["reaction"]["kind"], "following_error",
        "{}",
        v["reaction"]
    );
    let at = v["reaction"]["at"].as_f64().unwrap();
    let boot = v["boot_s"].as_f64().unwrap();
    assert!(at >= boot + 0.2 - 1e-9, "at {at}, boot {boot}");
    // The defaults (30 deg, 15 deg for 0.2 s) leave the shipped demo alone.
    let v = common::json(&["demo", "--duration", "1"]);
    assert!(v["reaction"].is_null(), "{}", v["reaction"]);
    for (flag, bad) in [
        ("--max-error", "-1"),
        ("--following-error", "nan"),
        ("--following-error-time", "0"),
    ] {
        let (code, _, err) = mrr(&["demo", "--duration", "0.1", flag, bad]);
        assert_eq!(code, 2, "{flag} {bad}: {err}");
        assert!(err.contains(flag), "{err}");
    }
}

/// `mrr ik`: the documented JSON, a solution that reproduces the target,
/// and exit 5 with the report printed when nothing reaches it.
#[test]
fn ik_prints_its_solutions_and_exits_5_when_there_is_none() {
    let fk = json(&[
        "fk",
        "--assembly",
        "puma6",
        "--q",
        "0.3,0.2,-0.4,0.5,0.3,1.0",
    ]);
    let v = json(&[
        "ik",
        "--assembly",
        "puma6",
        "--target",
        &fk["tool"].to_string(),
    ]);
    for key in ["assembly", "target", "solutions"] {
        assert!(v.get(key).is_some(), "{key}");
    }
    let sols = v["solutions"].as_array().unwrap();
    assert!(!sols.is_empty());
    // The joint values the target came from are among the solutions.
    let want = [0.3, 0.2, -0.4, 0.5, 0.3, 1.0];
    assert!(sols.iter().any(|s| {
        s["q"]
            .as_array()
            .unwrap()
            .iter()
            .zip(want)
            .all(|(a, b)| (a.as_f64().unwrap() - b).abs() < 1e-7)
    }));
    for s in sols {
        assert!(s["position_error_m"].as_f64().unwrap() < 1e-9);
        assert!(s["orientation_error_rad"].as_f64().unwrap() < 1e-9);
    }
    // The same seed, the same answer; a pose out of reach exits 5.
    assert_eq!(
        v,
        json(&[
            "ik",
            "--assembly",
            "puma6",
            "--target",
            &fk["tool"].to_string()
        ])
    );
    let (code, out, err) = mrr(&[
        "ik",
        "--assembly",
        "puma6",
        "--pose",
        "9,0,0,0,0,0",
        "--format",
        "json",
    ]);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains("no solution"), "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["solutions"], serde_json::json!([]));
}

/// `mrr ik --poses`: one JSON line per pose, in order, each the document
/// `mrr ik` prints for that pose alone; a 16-number line and a 6-number
/// line; blank and comment lines skipped.
#[test]
fn ik_poses_solves_a_file_line_by_line_as_single_runs_do() {
    let dir = std::env::temp_dir().join(format!("mrr-ik-poses-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fk = json(&[
        "fk",
        "--assembly",
        "puma6",
        "--q",
        "0.3,0.2,-0.4,0.5,0.3,1.0",
    ]);
    let rows: Vec<f64> = fk["tool"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect();
    let matrix = rows
        .iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",");
    let rpy = "-0.4491,-0.5235,1.7732,-0.7348,1.0321,3.0661";
    let file = dir.join("poses.csv");
    std::fs::write(&file, format!("# two poses\n{matrix}\n\n{rpy}\n")).unwrap();
    let lines = common::json_lines(&[
        "--format",
        "json",
        "ik",
        "--assembly",
        "puma6",
        "--poses",
        file.to_str().unwrap(),
        "--no-collision",
    ]);
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["line"], 2);
    assert_eq!(lines[1]["line"], 4);
    let single = [
        json(&[
            "ik",
            "--assembly",
            "puma6",
            "--target",
            &fk["tool"].to_string(),
            "--no-collision",
        ]),
        json(&[
            "ik",
            "--assembly",
            "puma6",
            &format!("--pose={rpy}"),
            "--no-collision",
        ]),
    ];
    for (l, s) in lines.iter().zip(&single) {
        assert_eq!(l["solutions"], s["solutions"]);
        assert_eq!(l["family"], "two-intersecting");
        assert!(!l["solutions"].as_array().unwrap().is_empty());
    }
    // The generating joint values are among the first pose's solutions.
    let want = [0.3, 0.2, -0.4, 0.5, 0.3, 1.0];
    assert!(lines[0]["solutions"].as_array().unwrap().iter().any(|s| {
        s["q"]
            .as_array()
            .unwrap()
            .iter()
            .zip(want)
            .all(|(a, b)| (a.as_f64().unwrap() - b).abs() < 1e-7)
    }));
    std::fs::remove_dir_all(&dir).ok();
}

/// Every bad line of a `--poses` file is named with its field, at once,
/// and nothing is solved (exit 2).
#[test]
fn ik_poses_reports_every_bad_line_with_file_line_and_field() {
    let dir = std::env::temp_dir().join(format!("mrr-ik-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.csv");
    let not_rigid = "2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1";
    std::fs::write(
        &file,
        format!("0.5,0,1,0,0,0\n0.5,abc,1,0,0,0\n1,2,3\n{not_rigid}\n0.5,0,1,0,nan,0\n"),
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let (code, out, err) = mrr(&["ik", "--assembly", "puma6", "--poses", path]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(err.contains("4 bad line(s)"), "{err}");
    for want in [
        format!("{path}:2: field 2 (`abc`)"),
        format!("{path}:3: 3 fields"),
        format!("{path}:4:"),
        format!("{path}:5: field 5 (`nan`)"),
    ] {
        assert!(err.contains(&want), "{want} missing from: {err}");
    }
    assert!(!err.contains(&format!("{path}:1:")), "{err}");
    let (code, _, err) = mrr(&[
        "ik",
        "--assembly",
        "puma6",
        "--poses",
        "/nonexistent/poses.csv",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/poses.csv"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--explain`: the family, the axes and the subproblems, without a
/// target; the document carries them with one.
#[test]
fn ik_explain_names_the_family_and_its_subproblems() {
    let v = json(&[
        "ik",
        "--assembly",
        "thesis-wrist:AA-RA-RA-RA-RR-AA",
        "--explain",
    ]);
    assert_eq!(v["family"], "spherical-wrist");
    assert_eq!(v["max_solutions"], 8);
    let steps: Vec<&str> = v["subproblems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(
        steps[0].starts_with("SP3") && steps.iter().any(|s| s.starts_with("SP2")),
        "{steps:?}"
    );
    let v = json(&["ik", "--assembly", "puma6", "--explain"]);
    assert_eq!(v["family"], "two-intersecting");
    assert_eq!(v["axes"][3], serde_json::json!([4, 5, "skew"]));
    let v = json(&["ik", "--assembly", "esi-config1", "--explain"]);
    assert_eq!(v["family"], "general");
    let fk = json(&[
        "fk",
        "--assembly",
        "puma6",
        "--q",
        "0.3,0.2,-0.4,0.5,0.3,1.0",
    ]);
    let doc = json(&[
        "ik",
        "--assembly",
        "puma6",
        "--target",
        &fk["tool"].to_string(),
        "--explain",
    ]);
    assert_eq!(doc["method"], "search-1d");
    assert_eq!(doc["decomposition"]["family"], "two-intersecting");
    // No target and no --explain: refused.
    let (code, _, err) = mrr(&["ik", "--assembly", "puma6"]);
    assert_eq!(code, 2, "{err}");
}

/// The bounds file of the robust law with the saturation-type reading and
/// an error tube, written as JSON, is read back by `demo` (JSON's enum
/// `{"saturated": {"eps": ..}}`, which a YAML reader refuses), and the
/// tube is supervised: a push out of it ends the demo in the tube's
/// reaction, exit 3, with each joint's `tube_ratio` and `excursion`.
#[test]
fn a_json_bounds_file_with_a_tube_configures_a_supervised_demo() {
    let dir = std::env::temp_dir().join(format!("mrr-tube-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, json, err) = common::mrr(&[
        "bounds",
        "--assembly",
        "puma",
        "--trajectory",
        "sine:20,4",
        "--law",
        "pid",
        "--delta-f",
        "saturated",
        "--rate",
        "1000",
        "--tube",
        "default",
        "--friction-spread",
        "0.1",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let path = dir.join("tube.json");
    std::fs::write(&path, json).unwrap();
    let file = path.to_str().unwrap();
    let (code, out, err) = common::mrr(&["demo", "--bounds", file, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    for j in v["joints"].as_array().unwrap() {
        let r = j["tube_ratio"].as_f64().unwrap();
        assert!(r > 0.0 && r <= 1.0, "{j}");
        assert_eq!(j["excursion"].as_array().unwrap().len(), 3, "{j}");
    }
    let (code, out, err) = common::mrr(&[
        "demo",
        "--bounds",
        file,
        "--duration",
        "1.5",
        "--fault",
        "push:2@1..1.4:-1000",
        "--format",
        "json",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("error tube left at node 2"), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["reaction"]["kind"], "tube_left");
    assert!(v["joints"][1]["tube_ratio"].as_f64().unwrap() > 1.0);
    std::fs::remove_dir_all(&dir).ok();
}
