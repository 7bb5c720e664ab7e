//! Timor module databases: a hand-written database read field by field,
//! and one bad database per kind of mistake, each reported with its file,
//! line and field.

use mrr_catalog::timor::{self, Gender, GeometryShape, JointType};
use mrr_catalog::{Error, Problem};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/timor")
}

#[test]
fn every_field_of_a_database_is_read() {
    let db = timor::load(&fixtures().join("good/modules.json")).unwrap();
    assert_eq!(db.name, "good");
    assert_eq!(db.ignore_collisions.as_deref(), Some("rigid_via_joint"));
    let ids: Vec<&str> = db.modules.iter().map(|m| m.id.as_str()).collect();
    assert_eq!(ids, ["base", "R", "P", "L", "E"]);

    let base = db.module("base").unwrap();
    assert_eq!(base.name, "Base");
    assert_eq!(base.cost, 1.5);
    assert_eq!(base.date, "2026-12-22");
    assert_eq!(base.author, ["mrr"]);
    assert_eq!(base.email, ["mrr@example.org"]);
    assert_eq!(base.affiliation, ["mrr"]);
    let b = &base.bodies[0];
    assert_eq!((b.id.as_str(), b.mass), ("base_body", 2.0));
    assert_eq!(b.inertia[(2, 2)], 0.02);
    assert_eq!(b.r_com.z, 0.05);
    assert_eq!(
        b.collision[0].shape,
        GeometryShape::Box {
            x: 0.2,
            y: 0.2,
            z: 0.1
        }
    );
    assert_eq!(b.collision[0].pose[(2, 3)], 0.05);
    let floor = &b.connectors[0];
    assert_eq!(
        (floor.gender, floor.kind.as_str(), floor.size.len()),
        (Gender::Female, "base", 0)
    );
    assert_eq!(floor.pose[(1, 1)], -1.0);
    let out = &b.connectors[1];
    assert_eq!(
        (out.gender, out.kind.as_str(), out.size.as_slice()),
        (Gender::Male, "flange", &[0.05][..])
    );
    assert_eq!(out.pose[(2, 3)], 0.1);

    let r = db.module("R").unwrap();
    assert_eq!(r.dof(), 1);
    assert_eq!(
        r.bodies[0].collision[0].shape,
        GeometryShape::Cylinder { r: 0.05, z: 0.08 }
    );
    assert_eq!(
        r.bodies[1].collision[0].shape,
        GeometryShape::Sphere { r: 0.03 }
    );
    match &r.bodies[1].visual[0].shape {
        GeometryShape::Mesh { file, path, scale } => {
            assert_eq!(file, Path::new("meshes/cube.stl"));
            assert!(path.is_file(), "resolved against the database's folder");
            assert_eq!(*scale, [0.001; 3]);
        }
        other => panic!("{other:?}"),
    }
    let j = &r.joints[0];
    assert_eq!((j.id.as_str(), j.kind), ("R_joint", JointType::Revolute));
    assert_eq!((j.parent, j.child), (0, 1));
    assert_eq!(j.parent_pose[(2, 3)], 0.08);
    assert_eq!(j.child_pose, nalgebra::Matrix4::identity());
    assert_eq!((j.lower, j.upper), (-2.5, 2.5));
    assert_eq!((j.peak_torque, j.velocity), (40.0, 2.0));
    assert_eq!(j.acceleration, f64::INFINITY, "Python's bare Infinity");
    assert_eq!(j.gear_ratio, 100.0);
    assert_eq!(j.motor_inertia, 1.2e-5);
    assert_eq!((j.friction_coulomb, j.friction_viscous), (0.5, 1.5));

    let p = db.module("P").unwrap();
    assert_eq!(p.joints[0].kind, JointType::Prismatic);
    assert_eq!((p.joints[0].lower, p.joints[0].upper), (0.0, 0.1));
    assert_eq!(p.joints[0].peak_torque, f64::INFINITY);
    // Defaults where a joint leaves them out, as Timor's.
    assert_eq!(p.joints[0].gear_ratio, 1.0);
    assert_eq!(p.joints[0].friction_viscous, 0.0);

    // Connectors mate on equal type and size and opposite genders.
    let l = db.module("L").unwrap();
    let e = db.module("E").unwrap();
    assert!(out.mates(&r.bodies[0].connectors[0]));
    assert!(!out.mates(out), "same gender");
    assert!(!out.mates(floor), "other type");
    assert!(l.can_connect(e) && !base.can_connect(base));
}

#[test]
fn a_database_or_its_folder_is_told_from_yaml_by_content() {
    let dir = fixtures().join("good");
    assert_eq!(timor::locate(&dir), Some(dir.join("modules.json")));
    let cat = mrr_catalog::load_path(&dir).unwrap();
    assert_eq!(cat.timor.unwrap().modules.len(), 5);
    let yaml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modules-catalog");
    assert_eq!(timor::locate(&yaml), None);
    assert!(mrr_catalog::load_path(&yaml).unwrap().timor.is_none());
}

/// The line of the first line at or after `anchor` that holds `marker`,
/// plus `offset`.
fn line_of(text: &str, anchor: &str, marker: &str, offset: isize) -> usize {
    let start = text.lines().position(|l| l.contains(anchor)).unwrap();
    let at = text
        .lines()
        .enumerate()
        .skip(start)
        .find(|(_, l)| l.contains(marker))
        .unwrap()
        .0;
    (at as isize + 1 + offset) as usize
}

#[test]
fn each_kind_of_mistake_is_reported_with_file_line_and_field() {
    // (fixture, field, message part, anchor, marker, line offset)
    let cases: &[(&str, &str, &str, &str, &str, isize)] = &[
        ("syntax", "", "expected a member name", "gearRatio", ",,", 0),
        (
            "unknown_field",
            "modules[3].bodies[0].colour",
            "unknown field `colour`",
            "",
            "\"colour\"",
            0,
        ),
        (
            "missing_field",
            "modules[3].bodies[0]",
            "missing field `mass`",
            "\"ID\": \"L_body\"",
            "\"ID\": \"L_body\"",
            -1,
        ),
        (
            "wrong_type",
            "modules[3].bodies[0].mass",
            "expected a number, found a string",
            "",
            "\"heavy\"",
            0,
        ),
        (
            "negative",
            "modules[3].bodies[0].mass",
            "must not be negative",
            "",
            "-0.8",
            0,
        ),
        (
            "not_finite",
            "modules[3].bodies[0].r_com[2]",
            "not a finite number",
            "",
            "NaN",
            0,
        ),
        (
            "not_rigid",
            "modules[3].bodies[0].connectors[1].pose",
            "not a rigid transform",
            "\"ID\": \"L_out\"",
            "\"pose\"",
            0,
        ),
        (
            "inertia",
            "modules[3].bodies[0].inertia",
            "symmetric and positive semi-definite",
            "\"ID\": \"L_body\"",
            "\"inertia\"",
            0,
        ),
        (
            "unknown_body",
            "modules[1].joints[0].child",
            "no body `R_nothing`",
            "",
            "R_nothing",
            0,
        ),
        (
            "gender",
            "modules[3].bodies[0].connectors[0].gender",
            "`x` is not `f`, `m` or `h`",
            "\"ID\": \"L_in\"",
            "\"gender\"",
            0,
        ),
        (
            "joint_type",
            "modules[1].joints[0].type",
            "`spherical` is not",
            "",
            "spherical",
            0,
        ),
        (
            "mesh_missing",
            "modules[1].bodies[1].visual[0].parameters.file",
            "none.stl` not found",
            "",
            "none.stl",
            0,
        ),
        (
            "empty_range",
            "modules[1].joints[0].limits",
            "range [3, 2.5] is empty",
            "\"ID\": \"R_joint\"",
            "\"limits\"",
            0,
        ),
        (
            "geometry_type",
            "modules[3].bodies[0].collision[0].type",
            "`cone` is not",
            "",
            "\"cone\"",
            0,
        ),
        (
            "duplicate_module",
            "modules[5]",
            "module `L` is defined twice",
            "\"ID\": \"L_body_2\"",
            "\"ID\": \"L_body_2\"",
            -18,
        ),
    ];
    for &(name, field, message, anchor, marker, offset) in cases {
        let file = fixtures().join(format!("bad/{name}.json"));
        let text = std::fs::read_to_string(&file).unwrap();
        let err = timor::load(&file).unwrap_err();
        let Error::Invalid { diagnostics } = &err else {
            panic!("{name}: {err}")
        };
        assert_eq!(diagnostics.len(), 1, "{name}: one problem, got {err}");
        let d = &diagnostics[0];
        assert_eq!(d.source.file, file, "{name}");
        assert_eq!(d.source.field, field, "{name}: {d}");
        assert!(d.to_string().contains(message), "{name}: {d}");
        let line = line_of(&text, anchor, marker, offset);
        assert_eq!(d.source.line, line, "{name}: {d}");
        assert!(d.source.column > 0, "{name}");
    }
}

#[test]
fn every_problem_of_a_file_is_reported_at_once() {
    let err = timor::load(&fixtures().join("bad/several.json")).unwrap_err();
    let fields: Vec<&str> = err
        .diagnostics()
        .iter()
        .map(|d| d.source.field.as_str())
        .collect();
    assert_eq!(
        fields,
        [
            "modules[0].bodies[0].connectors[1].gender",
            "modules[1].joints[0].limits.velocity",
            "modules[3].bodies[0].mass",
        ]
    );
    assert!(matches!(
        err.diagnostics()[1].problem,
        Problem::NotPositive { value } if value == -2.0
    ));
}

#[test]
fn any_text_is_read_without_panic() {
    let good = std::fs::read_to_string(fixtures().join("good/modules.json")).unwrap();
    let file = fixtures().join("good/modules.json");
    // Every prefix of a database, and every single-byte change at a
    // stride through it: an error or a database, never a panic.
    for cut in (0..good.len()).step_by(97) {
        let _ = timor::load_text(&file, &good[..cut]);
    }
    let bytes = good.as_bytes();
    for (i, b) in [b'{', b']', b'"', b'-', b'I', b'9', b' ', b',']
        .iter()
        .enumerate()
    {
        for at in (i * 13..bytes.len()).step_by(211) {
            let mut v = bytes.to_vec();
            v[at] = *b;
            if let Ok(s) = String::from_utf8(v) {
                let _ = timor::load_text(&file, &s);
            }
        }
    }
}
