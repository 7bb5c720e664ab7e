//! Timor's module databases against Timor-python itself: the same
//! Science2019 space (count, set and order) and the same robots (tool pose
//! and Jacobian to 1e-9) as Timor's own iterator and pinocchio robots.
//!
//! The reference is `scripts/timor_reference.py`, run by `MRR_TIMOR_PYTHON`
//! (default `python3`) with timor-python installed. Without it the tests
//! say so and pass, except under CI (the `CI` variable set), where a
//! missing reference fails.

use mrr_assembly::{Science2019, SpaceSettings, TimorChain};
use mrr_catalog::timor::{self, ModuleDb};
use mrr_kinematics::{Error, Model};
use nalgebra::Matrix6xX;
use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/timor_reference.py")
}

/// Ask the reference; `None` (with a message) when timor-python is not
/// there and this is not CI.
fn reference(request: &Value) -> Option<Value> {
    let python = std::env::var("MRR_TIMOR_PYTHON").unwrap_or_else(|_| "python3".into());
    let run = || -> Result<Value, String> {
        let mut child = Command::new(&python)
            .arg(script())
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
                "skipped: timor-python is not available (pip install timor-python==1.1.1; MRR_TIMOR_PYTHON names the interpreter): {}",
                e.lines().last().unwrap_or("")
            );
            None
        }
    }
}

fn databases() -> Option<(ModuleDb, ModuleDb)> {
    let paths = reference(&json!({"op": "paths"}))?;
    let load = |k: &str| timor::load(Path::new(paths[k].as_str().unwrap())).unwrap();
    Some((load("IMPROV"), load("geometric_primitive_modules")))
}

/// Seeded joint values inside the limits (a fixed linear congruential
/// sequence; unlimited joints draw from one turn).
fn joint_values(model: &Model, seed: u64, count: usize) -> Vec<Vec<f64>> {
    let mut s = seed;
    let mut next = || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            model
                .limits()
                .map(|(lo, hi)| {
                    let (lo, hi) = (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI));
                    lo + (hi - lo) * next()
                })
                .collect()
        })
        .collect()
}

fn check_robots(db: &ModuleDb, chains: &[&[&str]]) {
    let mut models = Vec::new();
    let mut qs = Vec::new();
    for (k, chain) in chains.iter().enumerate() {
        let ids: Vec<String> = chain.iter().map(ToString::to_string).collect();
        let c = TimorChain::parse(db, &ids.join(",")).unwrap();
        let m = Model::from_timor(&c).unwrap();
        qs.push(joint_values(&m, 17 + k as u64, 5));
        models.push(m);
    }
    let Some(reply) = reference(&json!({
        "op": "robots",
        "db": db.file,
        "chains": chains,
        "qs": qs,
    })) else {
        return;
    };
    for ((m, q), r) in models.iter().zip(&qs).zip(reply.as_array().unwrap()) {
        assert_eq!(m.dof(), r["dof"].as_u64().unwrap() as usize, "{}", m.id);
        let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
        let timor_names: Vec<&str> = r["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(names, timor_names, "{}", m.id);
        for (i, (lo, hi)) in m.limits().enumerate() {
            assert_eq!(lo, r["lower"][i].as_f64().unwrap());
            assert_eq!(hi, r["upper"][i].as_f64().unwrap());
        }
        for (k, q) in q.iter().enumerate() {
            let t = m.tool_pose(q).to_matrix();
            let mut worst: f64 = 0.0;
            for i in 0..4 {
                for j in 0..4 {
                    worst = worst.max((t[(i, j)] - r["tcp"][k][i][j].as_f64().unwrap()).abs());
                }
            }
            assert!(
                worst < 1e-9,
                "{} at {q:?}: tool pose off by {worst:e}",
                m.id
            );
            let mut jac = Matrix6xX::zeros(m.dof());
            m.jacobian(q, &mut jac);
            let mut worst: f64 = 0.0;
            for i in 0..6 {
                for j in 0..m.dof() {
                    worst =
                        worst.max((jac[(i, j)] - r["jacobian"][k][i][j].as_f64().unwrap()).abs());
                }
            }
            assert!(worst < 1e-9, "{} at {q:?}: Jacobian off by {worst:e}", m.id);
        }
    }
}

#[test]
fn improv_robots_equal_timors() {
    let Some((improv, _)) = databases() else {
        return;
    };
    check_robots(
        &improv,
        &[
            &["1", "21", "4", "22", "5", "23", "12"],
            &["1", "23", "14", "29", "15", "22", "101"],
            &["1", "22", "22", "13"],
            &["1", "29", "6", "21", "7", "8", "23", "16"],
        ],
    );
}

#[test]
fn geometric_primitive_robots_equal_timors() {
    let Some((_, geo)) = databases() else {
        return;
    };
    check_robots(
        &geo,
        &[
            &["base", "J2", "i_30", "J2", "l_15", "J2", "eef"],
            &["base", "J2", "l_45", "J2", "eef"],
            &["base", "J2", "eef"],
        ],
    );
}

#[test]
fn a_prismatic_joint_is_refused_by_name() {
    let Some((_, geo)) = databases() else {
        return;
    };
    let c = TimorChain::parse(&geo, "modules:base,J1,i_15,J2,eef").unwrap();
    match Model::from_timor(&c) {
        Err(Error::Unsupported { module, reason, .. }) => {
            assert_eq!(module, "J1");
            assert!(reason.contains("prismatic"), "{reason}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

fn check_space(db: &ModuleDb, s: SpaceSettings, expect: Option<u128>) {
    let space = Science2019::new(db, s).unwrap();
    let mut ours = Vec::new();
    let mut cursor = space.cursor();
    while let Some(seq) = cursor.next() {
        ours.push(
            seq.iter()
                .map(|&i| db.modules[i].id.clone())
                .collect::<Vec<_>>(),
        );
    }
    assert_eq!(ours.len() as u128, space.count(), "walk and count agree");
    if let Some(n) = expect {
        assert_eq!(space.count(), n, "{s:?}");
    }
    let Some(reply) = reference(&json!({
        "op": "space",
        "db": db.file,
        "list": true,
        "settings": {
            "min_dof": s.min_dof, "max_dof": s.max_dof,
            "min_links_between": s.min_links_between, "max_links_between": s.max_links_between,
            "max_links_before": s.max_links_before, "max_links_after": s.max_links_after,
        },
    })) else {
        return;
    };
    assert_eq!(
        reply["count"].as_u64().unwrap() as u128,
        space.count(),
        "{s:?}"
    );
    let theirs: Vec<Vec<String>> = serde_json::from_value(reply["assemblies"].clone()).unwrap();
    assert_eq!(ours.len(), theirs.len(), "{s:?}");
    // The same assemblies in the same order (so the same set).
    for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        assert_eq!(a, b, "assembly {k} of {s:?}");
    }
}

fn settings(min_dof: usize, max_dof: usize, between: usize) -> SpaceSettings {
    SpaceSettings {
        min_dof,
        max_dof,
        max_links_between: between,
        ..SpaceSettings::default()
    }
}

#[test]
fn science2019_spaces_equal_timors() {
    let Some((improv, geo)) = databases() else {
        return;
    };
    // The figures the issue quotes from Timor 1.1.1.
    check_space(&improv, settings(6, 6, 1), Some(16_384));
    check_space(&geo, settings(3, 3, 1), Some(392));
    check_space(&geo, settings(3, 3, 2), Some(14_792));
    // Links before the first joint and after the last, joint-less chains,
    // a minimum of links, mixed DoF.
    check_space(
        &geo,
        SpaceSettings {
            min_dof: 0,
            max_dof: 2,
            min_links_between: 0,
            max_links_between: 1,
            max_links_before: 1,
            max_links_after: 1,
        },
        None,
    );
    check_space(
        &improv,
        SpaceSettings {
            min_dof: 2,
            max_dof: 4,
            min_links_between: 1,
            max_links_between: 1,
            max_links_before: 1,
            max_links_after: 1,
        },
        None,
    );
}

#[test]
fn a_hand_written_database_gives_timors_robots() {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/timor/good/modules.json");
    let db = timor::load(&file).unwrap();
    check_robots(
        &db,
        &[&["base", "R", "L", "R", "E"], &["base", "R", "R", "E"]],
    );
}
