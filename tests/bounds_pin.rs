//! `mrr bounds`'s proven joint bounds against an independent library:
//! pinocchio builds the assembly from the URDF `mrr urdf` writes, and
//! `scripts/break-bounds-pin.py` climbs from seeded random starts toward
//! every joint's extremes of inertia, gravity torque, coupling torque and
//! disturbance over the region the bounds file covers (the joint ranges,
//! payloads from 0 to the file's, the motion box widened by the default
//! error tube). No value may pass its bound, every joint's tightness is
//! reported, and the figures that are catalog arithmetic (friction with
//! its spread, stiffness, ratio, motor inertia, torque limit) equal the
//! catalog's YAML. A checker that cannot fail is no check: a file with a
//! bound cut below what the search reaches, and a friction below the
//! catalog's, must fail it.
//!
//! pinocchio (PyPI `pin`, pinned) and PyYAML are installed by `.ci/run`;
//! without them the test says so and skips, except under CI.

use crate::common::mrr;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrr-bounds-pin-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `mrr bounds` with the default tube and the trials' friction spread,
/// and `mrr urdf`, of `assembly` into `dir`: the two files' paths.
fn inputs(dir: &Path, assembly: &str) -> (PathBuf, PathBuf) {
    let (code, json, err) = mrr(&[
        "bounds",
        "--assembly",
        assembly,
        "--tube",
        "default",
        "--friction-spread",
        "0.1",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{assembly}: {err}");
    let bounds = dir.join(format!("{assembly}.json"));
    std::fs::write(&bounds, json).unwrap();
    let urdf = dir.join(format!("{assembly}.urdf"));
    let (code, out, err) = mrr(&["urdf", "--assembly", assembly, "-o", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{assembly}: {err}{out}");
    (bounds, urdf)
}

/// Run the script on a bounds file and a URDF with `starts` random starts
/// per joint and quantity: its exit code and report.
fn break_bounds(bounds: &Path, urdf: &Path, starts: usize) -> (i32, Value) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/break-bounds-pin.py");
    let out = Command::new("python3")
        .arg(script)
        .args([bounds, urdf])
        .args(["--starts", &starts.to_string()])
        .output()
        .expect("run python3");
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Value = serde_json::from_str(&text).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: {text}{}",
            bounds.display(),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap_or(-1), v)
}

#[test]
fn no_pinocchio_climb_passes_a_bound_of_puma6_or_esi_config1() {
    if !crate::common::have_pinocchio("the bound-breaking check") {
        return;
    }
    let dir = temp("climb");
    // puma6's terms depend on up to six angles: more starts than the
    // four-joint arm's. From 24 on, 64 find no more (about 8 s and 3 s
    // of python on one core).
    for (assembly, dof, starts) in [("puma6", 6, 24), ("esi-config1", 4, 16)] {
        let (bounds, urdf) = inputs(&dir, assembly);
        let (code, v) = break_bounds(&bounds, &urdf, starts);
        eprintln!(
            "{assembly}: {} evaluations in {} s, tightness {:?}",
            v["evaluations"],
            v["seconds"],
            v["joints"]
                .as_array()
                .unwrap()
                .iter()
                .map(|j| j["tightness"].as_f64())
                .collect::<Vec<_>>()
        );
        assert_eq!(
            code, 0,
            "{assembly}: a bound broke: {}\ncatalog: {}",
            v["broken"], v["catalog"]
        );
        assert_eq!(v["ok"], true, "{assembly}: {v}");
        let joints = v["joints"].as_array().unwrap();
        assert_eq!(joints.len(), dof, "{assembly}");
        for j in joints {
            let t = j["tightness"].as_f64();
            assert!(
                t.is_some_and(|t| t > 0.0 && t <= 1.0 + 1e-9),
                "{assembly} {}: tightness {t:?}",
                j["joint"]
            );
        }
        assert!(v["catalog"]["checked"].as_u64().unwrap() >= 10 * dof as u64);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_pinocchio_check_fails_a_bound_cut_below_its_extreme() {
    if !crate::common::have_pinocchio("the bound-breaking check") {
        return;
    }
    let dir = temp("cut");
    let (bounds, urdf) = inputs(&dir, "esi-config1");
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&bounds).unwrap()).unwrap();
    // The shoulder's gravity bound cut by a tenth (its tightness is near
    // 1), and its link friction's Coulomb level below the catalog's.
    let j2 = &mut doc["joints"][1];
    let g = j2["gravity"].as_f64().unwrap();
    j2["gravity"] = (0.9 * g).into();
    let f = j2["friction"]["coulomb"].as_f64().unwrap();
    j2["friction"]["coulomb"] = (0.5 * f).into();
    std::fs::write(&bounds, doc.to_string()).unwrap();
    let (code, v) = break_bounds(&bounds, &urdf, 1);
    assert_eq!(code, 1, "{v}");
    let broken = v["broken"].as_array().unwrap();
    assert!(
        broken
            .iter()
            .any(|b| b["joint"] == "j2" && b["quantity"] == "gravity"),
        "{broken:?}"
    );
    let problems = v["catalog"]["problems"].as_array().unwrap();
    assert!(
        problems.len() == 1 && problems[0].as_str().unwrap().contains("friction.coulomb"),
        "{problems:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
