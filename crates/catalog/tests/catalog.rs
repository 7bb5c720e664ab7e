//! The shipped catalog: every file is embedded and loads; its figures are
//! the thesis's tables; the loader never panics, whatever the bytes.

use mrr_catalog::{EMBEDDED, Role, embedded, load_dir, load_sources};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn shipped_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modules-catalog")
}

#[test]
fn every_shipped_file_is_embedded_and_loads() {
    let mut on_disk: Vec<(String, String)> = std::fs::read_dir(shipped_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml" || e == "yml"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    on_disk.sort();
    let mut embedded_files: Vec<(String, String)> = EMBEDDED
        .iter()
        .map(|(n, t)| ((*n).to_owned(), (*t).to_owned()))
        .collect();
    embedded_files.sort();
    assert_eq!(
        on_disk, embedded_files,
        "modules-catalog/ and the embedded list must hold the same files"
    );
    let from_disk = load_dir(&shipped_dir()).unwrap_or_else(|e| panic!("{e}"));
    let built_in = embedded().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        from_disk.modules.keys().collect::<Vec<_>>(),
        built_in.modules.keys().collect::<Vec<_>>()
    );
    assert_eq!(from_disk.layouts.len(), built_in.layouts.len());
    for (name, m) in &built_in.modules {
        assert_eq!(
            from_disk.modules[name].ports,
            m.ports
                .iter()
                .map(|p| {
                    let mut p = p.clone();
                    p.source = from_disk.modules[name]
                        .port(&p.name)
                        .unwrap()
                        .source
                        .clone();
                    p
                })
                .collect::<Vec<_>>()
        );
    }
}

/// Tables 2.1, 2.3 and 2.5, a row per joint: motor rated torque (N m),
/// speed (rpm) and power (W); drive model, max input speed (rpm), rated
/// torque (N m) and inertia (kg m^2); output torque (N m) and speed (rpm);
/// rotational and pivotal mass (kg); housing radius and length (m).
type JointRow = (
    &'static str,
    f64,
    f64,
    f64,
    &'static str,
    f64,
    f64,
    f64,
    f64,
    f64,
    f64,
    f64,
    f64,
    f64,
);
#[rustfmt::skip]
const THESIS_JOINTS: [JointRow; 3] = [
    ("small", 0.81, 3500.0, 300.0, "CSF-32-100", 4800.0, 137.0, 1.72e-4, 81.0, 35.0, 10.5, 12.5, 0.060, 0.210),
    ("medium", 1.96, 3000.0, 620.0, "CSF-40-100", 4000.0, 265.0, 4.59e-4, 196.0, 30.0, 16.0, 18.0, 0.085, 0.300),
    ("large", 4.08, 2500.0, 1070.0, "CSF-50-100", 3500.0, 696.0, 27.9e-4, 408.0, 25.0, 23.0, 25.0, 0.100, 0.400),
];

/// Tables 2.1, 2.3 and 2.5: the output ratings are the motor's through the
/// 100:1 drive (0.81 N m x 100 = 81 N m, 3500 rpm / 100 = 35 rpm, ...), and
/// the figures are the printed ones.
#[test]
fn thesis_joints_carry_the_published_figures() {
    let cat = embedded().unwrap();
    let rpm = std::f64::consts::PI / 30.0;
    for (name, mt, ms, mp, hd, hs, ht, hi, ot, os, mr, mpiv, r, l) in THESIS_JOINTS {
        let m = cat.module(name).unwrap();
        assert_eq!(m.role, Role::Joint);
        let j = m.joint.as_ref().unwrap();
        assert_eq!((j.motor.rated_torque, j.motor.rated_power), (mt, mp));
        assert!((j.motor.rated_speed - ms * rpm).abs() < 1e-12);
        assert_eq!(j.drive.model, hd);
        assert_eq!(
            (j.drive.ratio, j.drive.rated_torque, j.drive.inertia),
            (100.0, ht, hi)
        );
        assert!((j.drive.max_input_speed - hs * rpm).abs() < 1e-12);
        assert_eq!(j.output.rated_torque, ot);
        assert!((j.output.rated_torque - j.motor.rated_torque * j.drive.ratio).abs() < 1e-9);
        assert!((j.output.rated_speed - os * rpm).abs() < 1e-12);
        assert!((j.output.rated_speed - j.motor.rated_speed / j.drive.ratio).abs() < 1e-12);
        assert_eq!((j.mass_rotational, j.mass_pivotal), (Some(mr), Some(mpiv)));
        assert!((m.envelope.length() - l).abs() < 1e-12);
        assert!(
            matches!(m.envelope, mrr_catalog::Shape::Cylinder { radius, .. } if (radius - r).abs() < 1e-12)
        );
        assert_eq!(m.ports.len(), 4);
        let ranges: Vec<_> = m
            .ports
            .iter()
            .filter_map(|p| p.range)
            .map(|(a, b)| (b - a).to_degrees().round())
            .collect();
        assert_eq!(ranges, [360.0, 130.0]);
    }
    let csf32 = &cat.module("small").unwrap().joint.as_ref().unwrap().drive;
    assert_eq!((csf32.k1, csf32.k3), (4.0e4, 2.5e4));
    // Section 3.2.2's K_ld = 0.226 and K_ls = 0.0187 are motor-current
    // (input-side) torques; the catalog holds them at the output, x N.
    let n = csf32.ratio;
    assert!((csf32.viscous_friction - 0.226 * n).abs() < 1e-12);
    assert!((csf32.coulomb_friction - 0.0187 * n).abs() < 1e-12);
}

#[test]
fn esi_joints_carry_tables_5_1_and_5_2() {
    let cat = embedded().unwrap();
    for (name, ratio, torque, offset) in [
        ("esi_j1", 160.0, 119.84, 0.200),
        ("esi_j2", 160.0, 334.4, 0.110),
        ("esi_j3", 100.0, 46.7, 0.110),
        ("esi_j4", 100.0, 4.17, 0.110),
    ] {
        let m = cat.module(name).unwrap();
        let j = m.joint.as_ref().unwrap();
        assert_eq!((j.drive.ratio, j.output.rated_torque), (ratio, torque));
        let z_in = m.port("in_radial").unwrap().frame.translation.vector.z;
        let z_out = m.port("out_radial").unwrap().frame.translation.vector.z;
        assert!(
            (z_out - z_in - offset).abs() < 1e-12,
            "{name}: link offset d of table 5.1"
        );
        let (lo, hi) = m.port("out_radial").unwrap().range.unwrap();
        assert!(((hi - lo).to_degrees() - 340.0).abs() < 1e-9);
    }
    assert!((cat.module("esi_link").unwrap().envelope.length() - 0.430).abs() < 1e-12);
}

#[test]
fn comment_only_and_empty_files_are_empty_catalogs() {
    for text in ["", "# nothing here\n", "---\n# nothing\n"] {
        let c = load_sources(&[("x.yaml".into(), text.into())]).unwrap();
        assert!(c.modules.is_empty());
    }
}

#[test]
fn a_name_defined_twice_is_reported_with_both_places() {
    let text = EMBEDDED
        .iter()
        .find(|(n, _)| *n == "interfaces.yaml")
        .unwrap()
        .1;
    let e = load_sources(&[
        ("a.yaml".into(), text.into()),
        ("b.yaml".into(), text.into()),
    ])
    .unwrap_err();
    let d = e.diagnostics();
    assert_eq!(d.len(), 4, "{e}");
    assert!(
        d[0].to_string().starts_with("b.yaml:") && d[0].to_string().contains("first at a.yaml:"),
        "{e}"
    );
}

fn shipped_text(i: usize) -> &'static str {
    EMBEDDED[i % EMBEDDED.len()].1
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let _ = load_sources(&[("fuzz.yaml".into(), text)]);
    }

    #[test]
    fn arbitrary_edits_of_shipped_files_never_panic(
        file in 0usize..6,
        at in 0usize..20_000,
        cut in 0usize..40,
        insert in "[ -~\n\t]{0,12}",
    ) {
        let text = shipped_text(file);
        let mut s: Vec<char> = text.chars().collect();
        let at = at % (s.len() + 1);
        let end = (at + cut).min(s.len());
        s.splice(at..end, insert.chars());
        let edited: String = s.into_iter().collect();
        let all: Vec<(PathBuf, String)> = EMBEDDED
            .iter()
            .enumerate()
            .map(|(i, (n, t))| (PathBuf::from(*n), if i == file % EMBEDDED.len() { edited.clone() } else { (*t).to_owned() }))
            .collect();
        let _ = load_sources(&all);
    }

    #[test]
    fn numbers_replaced_by_any_token_never_panic(
        file in 0usize..6,
        nth in 0usize..400,
        token in prop_oneof![Just(".nan".to_owned()), Just("-.inf".to_owned()), Just("-1".to_owned()), Just("0".to_owned()), Just("1e999".to_owned()), Just("[]".to_owned()), Just("{}".to_owned()), Just("~".to_owned()), "[a-z]{1,5}"],
    ) {
        let text = shipped_text(file);
        let spots: Vec<usize> = text.match_indices(|c: char| c.is_ascii_digit()).map(|(i, _)| i).collect();
        prop_assume!(!spots.is_empty());
        let i = spots[nth % spots.len()];
        let edited = format!("{}{}{}", &text[..i], token, &text[i + 1..]);
        let _ = load_sources(&[("edit.yaml".into(), edited)]);
    }
}

/// The minimal good fixture with `tasks` (a file's text) beside it.
fn with_tasks(tasks: &str) -> Result<mrr_catalog::Catalog, mrr_catalog::Error> {
    let mini = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/good/mini.yaml"),
    )
    .unwrap();
    mrr_catalog::load_sources(&[
        ("mini.yaml".into(), mini),
        ("tasks.yaml".into(), tasks.into()),
    ])
}

/// A task's payload and base mountings: millimetres and degrees in, SI
/// and a rigid frame out (URDF's roll-pitch-yaw); a repeated base name and
/// a non-finite angle reported together, each at its line.
#[test]
fn task_payloads_and_bases_are_read_and_checked() {
    let task = "tasks:\n  reach:\n    payload_kg: 4.5\n    bases:\n      - {name: floor, position_mm: [0, 0, 0]}\n      - {name: wall, position_mm: [100, 0, 500], rpy_deg: [90, 0, 0]}\n    points:\n      - {name: p, position_mm: [300, 0, 200]}\n";
    let cat = with_tasks(task).unwrap();
    let t = &cat.tasks["reach"];
    assert_eq!(t.payload_kg, Some(4.5));
    assert_eq!(t.bases.len(), 2);
    let wall = &t.bases[1].pose;
    assert!((wall.translation.vector - nalgebra::Vector3::new(0.1, 0.0, 0.5)).norm() < 1e-15);
    // Roll 90 deg: the base's z axis lies along the task frame's -y.
    let z = wall.rotation * nalgebra::Vector3::z();
    assert!(
        (z - nalgebra::Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-15,
        "{z}"
    );
    let bad = task
        .replace("name: wall", "name: floor")
        .replace("rpy_deg: [90, 0, 0]", "rpy_deg: [90, .inf, 0]");
    let err = with_tasks(&bad).unwrap_err();
    let d = err.diagnostics();
    assert_eq!(d.len(), 2, "{err}");
    assert!(
        d.iter()
            .any(|x| x.source.field == "tasks.reach.bases[1].name" && x.source.line == 6)
    );
    assert!(
        d.iter()
            .any(|x| x.source.field == "tasks.reach.bases[1].rpy_deg[1]" && x.source.line == 6)
    );
}

/// A task's obstacles: a shape and a frame in millimetres and degrees in,
/// SI out; a repeated obstacle name and a bad size reported together, each
/// at its line.
#[test]
fn task_obstacles_are_read_and_checked() {
    let task = "tasks:\n  reach:\n    obstacles:\n      - {name: post, shape: {cylinder: {diameter_mm: 100, length_mm: 800}}, position_mm: [300, 200, 400], rpy_deg: [0, 90, 0]}\n      - {name: shelf, shape: {box: {size_mm: [400, 800, 30]}}, position_mm: [700, 0, 1300]}\n    points:\n      - {name: p, position_mm: [300, 0, 200]}\n";
    let cat = with_tasks(task).unwrap();
    let o = &cat.tasks["reach"].obstacles;
    assert_eq!(o.len(), 2);
    assert_eq!(
        o[0].shape,
        mrr_catalog::Shape::Cylinder {
            radius: 0.05,
            length: 0.8
        }
    );
    // Pitch 90 deg: the post's axis (its z) along the task frame's x.
    let z = o[0].pose.rotation * nalgebra::Vector3::z();
    assert!((z - nalgebra::Vector3::x()).norm() < 1e-15, "{z}");
    assert!((o[1].pose.translation.vector - nalgebra::Vector3::new(0.7, 0.0, 1.3)).norm() < 1e-15);
    let bad = task
        .replace("name: shelf", "name: post")
        .replace("diameter_mm: 100", "diameter_mm: -100");
    let err = with_tasks(&bad).unwrap_err();
    let d = err.diagnostics();
    assert_eq!(d.len(), 2, "{err}");
    assert!(
        d.iter()
            .any(|x| x.source.field == "tasks.reach.obstacles[1].name" && x.source.line == 5)
    );
    assert!(d.iter().any(|x| {
        x.source.field == "tasks.reach.obstacles[0].shape.cylinder.diameter_mm"
            && x.source.line == 4
    }));
}

/// A task point's tool axis and tolerance: millimetres and degrees in, SI
/// out, the defaults where none is given; an axis that is not a unit
/// vector and a tolerance that is not positive reported together.
#[test]
fn task_point_axes_and_tolerances_are_read_and_checked() {
    let task = "tasks:\n  reach:\n    points:\n      - {name: p, position_mm: [300, 0, 200], axis: [0, 0, -1], tolerance: {position_mm: 0.5, angle_deg: 2}}\n      - {name: q, position_mm: [300, 0, 200]}\n";
    let cat = with_tasks(task).unwrap();
    let pts = &cat.tasks["reach"].points;
    assert_eq!(pts[0].axis, Some(nalgebra::Vector3::new(0.0, 0.0, -1.0)));
    assert!((pts[0].tolerance.position - 5e-4).abs() < 1e-15);
    assert!((pts[0].tolerance.angle - 2f64.to_radians()).abs() < 1e-15);
    assert_eq!(pts[1].axis, None);
    assert_eq!(pts[1].tolerance, mrr_catalog::Tolerance::DEFAULT);
    let bad = "tasks:\n  reach:\n    points:\n      - {name: p, position_mm: [300, 0, 200], axis: [0, 0, -2], tolerance: {position_mm: 0, angle_deg: 2}}\n";
    let err = with_tasks(bad).unwrap_err().to_string();
    assert!(err.contains("tasks.reach.points[0].axis"), "{err}");
    assert!(err.contains("is not a unit vector"), "{err}");
    assert!(
        err.contains("tasks.reach.points[0].tolerance.position_mm"),
        "{err}"
    );
    // The shipped tasks: back-seat's screws by position, back-seat-driven's
    // from above.
    let shipped = mrr_catalog::embedded().unwrap();
    for p in &shipped.tasks["back-seat"].points {
        assert_eq!((p.axis, p.tolerance.position), (None, 5e-4));
    }
    for p in &shipped.tasks["back-seat-driven"].points {
        assert_eq!(p.axis, Some(-nalgebra::Vector3::z()));
    }
}
