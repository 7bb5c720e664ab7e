//! IK by decomposition into subproblems, against independent truth: the
//! forward kinematics of every solution, the joint vector that generated
//! each target (which must be among the solutions of a closed-form family),
//! each family's known most solutions, and the numeric multi-start search.

use mrr_kinematics::{
    Family, IkMethod, IkSolver, IkTarget, Model, Pose, PoseIkOptions, pose_errors,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

const SW: &str = "thesis-wrist:AA-RA-RA-RA-RR-AA";

fn model(id: &str) -> Model {
    let cat = mrr_catalog::embedded().unwrap();
    Model::new(&mrr_assembly::resolve(&cat, id).unwrap()).unwrap()
}

/// The angle between two joint values, modulo whole turns.
fn wrapped(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

fn among(sols: &[Vec<f64>], q: &[f64], tol: f64) -> bool {
    sols.iter()
        .any(|s| s.iter().zip(q).all(|(a, b)| wrapped(*a, *b) < tol))
}

/// Solve `target`, check every solution by FK and the limits, return them.
fn solve_checked(
    m: &Model,
    solver: &mut IkSolver<'_>,
    target: &IkTarget,
) -> (Vec<Vec<f64>>, IkMethod) {
    let r = solver.solve(target, &mut |_| true);
    let limits: Vec<(f64, f64)> = m.limits().collect();
    let mut out = Vec::new();
    for i in 0..r.solutions {
        let (q, info) = solver.solution(i);
        let tool = m.tool_pose(q);
        let (pe, oe) = match target {
            IkTarget::Pose(t) => pose_errors(&tool, t),
            IkTarget::Position(p) => ((tool.pos - p).norm(), 0.0),
        };
        assert!(
            pe < 1e-9 && oe < 1e-9,
            "FK of {q:?} misses by {pe} m, {oe} rad"
        );
        assert!((pe - info.position_error_m).abs() < 1e-15);
        for (v, (lo, hi)) in q.iter().zip(&limits) {
            assert!(lo <= v && v <= hi, "{q:?} outside the limits");
        }
        out.push(q.to_vec());
    }
    // Distinct.
    for (i, a) in out.iter().enumerate() {
        for b in &out[i + 1..] {
            assert!(a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1e-6));
        }
    }
    (out, r.method)
}

fn runner() -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases: 300,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[31; 32]),
    )
}

/// A joint vector within the limits, from unit samples.
fn within_limits(m: &Model, u: &[f64]) -> Vec<f64> {
    m.limits()
        .zip(u)
        .map(|((lo, hi), x)| lo + (hi - lo) * x)
        .collect()
}

#[test]
fn the_families_follow_from_which_axes_meet() {
    let fam = |id: &str| {
        let m = model(id);
        let s = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
        (s.decomposition().family, s.decomposition().axes.clone())
    };
    // The last three axes of this wrist meet at one point.
    assert_eq!(fam(SW).0, Family::SphericalWrist);
    // puma6's wrist roll axis passes 135 mm from its pitch axis (DH a4 =
    // 0.135 m): no spherical wrist, but its last two axes meet.
    let (f, axes) = fam("puma6");
    assert_eq!(f, Family::TwoIntersecting);
    assert_eq!(axes[3], (4, 5, "skew"));
    assert_eq!(axes[4], (5, 6, "meet"));
    assert_eq!(axes[1], (2, 3, "parallel"));
    assert_eq!(
        fam("thesis-wrist:AA-RA-RR-RR-AA-RR").0,
        Family::TwoIntersecting
    );
    assert_eq!(fam("puma").0, Family::Position3);
    // Four joints: no decomposition here.
    assert_eq!(fam("esi-config1").0, Family::General);
}

/// Completeness of the closed form: on 300 seeded joint vectors within the
/// limits, the generating one is among the solutions, at most 8 of them,
/// each confirmed by FK; and every solution the numeric search finds is
/// among them (on the first 20).
#[test]
fn the_spherical_wrist_closed_form_finds_every_solution() {
    let m = model(SW);
    let opts = PoseIkOptions {
        starts: 24,
        ..PoseIkOptions::default()
    };
    let mut solver = IkSolver::new(&m, &opts, 1e-9);
    solver.set_fallback(false);
    let solver = std::cell::RefCell::new(solver);
    let k = std::cell::Cell::new(0);
    runner()
        .run(&proptest::collection::vec(0.0..1.0f64, 6), |u| {
            let q = within_limits(&m, &u);
            let t = IkTarget::Pose(m.tool_pose(&q));
            let (sols, method) = solve_checked(&m, &mut solver.borrow_mut(), &t);
            prop_assert_eq!(method, IkMethod::ClosedForm);
            prop_assert!(sols.len() <= 8, "{} solutions", sols.len());
            prop_assert!(among(&sols, &q, 1e-7), "{:?} not among {:?}", q, sols);
            if k.get() < 20 {
                for s in m.ik_numeric(&t, &opts, 1e-9, &mut |_| true) {
                    prop_assert!(among(&sols, &s.q, 1e-6), "numeric {:?} missing", s.q);
                }
            }
            k.set(k.get() + 1);
            Ok(())
        })
        .unwrap();
}

#[test]
fn the_three_joint_position_closed_form_finds_every_solution() {
    for id in ["puma", "thesis:AA-RR-RR"] {
        let m = model(id);
        let mut solver = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
        assert_eq!(solver.decomposition().family, Family::Position3, "{id}");
        solver.set_fallback(false);
        let solver = std::cell::RefCell::new(solver);
        runner()
            .run(&proptest::collection::vec(0.0..1.0f64, 3), |u| {
                let q = within_limits(&m, &u);
                let t = IkTarget::Position(m.tool_pose(&q).pos);
                let (sols, method) = solve_checked(&m, &mut solver.borrow_mut(), &t);
                prop_assert_eq!(method, IkMethod::ClosedForm);
                prop_assert!(sols.len() <= 4);
                prop_assert!(
                    among(&sols, &q, 1e-7),
                    "{}: {:?} not among {:?}",
                    id,
                    q,
                    sols
                );
                Ok(())
            })
            .unwrap();
    }
}

/// The 1-D search: every solution exact by FK, at most 16, and the
/// generating joint vector found on nearly every target (a fine sample
/// of the search angle can still miss two roots that lie closer than its
/// step; the share is measured, not assumed: docs/benchmarks.md).
#[test]
fn the_two_intersecting_search_finds_exact_solutions() {
    for id in ["puma6", "thesis-wrist:AA-RA-RR-RR-AA-RR"] {
        let m = model(id);
        let mut solver = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
        solver.set_fallback(false);
        let limits: Vec<(f64, f64)> = m.limits().collect();
        let (mut found, total) = (0, 200);
        let mut q = vec![0.0; 6];
        for k in 0..total {
            mrr_kinematics::sample::joint_sample(7_000 + k, &limits, &mut q);
            let t = IkTarget::Pose(m.tool_pose(&q));
            let (sols, method) = solve_checked(&m, &mut solver, &t);
            assert_eq!(method, IkMethod::Search);
            assert!(sols.len() <= 16);
            found += usize::from(among(&sols, &q, 1e-7));
        }
        assert!(
            found * 100 >= 95 * total,
            "{id}: generating q found in {found} of {total}"
        );
    }
}

/// At q5 = 0 the wrist's first and last axes are one line: a continuum of
/// solutions, given with the flag, each exact.
#[test]
fn a_wrist_singularity_is_solved_and_flagged() {
    let m = model(SW);
    let mut solver = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
    let q = [0.4, 0.3, -0.5, 0.7, 0.0, -0.2];
    // Independent of the solver: axes 4 and 6 are one line here.
    let mut ax = [(nalgebra::Vector3::zeros(), nalgebra::Vector3::z()); 6];
    m.axes(&q, &mut ax);
    assert!(ax[3].1.cross(&ax[5].1).norm() < 1e-12);
    let t = IkTarget::Pose(m.tool_pose(&q));
    let (sols, method) = solve_checked(&m, &mut solver, &t);
    assert_eq!(method, IkMethod::ClosedForm);
    assert!(!sols.is_empty());
    let singular = (0..sols.len())
        .filter(|&i| solver.solution(i).1.singular)
        .count();
    assert!(singular > 0, "no solution flagged singular");
    // Along the continuum q4 + q6 is what the target fixes.
    assert!(
        sols.iter().any(
            |s| s[..3].iter().zip(&q).all(|(a, b)| wrapped(*a, *b) < 1e-7)
                && wrapped(s[3] + s[5], q[3] + q[5]) < 1e-7
        ),
        "{sols:?}"
    );
}

/// A tool point on the first axis (the puma's, a position target): the
/// first angle then does not matter, and the solutions come flagged.
#[test]
fn a_point_on_the_first_axis_is_solved_and_flagged() {
    let m = model("puma");
    let mut solver = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
    let zero = [0.0; 3];
    let mut ax = [(nalgebra::Vector3::zeros(), nalgebra::Vector3::z()); 3];
    m.axes(&zero, &mut ax);
    let n = ax[0].1.cross(&ax[1].1);
    // Where axes 1 and 2 meet (the shoulder).
    let o = ax[0].0 + ax[0].1 * ((ax[1].0 - ax[0].0).cross(&ax[1].1).dot(&n) / n.norm_squared());
    // A point above it on axis 1, as far from it as the tool at q = 0.
    let p = o + ax[0].1 * (m.tool_pose(&zero).pos - o).norm() * 0.9;
    let t = IkTarget::Position(p);
    let (sols, method) = solve_checked(&m, &mut solver, &t);
    assert_eq!(method, IkMethod::ClosedForm);
    assert!(!sols.is_empty());
    for i in 0..sols.len() {
        assert!(solver.solution(i).1.singular, "{:?} not flagged", sols[i]);
    }
    // Any first angle serves: the flagged solution turned by 1 rad about
    // axis 1 still reaches the point (checked by FK alone).
    let mut q = sols[0].clone();
    q[0] += 1.0;
    assert!((m.tool_pose(&q).pos - p).norm() < 1e-9);
}

/// A target 5 mm beyond the stretched arm: no solution, and the nearest
/// (least-squares) answer reported with its true error, not dropped.
#[test]
fn a_pose_just_out_of_reach_gives_the_least_squares_answer_flagged() {
    let m = model(SW);
    let mut solver = IkSolver::new(&m, &PoseIkOptions::default(), 1e-9);
    solver.set_fallback(false);
    let q = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let reach = m.tool_pose(&q);
    let mut ax = [(nalgebra::Vector3::zeros(), nalgebra::Vector3::z()); 6];
    m.axes(&q, &mut ax);
    // Stretched along the line from where axes 1 and 2 meet.
    let dir = (reach.pos - ax[1].0).normalize();
    let far = Pose::new(reach.rot, reach.pos + dir * 0.005);
    let r = solver.solve(&IkTarget::Pose(far), &mut |_| true);
    assert_eq!(r.solutions, 0);
    let (qn, info) = solver.nearest().expect("a least-squares answer");
    let (pe, oe) = pose_errors(&m.tool_pose(qn), &far);
    assert!(
        (pe - info.position_error_m).abs() < 1e-12
            && (oe - info.orientation_error_rad).abs() < 1e-12
    );
    // Not a solution, and no further off than the 5 mm it was moved.
    assert!(pe > 1e-4 && pe <= 0.005 + 1e-9, "{pe}");
}

/// `Model::ik_solve`, the screening's and the CLI's entry, goes the same way.
#[test]
fn ik_solve_reports_the_method_and_keeps_the_old_api() {
    let m = model("puma6");
    let q = [0.3, 0.2, -0.4, 0.5, 0.3, 1.0];
    let t = IkTarget::Pose(m.tool_pose(&q));
    let (sols, method) = m.ik_solve(&t, &PoseIkOptions::default(), 1e-9, &mut |_| true);
    assert_eq!(method, IkMethod::Search);
    let qs: Vec<Vec<f64>> = sols.iter().map(|s| s.q.clone()).collect();
    assert!(among(&qs, &q, 1e-7));
    // A caller's filter leaves solutions out.
    let (none, _) = m.ik_solve(&t, &PoseIkOptions::default(), 1e-9, &mut |_| false);
    assert!(none.is_empty());
}
