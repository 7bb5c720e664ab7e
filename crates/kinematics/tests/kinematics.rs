//! Kinematics against independent truths: DH FK against frame FK, the
//! Jacobian against finite differences, the PUMA table, catalog masses.

use mrr_assembly::{Enumeration, resolve};
use mrr_catalog::Catalog;
use mrr_kinematics::{DhTable, IkOptions, Model, Pose};
use nalgebra::{Matrix3, Matrix6xX, Vector3};
use proptest::prelude::*;
use std::sync::OnceLock;

fn catalog() -> &'static Catalog {
    static C: OnceLock<Catalog> = OnceLock::new();
    C.get_or_init(|| mrr_catalog::embedded().expect("shipped catalog is valid"))
}

/// Every model the property tests run on: all 64 thesis assemblies and the
/// named ones.
fn models() -> &'static Vec<Model> {
    static M: OnceLock<Vec<Model>> = OnceLock::new();
    M.get_or_init(|| {
        let cat = catalog();
        let mut v: Vec<Model> = Enumeration::new(cat, "thesis")
            .unwrap()
            .iter()
            .map(|a| Model::new(&a.unwrap()).unwrap())
            .collect();
        for name in ["puma", "scara", "puma6", "esi-config1", "esi-config2"] {
            v.push(Model::new(&resolve(cat, name).unwrap()).unwrap());
        }
        v
    })
}

fn within_limits(m: &Model, unit: &[f64]) -> Vec<f64> {
    m.limits()
        .zip(unit)
        .map(|((lo, hi), u)| lo + (hi - lo) * u)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn dh_fk_equals_frame_fk(which in 0usize..69, unit in proptest::collection::vec(0.0f64..1.0, 6)) {
        let m = &models()[which];
        let q = within_limits(m, &unit[..m.dof()]);
        let direct = m.tool_pose(&q);
        let std = DhTable::standard(m);
        prop_assert!(std.fk(&q).max_diff(&direct) < 1e-9, "{}: standard DH differs", m.id);
        let modified = std.to_modified();
        prop_assert!(modified.fk(&q).max_diff(&direct) < 1e-9, "{}: modified DH differs", m.id);
    }

    #[test]
    fn jacobian_equals_finite_differences(which in 0usize..69, unit in proptest::collection::vec(0.0f64..1.0, 6)) {
        let m = &models()[which];
        let n = m.dof();
        let q = within_limits(m, &unit[..n]);
        let mut j = Matrix6xX::zeros(n);
        let tool = m.jacobian(&q, &mut j);
        prop_assert!(tool.max_diff(&m.tool_pose(&q)) < 1e-12);
        let h = 1e-6;
        for i in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let (tp, tm) = (m.tool_pose(&qp), m.tool_pose(&qm));
            let v = (tp.pos - tm.pos) / (2.0 * h);
            // omega^ = dR/dq R^T
            let w: Matrix3<f64> = (tp.rot - tm.rot) / (2.0 * h) * tool.rot.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            for k in 0..3 {
                prop_assert!((j[(k, i)] - v[k]).abs() < 1e-6, "{} linear row {k} col {i}", m.id);
                prop_assert!((j[(k + 3, i)] - omega[k]).abs() < 1e-6, "{} angular row {k} col {i}", m.id);
            }
        }
    }
}

#[test]
fn body_frames_match_tool_pose_and_part_poses() {
    let m = &models()[64];
    let q = [0.2, -0.3, 0.4];
    let mut frames = vec![Pose::IDENTITY; m.dof()];
    let tool = m.body_frames(&q, &mut frames);
    assert!(tool.max_diff(&m.tool_pose(&q)) < 1e-15);
    let mut parts = vec![Pose::IDENTITY; m.parts.len()];
    m.part_poses(&q, &mut frames, &mut parts);
    let tcp = m.part("tcp").unwrap();
    assert!(parts[tcp].max_diff(&tool) < 1e-12);
}

/// Figure 2.8's standard PUMA table, first three rows, with the l_b - l_d
/// offset of link 3 removed (figure 2.9) and our link lengths: d1 the
/// shoulder height, a2 the upper arm, a3 = d3 = 0 because the forearm of a
/// zero-offset pivotal joint crosses the elbow axis. DH is unique up to the
/// sign of each x axis where axes intersect, which flips alpha_i and shifts
/// theta_offset; so we compare a and d exactly, |alpha|, and the whole
/// kinematics: FK of our table equals FK of the PUMA table with joint offsets.
#[test]
fn puma_dh_equals_the_puma_table_without_the_offset() {
    let cat = catalog();
    let m = Model::new(&resolve(cat, "puma").unwrap()).unwrap();
    let dh = DhTable::standard(&m);
    // Our link lengths, from the catalog geometry (links.yaml explains them).
    let h = 0.030 + 0.400 + 0.250 + 0.085;
    let a2 = 0.100 + 0.460 + 0.060;
    let puma = [(0.0, 90f64, h), (a2, 0.0, 0.0), (0.0, -90.0, 0.0)];
    for (row, (a, alpha, d)) in dh.rows.iter().zip(puma) {
        assert!((row.a - a).abs() < 1e-12, "a {} vs {a}", row.a);
        assert!((row.d - d).abs() < 1e-12, "d {} vs {d}", row.d);
        assert!((row.alpha.abs().to_degrees() - alpha.abs()).abs() < 1e-9);
    }
    let reference = DhTable {
        convention: mrr_kinematics::Convention::Standard,
        rows: puma
            .iter()
            .map(|&(a, alpha, d)| mrr_kinematics::DhRow {
                a,
                alpha: alpha.to_radians(),
                d,
                theta_offset: 0.0,
            })
            .collect(),
        // DH frame 0 is free up to a turn about z0; take ours.
        base: dh.base,
        tool: Pose::IDENTITY,
    };
    // PUMA zero pose: upper arm horizontal, forearm up; ours: arm straight up.
    // q_puma = q + c for constant offsets c, and the tool frames differ by a
    // constant transform: check that the wrist centres (tool positions
    // before the constant tool offset) agree for random q.
    let offsets = [
        0.0,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
    ];
    let f = 0.075 + 0.020 + 0.250;
    for k in 0..20 {
        let q: Vec<f64> = (0..3)
            .map(|i| ((k * 7 + i * 3) as f64 * 0.37).sin())
            .collect();
        let qp: Vec<f64> = q.iter().zip(offsets).map(|(a, b)| a + b).collect();
        let ours = m.tool_pose(&q).pos;
        // PUMA frame 3 z axis is the forearm direction; the TCP is f along it.
        let p3 = reference.fk(&qp);
        let theirs = p3.pos + p3.z_axis() * f;
        assert!(
            (ours - theirs).norm() < 1e-9,
            "q {q:?}: {ours:?} vs {theirs:?}"
        );
    }
}

#[test]
fn all_rotational_thesis_assembly_has_collinear_axes() {
    let m = Model::new(&resolve(catalog(), "thesis:AA-AA-AA").unwrap()).unwrap();
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); 3];
    m.axes(&[0.3, -1.0, 2.0], &mut axes);
    let (p0, u0) = axes[0];
    for (p, u) in &axes[1..] {
        assert!(u.cross(&u0).norm() < 1e-12, "parallel");
        assert!((p - p0).cross(&u0).norm() < 1e-12, "on the same line");
    }
    let dh = DhTable::standard(&m);
    assert!(
        dh.rows
            .iter()
            .all(|r| r.a.abs() < 1e-12 && r.alpha.abs() < 1e-12)
    );
}

#[test]
fn body_masses_add_up_to_the_catalog_masses() {
    let cat = catalog();
    let m = Model::new(&resolve(cat, "puma").unwrap()).unwrap();
    // Table 2.5: largest rotational 23 kg, medium and smallest pivotal 18 and
    // 12.5 kg; links.yaml: flanges and tubes.
    let expected = 11.6 + 23.0 + 1.81 + 18.0 + 1.79 + 12.5 + 0.35;
    assert!(
        (m.total_mass() - expected).abs() < 1e-9,
        "{}",
        m.total_mass()
    );
    for b in &m.bodies {
        let e = b.inertia.symmetric_eigenvalues();
        assert!(
            e.iter().all(|&x| x > 0.0),
            "inertia must be positive definite"
        );
        // Triangle inequality of principal moments.
        let mut s = [e[0], e[1], e[2]];
        s.sort_by(f64::total_cmp);
        assert!(s[0] + s[1] >= s[2] - 1e-12);
    }
}

#[test]
fn solid_cylinder_inertia_matches_the_formula() {
    let cat = catalog();
    let small = cat.module("small").unwrap();
    let rotor = small.rotor_solid().unwrap();
    let i = rotor.shape.inertia(rotor.mass);
    let (r, l, m) = (0.060, 0.030, 1.2);
    assert!((i[(2, 2)] - m * r * r / 2.0).abs() < 1e-12);
    assert!((i[(0, 0)] - m * (3.0 * r * r + l * l) / 12.0).abs() < 1e-12);
}

#[test]
fn back_seat_is_reachable_by_puma() {
    let cat = catalog();
    let m = Model::new(&resolve(cat, "puma").unwrap()).unwrap();
    let task = &cat.tasks["back-seat"];
    let mut q = vec![0.0; 3];
    let mut jac = Matrix6xX::zeros(3);
    let opts = IkOptions::default();
    for p in &task.points {
        // Multi-start: waist in five sectors, shoulder and elbow both ways.
        let mut seeds = Vec::new();
        for q1 in [-2.0, -1.0, 0.0, 1.0, 2.0] {
            for q2 in [-0.8, 0.8] {
                for q3 in [-0.8, 0.8] {
                    seeds.push([q1, q2, q3]);
                }
            }
        }
        let found = seeds.iter().find_map(|s| {
            let o = m.ik_position(&p.position, s, &mut q, &mut jac, &opts);
            o.reached().then_some(o)
        });
        let o = found.unwrap_or_else(|| panic!("{} not reached", p.name));
        // The reported residual is the distance that is left.
        assert!((o.residual() - (m.tool_pose(&q).pos - p.position).norm()).abs() < 1e-12);
        assert!(o.residual() < opts.tolerance);
        for (qi, j) in q.iter().zip(&m.joints) {
            assert!(*qi >= j.lower && *qi <= j.upper);
        }
        assert!((m.tool_pose(&q).pos - p.position).norm() < 1e-6);
    }
}

fn generic_rank(m: &Model, rows: std::ops::Range<usize>) -> usize {
    let n = m.dof();
    let mut j = Matrix6xX::zeros(n);
    let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
    m.jacobian(&q, &mut j);
    let sub = j.rows(rows.start, rows.len()).into_owned();
    sub.svd(false, false)
        .singular_values
        .iter()
        .filter(|&&s| s > 1e-9)
        .count()
}

#[test]
fn named_assemblies_have_full_generic_rank() {
    let cat = catalog();
    for (name, rows, rank) in [
        ("puma", 0..3, 3),
        ("scara", 0..3, 2),
        ("puma6", 0..6, 6),
        ("esi-config1", 0..6, 4),
    ] {
        let m = Model::new(&resolve(cat, name).unwrap()).unwrap();
        assert_eq!(generic_rank(&m, rows), rank, "{name}");
    }
}

#[test]
fn esi_configurations_read_as_documented() {
    let cat = catalog();
    let axes = |name: &str| {
        let m = Model::new(&resolve(cat, name).unwrap()).unwrap();
        let mut a = vec![(Vector3::zeros(), Vector3::z()); m.dof()];
        m.axes(&vec![0.0; m.dof()], &mut a);
        a
    };
    let c1 = axes("esi-config1");
    assert!(
        c1[0].1.cross(&Vector3::z()).norm() < 1e-12,
        "joint 1 vertical"
    );
    assert!(c1[1].1.dot(&c1[0].1).abs() < 1e-12, "joint 2 horizontal");
    assert!(
        c1[2].1.cross(&c1[1].1).norm() < 1e-12,
        "joints 2 and 3 parallel"
    );
    let c2 = axes("esi-config2");
    assert!(
        c2[2].1.dot(&c2[1].1).abs() < 1e-12,
        "configuration 2: joint 3 across joint 2"
    );
}

#[test]
fn a_hand_built_joint_without_joint_data_is_an_error_not_a_panic() {
    let mut cat = catalog().clone();
    cat.modules.get_mut("small").unwrap().joint = None;
    let asm = resolve(&cat, "puma").unwrap();
    assert!(matches!(
        Model::new(&asm),
        Err(mrr_kinematics::Error::NotAJointModule { .. })
    ));
}

/// A target out of reach is missed, with its true residual, never reached.
#[test]
fn ik_out_of_reach_is_missed_with_its_residual() {
    let cat = mrr_catalog::embedded().unwrap();
    let m = Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let far = nalgebra::Vector3::new(10.0, 0.0, 0.0);
    let (mut q, mut jac) = (vec![0.0; 3], nalgebra::Matrix6xX::zeros(3));
    let o = m.ik_position(
        &far,
        &[0.0, 0.3, 0.2],
        &mut q,
        &mut jac,
        &Default::default(),
    );
    assert!(!o.reached(), "{o:?}");
    let left = (m.tool_pose(&q).pos - far).norm();
    assert!(
        left > 8.0 && (o.residual() - left).abs() < 1e-9,
        "{o:?} vs {left}"
    );
}

#[test]
fn full_pose_ik_finds_solutions_whose_fk_reproduces_random_reachable_targets() {
    use mrr_kinematics::{IkTarget, PoseIkOptions, pose_errors};
    let cat = mrr_catalog::embedded().unwrap();
    for id in ["puma6", "thesis:AA-RR-RR", "esi-config1"] {
        let m = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        let limits: Vec<(f64, f64)> = m.limits().collect();
        let mut q = vec![0.0; m.dof()];
        let opts = PoseIkOptions {
            starts: 32,
            ..PoseIkOptions::default()
        };
        // puma6 on 20 targets, every one solved from 32 starts (the
        // default damping's reason); the others on 6.
        let targets = if id == "puma6" { 20 } else { 6 };
        let mut solved = 0;
        for k in 0..targets {
            // A target the arm reaches: the FK of joint values well inside
            // the limits (a Halton sample far from the IK's own starts).
            mrr_kinematics::sample::joint_sample(10_000 + 37 * k, &limits, &mut q);
            for (x, (lo, hi)) in q.iter_mut().zip(&limits) {
                *x = 0.5 * (lo + hi) + 0.8 * (*x - 0.5 * (lo + hi));
            }
            let target = m.tool_pose(&q);
            let sols = m.ik_solutions(&IkTarget::Pose(target), &opts, 1e-9, &mut |_| true);
            for s in &sols {
                let (pe, oe) = pose_errors(&m.tool_pose(&s.q), &target);
                assert!(
                    pe < 1e-9 && oe < 1e-9,
                    "{id}: FK of a solution misses by {pe} m, {oe} rad"
                );
                assert!(
                    (pe - s.position_error_m).abs() < 1e-15
                        && (oe - s.orientation_error_rad).abs() < 1e-15
                );
                for (v, (lo, hi)) in s.q.iter().zip(&limits) {
                    assert!(lo <= v && v <= hi, "{id}: outside the limits");
                }
            }
            // Distinct: no two solutions are the same joint vector.
            for (i, a) in sols.iter().enumerate() {
                for b in &sols[i + 1..] {
                    assert!(a.q.iter().zip(&b.q).any(|(x, y)| (x - y).abs() > 1e-6));
                }
            }
            solved += usize::from(!sols.is_empty());
        }
        assert!(
            solved >= if id == "puma6" { 20 } else { 5 },
            "{id}: only {solved} of {targets} reachable targets solved"
        );
    }
}

#[test]
fn axis_turn_turns_one_unit_vector_onto_the_other_by_their_angle() {
    use mrr_kinematics::axis_turn;
    use nalgebra::{Rotation3, Vector3};
    let dirs = [
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.0, 0.0, -1.0),
        Vector3::new(1.0, 2.0, -0.5).normalize(),
        Vector3::new(-0.3, 0.1, 0.9).normalize(),
        Vector3::new(1.0, 0.0, 0.0),
    ];
    for z in &dirs {
        for a in &dirs {
            let w = axis_turn(z, a);
            // The rotation it names carries z onto a, through their angle.
            let turned = Rotation3::new(w) * z;
            assert!((turned - a).norm() < 1e-12, "{z:?} -> {a:?}: {turned:?}");
            let angle = z.dot(a).clamp(-1.0, 1.0).acos();
            assert!((w.norm() - angle).abs() < 1e-9);
            // No part about z: the turn about the axis stays free.
            assert!(w.dot(z).abs() < 1e-12);
        }
    }
}

#[test]
fn axis_ik_reaches_position_and_tool_axis_and_leaves_the_turn_free() {
    let cat = mrr_catalog::embedded().unwrap();
    let m = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma6").unwrap()).unwrap();
    let limits: Vec<(f64, f64)> = m.limits().collect();
    let n = m.dof();
    let (mut q, mut seed, mut sol) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut jac = nalgebra::Matrix6xX::zeros(n);
    let opts = mrr_kinematics::PoseIkOptions::default();
    let mut solved = 0;
    for k in 0..12 {
        mrr_kinematics::sample::joint_sample(20_000 + 41 * k, &limits, &mut q);
        for (x, (lo, hi)) in q.iter_mut().zip(&limits) {
            *x = 0.5 * (lo + hi) + 0.8 * (*x - 0.5 * (lo + hi));
        }
        let target = m.tool_pose(&q);
        let axis = target.rot.column(2).into_owned();
        for s in 0..8 {
            mrr_kinematics::sample::joint_sample(3 + 7 * s, &limits, &mut seed);
            let (pe, ae) = m.ik_axis(&target.pos, &axis, &seed, &mut sol, &mut jac, &opts);
            if pe < 1e-9 && ae < 1e-9 {
                // An independent check by the forward kinematics.
                let got = m.tool_pose(&sol);
                assert!((got.pos - target.pos).norm() < 1e-9);
                assert!(got.rot.column(2).into_owned().dot(&axis) > 1.0 - 1e-15);
                for (v, (lo, hi)) in sol.iter().zip(&limits) {
                    assert!(lo <= v && v <= hi);
                }
                solved += 1;
                break;
            }
        }
    }
    assert!(solved >= 10, "{solved} of 12 reachable axis targets solved");
}

/// The thesis-wrist assemblies whose last three axes meet (a spherical
/// wrist), and one without: puma6, whose wrist roll axis passes 135 mm
/// from its pitch axis.
#[test]
fn spherical_wrists_are_found_where_the_last_three_axes_meet() {
    let cat = mrr_catalog::embedded().unwrap();
    let model =
        |id: &str| mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
    assert!(model("puma6").spherical_wrist().is_none());
    assert!(model("puma").spherical_wrist().is_none(), "3 joints");
    let m = model("thesis-wrist:AA-RA-RA-RA-RR-AA");
    assert!(m.spherical_wrist().is_some());
    // Independent of the finder: at random q the three axes still meet.
    let limits: Vec<(f64, f64)> = m.limits().collect();
    let mut q = vec![0.0; 6];
    let mut ax = vec![(nalgebra::Vector3::zeros(), nalgebra::Vector3::z()); 6];
    for k in 0..20 {
        mrr_kinematics::sample::joint_sample(k, &limits, &mut q);
        m.axes(&q, &mut ax);
        for (a, b) in [(3, 4), (4, 5), (3, 5)] {
            let n = ax[a].1.cross(&ax[b].1);
            assert!(n.norm() > 1e-3, "not parallel");
            assert!(((ax[b].0 - ax[a].0).dot(&n) / n.norm()).abs() < 1e-12);
        }
    }
}

#[test]
fn spherical_wrist_ik_solves_random_reachable_poses_in_closed_form() {
    use mrr_kinematics::{IkMethod, IkTarget, PoseIkOptions, pose_errors};
    let cat = mrr_catalog::embedded().unwrap();
    for id in [
        "thesis-wrist:AA-RA-RA-RA-RR-AA",
        "thesis-wrist:AA-RR-RR-AA-RR-AA",
    ] {
        let m = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap();
        assert!(m.spherical_wrist().is_some(), "{id}");
        let limits: Vec<(f64, f64)> = m.limits().collect();
        let mut q = vec![0.0; 6];
        let opts = PoseIkOptions {
            starts: 32,
            ..PoseIkOptions::default()
        };
        for k in 0..10 {
            mrr_kinematics::sample::joint_sample(30_000 + 53 * k, &limits, &mut q);
            for (x, (lo, hi)) in q.iter_mut().zip(&limits) {
                *x = 0.5 * (lo + hi) + 0.8 * (*x - 0.5 * (lo + hi));
            }
            let target = m.tool_pose(&q);
            let (sols, method) = m.ik_solve(&IkTarget::Pose(target), &opts, 1e-9, &mut |_| true);
            assert_eq!(method, IkMethod::ClosedForm, "{id} target {k}");
            // FK confirms every solution, within the limits.
            for s in &sols {
                let (pe, oe) = pose_errors(&m.tool_pose(&s.q), &target);
                assert!(pe < 1e-9 && oe < 1e-9, "{id}: {pe} m, {oe} rad");
                for (v, (lo, hi)) in s.q.iter().zip(&limits) {
                    assert!(lo <= v && v <= hi);
                }
            }
            // The joint values the target came from are among them.
            assert!(
                sols.iter()
                    .any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6)),
                "{id} target {k}: {q:?} not among {} solutions",
                sols.len()
            );
            // Every solution the numeric search finds, the closed form finds.
            let numeric = m.ik_numeric(&IkTarget::Pose(target), &opts, 1e-9, &mut |_| true);
            for s in &numeric {
                assert!(
                    sols.iter()
                        .any(|c| c.q.iter().zip(&s.q).all(|(a, b)| (a - b).abs() < 1e-6)),
                    "{id} target {k}: numeric {:?} not in the closed form's {}",
                    s.q,
                    sols.len()
                );
            }
        }
    }
}
