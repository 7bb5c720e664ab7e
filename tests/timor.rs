//! `mrr` on Timor module databases, end to end on the real binary:
//! `catalog validate` and its located errors, `enumerate` of the
//! Science2019 space, `fk` and `dynamics` of a chain of module ids. The
//! hand-written fixture database has answers worked out by hand; Timor's
//! own databases are checked against timor-python
//! (`scripts/timor_reference.py`, `MRR_TIMOR_PYTHON`), skipped when it is
//! not installed, except under CI.

use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn good() -> String {
    root()
        .join("tests/fixtures/timor/good")
        .display()
        .to_string()
}

fn mrr(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json_ok(args: &[&str]) -> Value {
    let mut all = vec!["--format", "json"];
    all.extend_from_slice(args);
    let (code, out, err) = mrr(&all);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn a_database_validates_and_lists_its_modules() {
    let g = good();
    let v = json_ok(&["--catalog", &g, "catalog", "validate"]);
    assert_eq!(v["valid"], true);
    assert_eq!(v["modules"], 5);
    let v = json_ok(&["--catalog", &g, "catalog", "list"]);
    let roles: Vec<(&str, &str)> = v["modules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| (m["name"].as_str().unwrap(), m["role"].as_str().unwrap()))
        .collect();
    assert_eq!(
        roles,
        [
            ("base", "base"),
            ("R", "joint"),
            ("P", "joint"),
            ("L", "link"),
            ("E", "end-effector")
        ]
    );
}

#[test]
fn a_bad_database_exits_2_naming_file_line_and_field_of_every_problem() {
    let file = root().join("tests/fixtures/timor/bad/several.json");
    let (code, _, err) = mrr(&["--catalog", file.to_str().unwrap(), "catalog", "validate"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("3 problems"), "{err}");
    let text = std::fs::read_to_string(&file).unwrap();
    for (field, marker) in [
        ("modules[0].bodies[0].connectors[1].gender", "\"x\""),
        ("modules[1].joints[0].limits.velocity", "-2.0"),
        ("modules[3].bodies[0].mass", "-0.8"),
    ] {
        let line = text.lines().position(|l| l.contains(marker)).unwrap() + 1;
        let at = format!("several.json:{line}:");
        assert!(
            err.lines().any(|l| l.contains(&at) && l.contains(field)),
            "{field} at line {line}: {err}"
        );
    }
}

#[test]
fn enumerate_counts_and_lists_the_space_worked_out_by_hand() {
    let g = good();
    // One or two joints of {P, R}, directly or through the link L: 2 + 4 x 2.
    let base = [
        "--catalog",
        &g,
        "enumerate",
        "--min-dof",
        "1",
        "--max-dof",
        "2",
        "--max-links-between",
        "1",
    ];
    let v = json_ok(&base);
    assert_eq!(v["count"], 10);
    assert!(v.get("assemblies").is_none(), "the list only with --list");
    let mut listed = base.to_vec();
    listed.push("--list");
    let v = json_ok(&listed);
    let list: Vec<Vec<&str>> = v["assemblies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            a.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_str().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(list.len(), 10);
    assert_eq!(list[0], ["base", "P", "E"], "joints sort by id: P before R");
    assert!(list.contains(&vec!["base", "R", "L", "P", "E"]));
    assert!(list.contains(&vec!["base", "R", "R", "E"]));
    let distinct: std::collections::BTreeSet<_> = list.iter().collect();
    assert_eq!(distinct.len(), 10);
    // A link after the last joint doubles the end-effectors, one before
    // the first joint the bases.
    let mut after = base.to_vec();
    after.extend(["--max-links-after", "1"]);
    assert_eq!(json_ok(&after)["count"], 20);
    after.extend(["--max-links-before", "1"]);
    assert_eq!(json_ok(&after)["count"], 40);
    // The space's flags need a Timor database.
    let (code, _, err) = mrr(&["enumerate", "--min-dof", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("Timor"), "{err}");
}

#[test]
fn fk_and_dynamics_of_a_chain_match_the_hand_computation() {
    let g = good();
    // Base flange 0.1 m, joint 0.08 + 0.04, link 0.2, joint again, gripper
    // 0.06: the axes are one vertical line, so the tool is Rz(a + b) at
    // 0.6 m.
    let (a, b): (f64, f64) = (0.4, -1.1);
    let q = format!("{a},{b}");
    let v = json_ok(&[
        "--catalog",
        &g,
        "fk",
        "--assembly",
        "modules:base,R,L,R,E",
        "--q",
        &q,
    ]);
    assert_eq!(v["assembly"], "modules:base,R,L,R,E");
    let t = &v["tool"];
    let (s, c) = (a + b).sin_cos();
    let expect = [[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.6]];
    for (i, row) in expect.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            let got = t[i][j].as_f64().unwrap();
            assert!((got - x).abs() < 1e-12, "tool[{i}][{j}] = {got}, not {x}");
        }
    }
    // Everything sits on the axis: no gravity torque, and the inertia
    // about it is the sum of the bodies' z inertias beyond each joint.
    let v = json_ok(&[
        "--catalog",
        &g,
        "dynamics",
        "--assembly",
        "modules:base,R,L,R,E",
        "--q",
        &q,
    ]);
    let m = &v["mass_matrix"];
    let m22 = 0.0005 + 0.0001;
    let m11 = 0.0005 + 0.0002 + 0.001 + m22;
    for (i, j, x) in [(0, 0, m11), (0, 1, m22), (1, 0, m22), (1, 1, m22)] {
        let got = m[i][j].as_f64().unwrap();
        assert!((got - x).abs() < 1e-12, "M[{i}][{j}] = {got}, not {x}");
    }
    for g in v["gravity"].as_array().unwrap() {
        assert!(g.as_f64().unwrap().abs() < 1e-12);
    }
}

#[test]
fn a_prismatic_joint_or_a_broken_chain_exits_2_naming_it() {
    let g = good();
    let (code, _, err) = mrr(&[
        "--catalog",
        &g,
        "fk",
        "-a",
        "modules:base,P,E",
        "--q",
        "0.05",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("module `P`") && err.contains("prismatic"),
        "{err}"
    );
    let (code, _, err) = mrr(&["--catalog", &g, "fk", "-a", "modules:base,E,R", "--q", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("no unique way") || err.contains("chain"),
        "{err}"
    );
    let (code, _, err) = mrr(&["--catalog", &g, "fk", "-a", "modules:base,X,E", "--q", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no module `X`"), "{err}");
}

/// Ask timor-python; `None` with a message when it is missing outside CI.
/// One at a time: Timor's first import in a fresh environment creates its
/// cache folder without allowing for another process doing the same, so
/// two tests importing it at once can fail with `FileExistsError`.
fn reference(request: &Value) -> Option<Value> {
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let python = std::env::var("MRR_TIMOR_PYTHON").unwrap_or_else(|_| "python3".into());
    let run = || -> Result<Value, String> {
        let mut child = Command::new(&python)
            .arg(root().join("scripts/timor_reference.py"))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot run `{python}`: {e}"))?;
        child
            .stdin
            .take()
            .ok_or("no stdin")?
            .write_all(request.to_string().as_bytes())
            .map_err(|e| e.to_string())?;
        let out = child.wait_with_output().map_err(|e| e.to_string())?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).into_owned());
        }
        serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())
    };
    match run() {
        Ok(v) => Some(v),
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("timor-python is the reference under CI and failed: {e}")
        }
        Err(e) => {
            eprintln!(
                "skipped: timor-python is not available (pip install timor-python==1.1.1): {}",
                e.lines().last().unwrap_or("")
            );
            None
        }
    }
}

#[test]
fn timors_databases_give_timors_counts_and_dynamics() {
    let Some(paths) = reference(&json!({"op": "paths"})) else {
        return;
    };
    let improv = paths["IMPROV"].as_str().unwrap().to_owned();
    let geo = paths["geometric_primitive_modules"].as_str().unwrap();
    // The figures Timor 1.1.1 gives (its Science2019 len()).
    for (db, dof, between, n) in [
        (improv.as_str(), "6", "1", 16_384),
        (geo, "3", "1", 392),
        (geo, "3", "2", 14_792),
    ] {
        let dir = Path::new(db).parent().unwrap().to_str().unwrap().to_owned();
        let v = json_ok(&[
            "--catalog",
            &dir,
            "enumerate",
            "--min-dof",
            dof,
            "--max-dof",
            dof,
            "--max-links-between",
            between,
        ]);
        assert_eq!(v["count"], n, "{db} {dof} DoF, <= {between} links");
    }
    // Inverse dynamics against pinocchio on Timor's robot.
    let chain = ["1", "21", "4", "22", "5", "23", "12"];
    let q = [0.3, -0.7, 1.1, 0.2, -0.4, 0.9];
    let qd = [0.5, -0.2, 0.1, 0.7, -0.3, 0.4];
    let qdd = [-0.1, 0.6, 0.2, -0.5, 0.3, 0.8];
    let Some(r) = reference(&json!({
        "op": "robots", "db": improv, "chains": [chain], "qs": [[q]], "qd": [qd], "qdd": [qdd],
    })) else {
        return;
    };
    let list = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    let v = json_ok(&[
        "--catalog",
        &improv,
        "dynamics",
        "--assembly",
        &format!("modules:{}", chain.join(",")),
        "--q",
        &list(&q),
        "--qd",
        &list(&qd),
        "--qdd",
        &list(&qdd),
    ]);
    for i in 0..6 {
        let ours = v["tau"][i].as_f64().unwrap();
        let theirs = r[0]["rnea"][0][i].as_f64().unwrap();
        assert!(
            (ours - theirs).abs() < 1e-9,
            "tau[{i}]: {ours} against pinocchio's {theirs}"
        );
    }
}

/// Round trip: `mrr catalog export --to timor` writes the embedded
/// catalog as a modules.json that Timor loads, and a thesis chain built
/// from it by Timor (`from_serial_modules`, then pinocchio) is the robot
/// mrr builds: the same tool pose and the same inverse dynamics, to 1e-9,
/// at seeded joint values, for port choices that use every joint variant
/// kind (axial and radial inputs and outputs, with and without brackets).
#[test]
fn the_exported_catalog_loads_in_timor_as_the_same_robots() {
    let dir = std::env::temp_dir().join(format!("mrr-timor-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, out, err) = mrr(&[
        "--format",
        "json",
        "catalog",
        "export",
        "--to",
        "timor",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert!(doc["modules"].as_array().unwrap().len() >= 12 + 4, "{doc}");
    let db = dir.join("modules.json");
    // The export reads back as a catalog of mrr's too.
    let v = json_ok(&["--catalog", db.to_str().unwrap(), "catalog", "validate"]);
    assert_eq!(v["valid"], true, "{v}");
    let ports = ["AA-RR-RR", "RA-AR-RA", "AR-RA-AR", "RR-AA-AA"];
    let chain = |p: &str| -> Vec<String> {
        let k: Vec<&str> = p.split('-').collect();
        [
            "base_flange".to_owned(),
            format!("large-{}", k[0]),
            "tube_lm".to_owned(),
            format!("medium-{}", k[1]),
            "tube_ms".to_owned(),
            format!("small-{}", k[2]),
            "tool_flange".to_owned(),
        ]
        .to_vec()
    };
    let qs = [[0.3, -0.5, 0.7], [-1.1, 0.4, 0.2], [1.0, 0.9, -0.8]];
    let (qd, qdd) = ([0.5, -0.2, 0.1], [-0.1, 0.6, 0.2]);
    let chains: Vec<Vec<String>> = ports.iter().map(|p| chain(p)).collect();
    let all_qs = vec![qs; ports.len()];
    let Some(r) = reference(&json!({
        "op": "robots", "db": db, "chains": chains, "qs": all_qs,
        "qd": [qd], "qdd": [qdd],
    })) else {
        return;
    };
    let list = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    for (k, p) in ports.iter().enumerate() {
        let id = format!("thesis:{p}");
        for (s, q) in qs.iter().enumerate() {
            let fk = json_ok(&["fk", "--assembly", &id, "--q", &list(q)]);
            let theirs = &r[k]["tcp"][s];
            for i in 0..4 {
                for j in 0..4 {
                    let (a, b) = (
                        fk["tool"][i][j].as_f64().unwrap(),
                        theirs[i][j].as_f64().unwrap(),
                    );
                    assert!(
                        (a - b).abs() < 1e-9,
                        "{id} q {q:?} tool[{i}][{j}]: {a} against Timor's {b}"
                    );
                }
            }
            let dy = json_ok(&[
                "dynamics",
                "--assembly",
                &id,
                "--q",
                &list(q),
                "--qd",
                &list(&qd),
                "--qdd",
                &list(&qdd),
            ]);
            for i in 0..3 {
                let (a, b) = (
                    dy["tau"][i].as_f64().unwrap(),
                    r[k]["rnea"][s][i].as_f64().unwrap(),
                );
                assert!(
                    (a - b).abs() < 1e-9,
                    "{id} q {q:?} tau[{i}]: {a} against Timor's {b}"
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
