//! Screening against known answers: the all-rotational assembly, PUMA's
//! singular sets, collisions that must and must not be found, interference
//! ranges, equivalence classes.

use mrr_assembly::{Enumeration, resolve};
use mrr_catalog::Catalog;
use mrr_kinematics::sample::joint_sample;
use mrr_kinematics::{Model, Pose};
use mrr_screening::{
    Collider, Config, DEFAULT_MARGIN, Task, classify, rank, screen_assembly, screen_range,
    singular_values,
};
use nalgebra::{Matrix6xX, Vector3};
use std::sync::OnceLock;

fn catalog() -> &'static Catalog {
    static C: OnceLock<Catalog> = OnceLock::new();
    C.get_or_init(|| mrr_catalog::embedded().unwrap())
}

fn cfg(samples: usize) -> Config {
    Config {
        samples,
        ..Config::default()
    }
}

#[test]
fn the_all_rotational_thesis_assembly_is_structurally_singular_with_rank_1() {
    let asm = resolve(catalog(), "thesis:AA-AA-AA").unwrap();
    let r = screen_assembly(&asm, 0, &cfg(256)).unwrap();
    assert!(r.structurally_singular);
    assert_eq!(
        r.generic_rank, 1,
        "three collinear axes give one independent motion"
    );
    assert_eq!(
        r.task_rank, 0,
        "the tool sits on the common axis: no position motion"
    );
    assert_eq!(r.reach, 0.0);
}

fn puma() -> Model {
    Model::new(&resolve(catalog(), "puma").unwrap()).unwrap()
}

fn inv_cond(m: &Model, q: &[f64]) -> f64 {
    let mut j = Matrix6xX::zeros(3);
    m.jacobian(q, &mut j);
    let mut sv = [0.0; 3];
    singular_values(&j, Task::Position, &mut sv);
    sv[2] / sv[0]
}

#[test]
fn puma_is_not_singular_and_its_singular_sets_are_where_they_belong() {
    let asm = resolve(catalog(), "puma").unwrap();
    let r = screen_assembly(
        &asm,
        15,
        &Config {
            keep_samples: true,
            ..cfg(2048)
        },
    )
    .unwrap();
    assert!(!r.structurally_singular && r.task_rank == 3 && r.generic_rank == 3);
    let m = puma();
    // Elbow stretched: q3 = 0 puts the forearm on the upper arm's line.
    assert!(inv_cond(&m, &[0.4, 0.3, 0.0]) < 1e-12);
    // Wrist centre (here the tool) on the first axis: solve q3 for q2 = 0.3.
    let (a2, f) = (0.62, 0.345);
    let q3 = (-a2 * 0.3f64.sin() / f).asin() - 0.3;
    assert!(inv_cond(&m, &[1.0, 0.3, q3]) < 1e-9);
    assert!(
        inv_cond(&m, &[1.0, 0.3, 0.6]) > 0.05,
        "a generic pose is well conditioned"
    );
    // Every near-singular sample lies near one of the two sets.
    let limits: Vec<(f64, f64)> = m.limits().collect();
    let mut q = [0.0; 3];
    let mut near = 0;
    for (k, s) in r.samples.iter().enumerate() {
        if s.inverse_condition >= 0.01 {
            continue;
        }
        near += 1;
        joint_sample(k, &limits, &mut q);
        let tool = m.tool_pose(&q).pos;
        let off_axis = tool.x.hypot(tool.y);
        assert!(
            q[2].abs() < 0.1 || off_axis < 0.05,
            "near-singular sample {k} at q {q:?}, tool {off_axis} m off the axis"
        );
    }
    assert!(
        near > 10,
        "the sample finds the singular sets ({near} samples)"
    );
    assert!((r.manipulability.near_singular_fraction - near as f64 / 2048.0).abs() < 1e-12);
}

#[test]
fn collisions_that_exist_are_found_and_free_poses_are_free() {
    let cat = catalog();
    // The shoulder's yoke points its tube into the floor at home.
    let m = Model::new(&resolve(cat, "thesis:AR-AR-AA").unwrap()).unwrap();
    let mut c = Collider::new(&m, DEFAULT_MARGIN);
    assert!(matches!(
        c.check(&m, &[0.0; 3]),
        Some(mrr_screening::Hit::Ground(_))
    ));
    // PUMA at home, straight up, is clear; folding the elbow into the upper arm is not.
    let p = puma();
    let mut c = Collider::new(&p, DEFAULT_MARGIN);
    assert!(c.pair_count() > 0);
    assert_eq!(c.check(&p, &[0.0, 0.0, 0.0]), None);
    assert_eq!(c.check(&p, &[0.5, 0.6, -0.6]), None);
    let folded = c.check(&p, &[0.0, 0.2, 3.0]);
    assert!(
        matches!(folded, Some(mrr_screening::Hit::Parts(..))),
        "elbow folded onto the upper arm: {folded:?}"
    );
}

#[test]
fn interference_ranges_never_exceed_the_catalog_and_shrink_where_bodies_meet() {
    let cat = catalog();
    let e = Enumeration::new(cat, "thesis").unwrap();
    let results = screen_range(&e, 0..64, &cfg(64), &|| {}).unwrap();
    let mut shrunk = 0;
    for r in &results {
        for j in r.joint_ranges.as_ref().unwrap() {
            if let Some([lo, hi]) = j.interference {
                assert!(
                    lo >= j.catalog[0] - 1e-12
                        && hi <= j.catalog[1] + 1e-12
                        && lo <= 0.0
                        && hi >= 0.0,
                    "{} {}",
                    r.id,
                    j.joint
                );
                if lo > j.catalog[0] + 1e-6 || hi < j.catalog[1] - 1e-6 {
                    shrunk += 1;
                }
            }
        }
    }
    assert!(
        shrunk > 0,
        "some thesis assemblies lose range to interference"
    );
    // PUMA's pivotal ranges (+-65 deg) clear its own yokes: nothing meets.
    let puma = &results[15];
    assert_eq!(puma.id, "thesis:AA-RR-RR");
    for j in puma.joint_ranges.as_ref().unwrap() {
        assert_eq!(j.interference, Some(j.catalog), "{}", j.joint);
    }
    // The waist of RA-AA-RA: the sideways-mounted largest joint swings its
    // payload into the floor long before its catalog range.
    let ra = results.iter().find(|r| r.id == "thesis:RA-AA-RA").unwrap();
    let [lo, hi] = ra.joint_ranges.as_ref().unwrap()[0].interference.unwrap();
    assert!(hi < 0.5 && lo > -0.5, "waist limited to [{lo}, {hi}] rad");
}

#[test]
fn equivalence_classes_group_equal_dh_tables_and_are_stable() {
    let cat = catalog();
    let e = Enumeration::new(cat, "thesis").unwrap();
    let mut a = screen_range(&e, 0..64, &cfg(32), &|| {}).unwrap();
    let mut b = a.clone();
    let (ca, cb) = (classify(&mut a), classify(&mut b));
    assert_eq!(ca, cb);
    // Every thesis port assembly is its own robot: no two share a DH table
    // with base and tool (docs: README, screening).
    assert_eq!(ca.len(), 64);
    // A copy of PUMA under another id joins PUMA's class.
    let mut c = a.clone();
    let mut dup = c[15].clone();
    dup.id = "copy-of-puma".into();
    dup.index = 64;
    c.push(dup);
    let classes = classify(&mut c);
    assert_eq!(classes.len(), 64);
    assert_eq!(c[64].equivalence_class, "thesis:AA-RR-RR");
    assert_eq!(c[64].verdict, mrr_screening::Verdict::Duplicate);
    assert!(
        c[64]
            .reasons
            .iter()
            .any(|r| r.contains("same kinematics as thesis:AA-RR-RR"))
    );
}

#[test]
fn task_points_of_the_back_seat_are_reached_only_by_arms_that_can() {
    let cat = catalog();
    let pts: Vec<(String, Vector3<f64>)> = cat.tasks["back-seat"]
        .points
        .iter()
        .map(|p| (p.name.clone(), p.position))
        .collect();
    let config = Config {
        task_points: pts,
        ..cfg(64)
    };
    let puma = screen_assembly(&resolve(cat, "puma").unwrap(), 15, &config).unwrap();
    assert_eq!(puma.task.as_ref().unwrap().reachable_fraction, 1.0);
    let m = puma_model_q(&puma.task.as_ref().unwrap().points[0].q.clone().unwrap());
    assert!((m - cat.tasks["back-seat"].points[0].position).norm() < 1e-4);
    let rot = screen_assembly(&resolve(cat, "thesis:AA-AA-AA").unwrap(), 0, &config).unwrap();
    assert_eq!(rot.task.as_ref().unwrap().reachable_fraction, 0.0);
}

fn back_seat(payload_kg: f64) -> Config {
    let points = catalog().tasks["back-seat"]
        .points
        .iter()
        .map(|p| (p.name.clone(), p.position))
        .collect();
    Config {
        task_points: points,
        payload_kg,
        ..cfg(512)
    }
}

fn gravity(m: &Model, payload_kg: f64, q: &[f64]) -> Vec<f64> {
    let payload = mrr_dynamics::Payload::point(payload_kg);
    let mut tau = vec![0.0; m.dof()];
    mrr_dynamics::Rigid::new(m, Some(&payload)).gravity_torques(q, &mut tau);
    tau
}

/// The thesis arm with its 13.6 kg wrist: every back-seat solution holds
/// within the medium shoulder's rated 196 N m (159.5 to 184.7 N m), so it
/// is accepted; near the limit of its range the shoulder needs 200.3 N m
/// (q = (0, 1.1344, 0.45) by `mrr dynamics`), which is a warning.
#[test]
fn the_thesis_arm_with_its_wrist_is_accepted_and_warned_of_its_shoulder_torque() {
    let asm = resolve(catalog(), "thesis:AA-RR-RR").unwrap();
    let m = Model::new(&asm).unwrap();
    let mut r = vec![screen_assembly(&asm, 0, &back_seat(13.6)).unwrap()];
    classify(&mut r);
    let r = &r[0];
    assert_eq!(r.verdict, mrr_screening::Verdict::Accept, "{:?}", r.reasons);
    for p in &r.task.as_ref().unwrap().points {
        assert_eq!(p.within_rated, Some(true), "{}", p.name);
        let t = p.torque_nm.as_ref().unwrap();
        // The torques reported are the dynamics' at the solution reported.
        let g = gravity(&m, 13.6, p.q.as_ref().unwrap());
        assert!(t.iter().zip(&g).all(|(a, b)| (a - b).abs() < 1e-9));
        assert!((159.0..=185.0).contains(&t[1].abs()), "{}: {t:?}", p.name);
    }
    let j2 = &r.torque.as_ref().unwrap().joints[1];
    assert_eq!((j2.joint.as_str(), j2.rated_nm), ("j2", 196.0));
    // The search reaches at least the known point's torque, and what it
    // reports is the torque at the q it reports.
    let known = gravity(&m, 13.6, &[0.0, 1.1344, 0.45])[1].abs();
    assert!(known > 200.0, "{known}");
    assert!(
        j2.max_found_nm >= known - 1e-6,
        "{} < {known}",
        j2.max_found_nm
    );
    let at = gravity(&m, 13.6, &j2.q)[1].abs();
    assert!((at - j2.max_found_nm).abs() < 1e-9);
    assert!(
        m.limits()
            .zip(&j2.q)
            .all(|((lo, hi), q)| (lo..=hi).contains(q))
    );
    assert!(
        r.torque.as_ref().unwrap().over_rated_fraction > 0.0
            && r.torque.as_ref().unwrap().over_rated_fraction < 0.1
    );
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(
        r.warnings[0].contains("torque") && r.warnings[0].contains("j2"),
        "{}",
        r.warnings[0]
    );
    // Without the payload nothing is near its rating.
    let mut bare = vec![screen_assembly(&asm, 0, &back_seat(0.0)).unwrap()];
    classify(&mut bare);
    assert!(bare[0].warnings.is_empty(), "{:?}", bare[0].warnings);
}

/// A payload no back-seat solution can hold rejects the arm, for torque.
#[test]
fn a_payload_over_the_shoulders_rating_at_every_task_solution_rejects_for_torque() {
    let asm = resolve(catalog(), "thesis:AA-RR-RR").unwrap();
    let mut r = vec![screen_assembly(&asm, 0, &back_seat(25.0)).unwrap()];
    classify(&mut r);
    let r = &r[0];
    assert_eq!(r.verdict, mrr_screening::Verdict::Reject);
    assert!(
        r.reasons.iter().any(|x| x.contains("torque")),
        "{:?}",
        r.reasons
    );
    assert!(
        r.task
            .as_ref()
            .unwrap()
            .points
            .iter()
            .all(|p| p.within_rated == Some(false))
    );
    for bad in [-1.0, f64::NAN, 1e6] {
        let e = screen_assembly(&asm, 0, &back_seat(bad)).unwrap_err();
        assert!(e.to_string().contains("payload"), "{e}");
    }
}

fn puma_model_q(q: &[f64]) -> Vector3<f64> {
    puma().tool_pose(q).pos
}

#[test]
fn rank_counts_singular_values_above_the_tolerance() {
    assert_eq!(rank(&[1.0, 0.5, 1e-9], 1e-6), 2);
    assert_eq!(rank(&[0.0, 0.0], 1e-6), 0);
}

/// Floor contact is its own reason, with the part and the depth: the
/// thesis's AR-AR-* arms hang their forearm through the floor at key twist
/// 0, and no two parts of any thesis assembly meet (an independent check
/// with another collision library on the same geometry found none).
#[test]
fn floor_contact_is_its_own_reason_and_no_thesis_parts_meet() {
    let e = Enumeration::new(catalog(), "thesis").unwrap();
    let mut r = screen_range(&e, 0..e.len(), &cfg(128), &|| {}).unwrap();
    classify(&mut r);
    for a in &r {
        assert_eq!(a.self_collision_fraction, Some(0.0), "{}", a.id);
        assert!(a.home_parts.is_none(), "{}", a.id);
        assert!(
            !a.reasons.iter().any(|x| x.contains("self-coll")),
            "{}: {:?}",
            a.id,
            a.reasons
        );
        assert_eq!(a.home_collides, Some(a.home_floor.is_some()));
        let free = 1.0 - a.floor_contact_fraction.unwrap();
        assert!(
            (a.collision_free_fraction.unwrap() - free).abs() < 1e-12,
            "{}",
            a.id
        );
    }
    for a in r.iter().filter(|a| a.id.starts_with("thesis:AR-AR-")) {
        let f = a.home_floor.as_ref().expect("below the floor at home");
        assert!((0.3..0.6).contains(&f.depth_m), "{}: {f:?}", a.id);
        let why = a
            .reasons
            .iter()
            .find(|x| x.starts_with("hits the floor at the home pose"));
        let why = why.unwrap_or_else(|| panic!("{}: {:?}", a.id, a.reasons));
        assert!(why.contains(&f.part) && why.contains("mm below"), "{why}");
    }
}

#[test]
fn the_collision_matrix_is_seeded_adjacent_along_the_tree_and_never_pairs_stay_apart() {
    use mrr_screening::{Collider, PairReason, collision_matrix};
    let cat = mrr_catalog::embedded().unwrap();
    let model =
        mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "esi-config1").unwrap()).unwrap();
    let a = collision_matrix(&model, 3000, 11, 0.001);
    assert_eq!(
        a,
        collision_matrix(&model, 3000, 11, 0.001),
        "same seed, same matrix"
    );
    // Adjacent: exactly the tree's edges between parts with geometry, the
    // geometry-less tcp bridged (it is a leaf, so it bridges nothing here).
    let geo = |k: usize| model.parts[k].geometry.is_some();
    let edges = model
        .parts
        .iter()
        .enumerate()
        .filter(|(k, p)| geo(*k) && p.parent.is_some_and(geo))
        .count();
    let adjacent = a
        .pairs
        .iter()
        .filter(|p| p.2 == PairReason::Adjacent)
        .count();
    assert_eq!(adjacent, edges);
    // Some pairs stay checked on this arm; the never-pairs meet at none of
    // a fresh sample (other seed, unpadded shapes) of the same model.
    assert!(a.pairs.len() < a.total);
    let mut c = Collider::with_pairs(&model, 0.0, &|_, _| true);
    let tested: Vec<(usize, usize)> = c.pairs().collect();
    let check: Vec<bool> = tested
        .iter()
        .map(|t| {
            a.pairs
                .iter()
                .any(|p| (p.0, p.1) == *t && p.2 == PairReason::Never)
        })
        .collect();
    let mut met = vec![false; tested.len()];
    let mut q = vec![0.0; model.dof()];
    for k in 0..2000 {
        mrr_kinematics::sample::joint_sample(k, &model.limits().collect::<Vec<_>>(), &mut q);
        c.meeting_pairs(&model, &q, &check, &mut met);
        assert!(!met.iter().any(|&m| m), "a never-pair meets at {q:?}");
    }
}

/// A pedestal lifts the floor by its height: the arm whose tool hangs
/// `d` below the floor at home clears it on a pedestal of `d + 1 cm` and
/// still reaches `1 cm` below it on one of `d - 1 cm`, the depth shrinking
/// by exactly the height.
#[test]
fn a_pedestal_lowers_the_floor_by_its_height() {
    let asm = resolve(catalog(), "thesis:AR-AR-AA").unwrap();
    let plain = screen_assembly(&asm, 0, &cfg(16)).unwrap();
    let d = plain
        .home_floor
        .as_ref()
        .expect("the tool hangs below the floor")
        .depth_m;
    assert!(d > 0.3, "{d}");
    let on = |h: f64| Config {
        bases: vec![("pedestal".into(), Pose::translation(0.0, 0.0, h))],
        ..cfg(16)
    };
    let high = screen_assembly(&asm, 0, &on(d + 0.01)).unwrap();
    assert!(high.home_floor.is_none(), "{:?}", high.home_floor);
    assert_eq!(high.base.as_deref(), Some("pedestal"));
    let low = screen_assembly(&asm, 0, &on(d - 0.01)).unwrap();
    let left = low.home_floor.expect("still below the floor").depth_m;
    assert!((left - 0.01).abs() < 1e-12, "{left}");
    assert!(
        low.floor_contact_fraction.unwrap() >= high.floor_contact_fraction.unwrap(),
        "a lower pedestal touches the floor at least as often"
    );
}

/// Task points are in the task's frame: with the base moved by t, points
/// moved by t give the same IK solutions; with the base turned upside
/// down (a ceiling mount) gravity turns with it and every static torque
/// flips sign, so the largest magnitudes found are the same.
#[test]
fn a_base_moves_the_task_frame_and_turns_gravity() {
    let cat = catalog();
    let asm = resolve(cat, "puma").unwrap();
    let points: Vec<(String, Vector3<f64>)> = cat.tasks["back-seat"]
        .points
        .iter()
        .map(|p| (p.name.clone(), p.position))
        .collect();
    let base = Config {
        task_points: points.clone(),
        collision: false,
        payload_kg: 5.0,
        ..cfg(64)
    };
    let here = screen_assembly(&asm, 0, &base).unwrap();
    let t = Vector3::new(0.3, -0.2, 0.5);
    let moved = Config {
        task_points: points.iter().map(|(n, p)| (n.clone(), p + t)).collect(),
        bases: vec![("moved".into(), Pose::translation(t.x, t.y, t.z))],
        ..base.clone()
    };
    let there = screen_assembly(&asm, 0, &moved).unwrap();
    assert_eq!(here.task.as_ref().unwrap().reachable_fraction, 1.0);
    for (a, b) in here
        .task
        .as_ref()
        .unwrap()
        .points
        .iter()
        .zip(&there.task.as_ref().unwrap().points)
    {
        let (qa, qb) = (a.q.as_ref().unwrap(), b.q.as_ref().unwrap());
        let diff = qa
            .iter()
            .zip(qb)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(diff < 1e-9, "{} {qa:?} {qb:?}", a.name);
    }
    let flip = nalgebra::Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let ceiling = Config {
        task_points: Vec::new(),
        bases: vec![(
            "ceiling".into(),
            Pose::new(*flip.matrix(), Vector3::new(0.0, 0.0, 3.0)),
        )],
        ..base.clone()
    };
    let floor = Config {
        task_points: Vec::new(),
        ..base
    };
    let up = screen_assembly(&asm, 0, &floor).unwrap();
    let down = screen_assembly(&asm, 0, &ceiling).unwrap();
    for (a, b) in up
        .torque
        .as_ref()
        .unwrap()
        .joints
        .iter()
        .zip(&down.torque.as_ref().unwrap().joints)
    {
        assert!(
            (a.max_found_nm - b.max_found_nm).abs() <= 1e-9 * (1.0 + a.max_found_nm),
            "{}: {} vs {}",
            a.joint,
            a.max_found_nm,
            b.max_found_nm
        );
    }
}

/// With candidate bases, the first under which the assembly is not
/// rejected is the one reported (AR-AR-RR's tool hangs 483 mm below the
/// floor at home; it is otherwise a working arm).
#[test]
fn the_first_base_that_works_is_chosen() {
    let asm = resolve(catalog(), "thesis:AR-AR-RR").unwrap();
    let c = Config {
        bases: vec![
            ("floor".into(), Pose::IDENTITY),
            ("pedestal".into(), Pose::translation(0.0, 0.0, 0.8)),
            ("higher".into(), Pose::translation(0.0, 0.0, 1.0)),
        ],
        ..cfg(16)
    };
    let r = screen_assembly(&asm, 0, &c).unwrap();
    assert_eq!(r.base.as_deref(), Some("pedestal"));
    assert!(r.home_floor.is_none());
    let none_works = Config {
        bases: vec![("floor".into(), Pose::IDENTITY)],
        ..cfg(16)
    };
    let r = screen_assembly(&asm, 0, &none_works).unwrap();
    assert_eq!(r.base.as_deref(), Some("floor"));
    assert!(r.home_floor.is_some());
}

/// The coarse stage changes no verdict: on the thesis layout and on every
/// 8th assembly of thesis-wrist, each assembly it stops is structurally
/// singular by the full sample too, each it passes gets the full record,
/// and the verdicts and reasons but the stage's note are the same.
#[test]
fn the_coarse_stage_rejects_exactly_the_structurally_singular() {
    for (layout, step) in [("thesis", 1), ("thesis-wrist", 8)] {
        let e = Enumeration::new(catalog(), layout).unwrap();
        let full_cfg = Config {
            collision: false,
            ..cfg(128)
        };
        let coarse_cfg = Config {
            coarse: mrr_screening::COARSE_SAMPLES,
            ..full_cfg.clone()
        };
        let (mut full, mut fast) = (Vec::new(), Vec::new());
        for i in (0..e.len()).step_by(step) {
            let asm = e.get(i).unwrap();
            full.push(screen_assembly(&asm, i, &full_cfg).unwrap());
            fast.push(screen_assembly(&asm, i, &coarse_cfg).unwrap());
        }
        let mut stopped = 0;
        for (a, b) in full.iter().zip(&fast) {
            assert_eq!(a.structurally_singular, b.structurally_singular, "{}", a.id);
            if b.stage == mrr_screening::Stage::Coarse {
                stopped += 1;
                assert!(b.task.is_none() && b.torque.is_none() && b.joint_ranges.is_none());
                assert_eq!(b.samples_used, mrr_screening::COARSE_SAMPLES);
                assert_eq!(b.task_rank, a.task_rank, "{}", a.id);
                assert_eq!(b.dh, a.dh);
            } else {
                assert_eq!(a, b, "a full record is the same with the stage");
            }
        }
        assert!(stopped > 0, "{layout}");
        classify(&mut full);
        classify(&mut fast);
        for (a, b) in full.iter().zip(&fast) {
            assert_eq!(a.verdict, b.verdict, "{}", a.id);
            let strip = |r: &[String]| -> Vec<String> {
                r.iter()
                    .map(|x| x.replace("; coarse stage, 16 random samples", ""))
                    .collect()
            };
            // The coarse record does not know the floor or task reasons the
            // full one adds; its first reason is the same.
            assert_eq!(
                strip(&a.reasons).first(),
                strip(&b.reasons).first(),
                "{}",
                a.id
            );
        }
    }
}

/// An obstacle is met where a part is and only there: a box around the
/// last part's centre at a clear pose is met by a part beyond the elbow;
/// the same box a metre to the side is not met; the base's parts never
/// count.
#[test]
fn an_obstacle_is_met_by_the_part_inside_it_and_by_nothing_beside_it() {
    use mrr_catalog::Shape;
    use mrr_screening::Hit;
    let p = puma();
    let q = [0.5, 0.6, -0.6];
    let centres = p.part_centres(&q);
    let k = (0..p.parts.len())
        .rev()
        .find(|&k| p.parts[k].geometry.is_some())
        .expect("parts with geometry");
    let tool = Vector3::from(centres[k]);
    let cube = Shape::Box {
        size: Vector3::new(0.1, 0.1, 0.1),
    };
    let around = Pose::translation(tool.x, tool.y, tool.z);
    let mut c = Collider::new(&p, DEFAULT_MARGIN).with_obstacles(&[(cube, around)]);
    match c.check(&p, &q) {
        Some(Hit::Obstacle(part, 0)) => {
            assert!(
                p.parts[part].body >= 2,
                "{} is beyond the elbow",
                p.parts[part].name
            )
        }
        other => panic!("the box around the last part: {other:?}"),
    }
    let beside = Pose::translation(tool.x + 1.0, tool.y, tool.z);
    let mut c = Collider::new(&p, DEFAULT_MARGIN).with_obstacles(&[(cube, beside)]);
    assert_eq!(c.check(&p, &q), None);
    // Added in two calls, the box around the part is the second obstacle.
    let mut c = c.with_obstacles(&[(cube, around)]);
    assert!(matches!(c.check(&p, &q), Some(Hit::Obstacle(_, 1))));
    // A thin plate through the base flange, below every moving part at home.
    let plate = Shape::Box {
        size: Vector3::new(0.3, 0.3, 0.004),
    };
    let mut c = Collider::new(&p, DEFAULT_MARGIN)
        .with_obstacles(&[(plate, Pose::translation(0.0, 0.0, 0.004))]);
    assert_eq!(
        c.check(&p, &[0.0; 3]),
        None,
        "the base's parts do not count"
    );
}

/// A task's obstacle over two screws makes them unreachable and rejects
/// the arm, naming them; one far away changes nothing but its own contact
/// figure (0). The cover is a 0.8 m cube centred on screw-1: screw-3 is
/// 0.1 m from its centre, and the tool's parts are within 0.27 m of the
/// tool centre point, so every solution for either puts a part inside.
#[test]
fn an_obstacle_over_screws_makes_them_unreachable_and_one_far_away_changes_nothing() {
    use mrr_catalog::Shape;
    let asm = resolve(catalog(), "thesis:AA-RR-RR").unwrap();
    let plain = back_seat(0.0);
    let cube = Shape::Box {
        size: Vector3::new(0.8, 0.8, 0.8),
    };
    let screw = plain.task_points[0].1;
    let with = |at: Vector3<f64>| Config {
        obstacles: vec![("cover".into(), cube, Pose::translation(at.x, at.y, at.z))],
        ..back_seat(0.0)
    };
    let mut base = vec![screen_assembly(&asm, 0, &plain).unwrap()];
    let mut far = vec![screen_assembly(&asm, 0, &with(Vector3::new(10.0, 10.0, 0.5))).unwrap()];
    let mut over = vec![screen_assembly(&asm, 0, &with(screw)).unwrap()];
    for r in [&mut base, &mut far, &mut over] {
        classify(r);
    }
    let (base, far, over) = (&base[0], &far[0], &over[0]);
    assert_eq!(
        base.verdict,
        mrr_screening::Verdict::Accept,
        "{:?}",
        base.reasons
    );
    assert_eq!(
        base.obstacle_contact_fraction, None,
        "no obstacles: no figure"
    );
    assert_eq!(far.obstacle_contact_fraction, Some(0.0));
    assert_eq!(far.task, base.task);
    assert_eq!(far.collision_free_fraction, base.collision_free_fraction);
    assert_eq!(far.verdict, base.verdict);
    let points = &over.task.as_ref().unwrap().points;
    for k in [0, 2] {
        assert_eq!(points[k].name, format!("screw-{}", k + 1));
        assert!(
            !points[k].reachable,
            "{} is under the cover",
            points[k].name
        );
    }
    assert_eq!(over.verdict, mrr_screening::Verdict::Reject);
    let reason = over
        .reasons
        .iter()
        .find(|r| r.starts_with("task points unreachable: "))
        .unwrap_or_else(|| panic!("{:?}", over.reasons));
    assert!(
        reason.contains("screw-1") && reason.contains("screw-3"),
        "{reason}"
    );
    assert!(over.obstacle_contact_fraction.unwrap() > 0.0);
}

/// The mass of an assembly from the catalog alone: each joint's rotational
/// or pivotal mass by its kind (a pivotal joint carries its bracket), every
/// other module's own.
fn catalog_mass(id: &str, kinds: &[mrr_assembly::JointKind]) -> f64 {
    let cat = catalog();
    let code = id.split_once(':').unwrap().0.split_once('/').unwrap().1;
    let mut kinds = kinds.iter();
    let middle: f64 = code
        .split('.')
        .map(|name| {
            let m = &cat.modules[name];
            match m.role {
                mrr_catalog::Role::Joint => match kinds.next().unwrap() {
                    mrr_assembly::JointKind::Pivotal => {
                        m.joint.as_ref().unwrap().mass_pivotal.unwrap()
                    }
                    _ => m.joint.as_ref().unwrap().mass_rotational.unwrap(),
                },
                _ => m.mass,
            }
        })
        .sum();
    middle + cat.modules["base_flange"].mass + cat.modules["tool_flange"].mass
}

#[test]
fn a_six_joint_sequence_layout_is_screened_and_ranked_across_its_sequences() {
    let e = Enumeration::new(catalog(), "arm6").unwrap();
    // A spread over all 21 sequences (1021 is prime, so the port choices
    // vary too), and five assemblies of other sequences that a 2048-sample
    // run accepted.
    let mut indices: Vec<u64> = (0..e.len()).step_by(1021).collect();
    indices.extend([717, 8914, 21194, 29389, 50000 + 717]);
    let cfg = Config {
        coarse: mrr_screening::COARSE_SAMPLES,
        ..back_seat(0.0)
    };
    let mut results: Vec<_> = indices
        .iter()
        .map(|&i| screen_assembly(&e.get(i).unwrap(), i, &cfg).unwrap())
        .collect();
    classify(&mut results);
    let sequences: std::collections::BTreeSet<&str> = results
        .iter()
        .map(|r| r.id.split_once(':').unwrap().0)
        .collect();
    assert_eq!(sequences.len(), 21);
    for r in &results {
        let asm = e.get(r.index).unwrap();
        let kinds = asm.joint_kinds();
        let expected = catalog_mass(&r.id, &kinds);
        assert!(
            (r.mass_kg - expected).abs() < 1e-9,
            "{}: {} vs {expected}",
            r.id,
            r.mass_kg
        );
        let tubes = r.id.matches("tube_").count();
        assert_eq!(r.modules, 2 + 6 + tubes, "{}", r.id);
    }
    let accepted: Vec<u64> = results
        .iter()
        .filter(|r| r.verdict == mrr_screening::Verdict::Accept)
        .map(|r| r.index)
        .collect();
    let accepted_sequences: std::collections::BTreeSet<&str> = results
        .iter()
        .filter(|r| r.verdict == mrr_screening::Verdict::Accept)
        .map(|r| r.id.split_once(':').unwrap().0)
        .collect();
    assert!(accepted_sequences.len() >= 2, "{accepted_sequences:?}");
    let ranking = mrr_screening::rank_accepted(&results, &mrr_screening::Weights::default());
    let mut ranked: Vec<u64> = ranking.ranked.iter().map(|r| r.index).collect();
    ranked.sort_unstable();
    let mut want = accepted.clone();
    want.sort_unstable();
    assert_eq!(ranked, want, "the ranking holds exactly the accepted");
    // Weighing mass alone orders them by mass, lightest first.
    let by_mass = mrr_screening::rank_accepted(
        &results,
        &mrr_screening::Weights {
            mass: 1.0,
            modules: 0.0,
            torque: 0.0,
            manipulability: 0.0,
            reach: 0.0,
        },
    );
    let mass_of = |i: u64| results.iter().find(|r| r.index == i).unwrap().mass_kg;
    let masses: Vec<f64> = by_mass.ranked.iter().map(|r| mass_of(r.index)).collect();
    assert!(masses.windows(2).all(|w| w[0] <= w[1]), "{masses:?}");
}

/// A point with a tool axis and tolerance, for [`Config::task_axes`].
fn axis_goal(
    axis: Vector3<f64>,
    mm: f64,
    deg: f64,
) -> (Option<Vector3<f64>>, mrr_catalog::Tolerance) {
    (
        Some(axis),
        mrr_catalog::Tolerance {
            position: mm * 1e-3,
            angle: deg.to_radians(),
        },
    )
}

#[test]
fn a_tool_axis_is_met_where_the_arm_can_point_it_and_refused_where_it_cannot() {
    // A 6-joint arm and a target it reaches by construction: the tool
    // centre point and z axis of joint values inside its limits.
    let asm = resolve(catalog(), "thesis-wrist:AA-RA-RA-RA-RR-AA").unwrap();
    let m = Model::new(&asm).unwrap();
    let limits: Vec<(f64, f64)> = m.limits().collect();
    let mut q = vec![0.0; 6];
    joint_sample(777, &limits, &mut q);
    for (x, (lo, hi)) in q.iter_mut().zip(&limits) {
        *x = 0.5 * (lo + hi) + 0.5 * (*x - 0.5 * (lo + hi));
    }
    let t = m.tool_pose(&q);
    let axis = t.rot.column(2).into_owned();
    let posed = Config {
        collision: false,
        task_points: vec![("p".into(), t.pos)],
        task_axes: vec![axis_goal(axis, 0.5, 2.0)],
        ..cfg(64)
    };
    let r = screen_assembly(&asm, 0, &posed).unwrap();
    let p = &r.task.as_ref().unwrap().points[0];
    assert!(p.reachable, "{p:?}");
    // The forward kinematics of the solution confirms both tolerances.
    let got = m.tool_pose(p.q.as_ref().unwrap());
    assert!((got.pos - t.pos).norm() <= 5e-4);
    let angle = got.rot.column(2).dot(&axis).clamp(-1.0, 1.0).acos();
    assert!(angle <= 2f64.to_radians(), "{angle}");
    assert!((angle - p.axis_error_rad.unwrap()).abs() < 1e-9);

    // A 3-joint arm positions its tool, and its orientation follows: at a
    // point it reaches, each position solution has one tool axis. An axis
    // 30 deg or more from all of them is refused under the pose rows, and
    // ignored under the position rows, the 3-joint default.
    let puma = resolve(catalog(), "puma").unwrap();
    let pm = Model::new(&puma).unwrap();
    let target = pm.tool_pose(&[0.3, 0.5, 0.4]).pos;
    let sols = pm.ik_solutions(
        &mrr_kinematics::IkTarget::Position(target),
        &mrr_kinematics::PoseIkOptions::default(),
        1e-9,
        &mut |_| true,
    );
    assert!(!sols.is_empty());
    let zs: Vec<Vector3<f64>> = sols
        .iter()
        .map(|s| pm.tool_pose(&s.q).rot.column(2).into_owned())
        .collect();
    let far = [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        -Vector3::x(),
        -Vector3::y(),
        -Vector3::z(),
    ]
    .into_iter()
    .find(|a| zs.iter().all(|z| z.dot(a) < 30f64.to_radians().cos()))
    .expect("an axis far from every solution's");
    let at = |task| Config {
        collision: false,
        task,
        task_points: vec![("p".into(), target)],
        task_axes: vec![axis_goal(far, 0.5, 2.0)],
        ..cfg(64)
    };
    let posed = screen_assembly(&puma, 0, &at(Some(Task::Pose))).unwrap();
    assert!(!posed.task.as_ref().unwrap().points[0].reachable);
    let placed = screen_assembly(&puma, 0, &at(None)).unwrap();
    let p = &placed.task.as_ref().unwrap().points[0];
    assert!(p.reachable && p.axis_error_rad.is_none(), "{p:?}");
}

#[test]
fn the_key_twist_search_frees_an_arm_that_hangs_below_the_floor_and_names_its_twists() {
    let e = Enumeration::new(catalog(), "thesis").unwrap();
    let id = "thesis:AR-AR-AR";
    let asm = resolve(catalog(), id).unwrap();
    let index = (0..e.len()).find(|&i| e.id(i).unwrap() == id).unwrap();
    let base = Config {
        coarse: mrr_screening::COARSE_SAMPLES,
        ..cfg(256)
    };
    // Without the search: its layout's twists hang the arm below the floor.
    let mut own = vec![screen_assembly(&asm, index, &base).unwrap()];
    classify(&mut own);
    assert_eq!(own[0].verdict, mrr_screening::Verdict::Reject);
    assert!(own[0].home_floor.is_some());
    assert_eq!(own[0].twists_tried, None);
    // With it: every one-mate change its keyways allow is tried (6 mates,
    // 3 other quarter turns each), and those that pass are named.
    let searched = Config {
        twist_search: true,
        ..base.clone()
    };
    let mut r = screen_range(&e, index..index + 1, &searched, &|| {}).unwrap();
    classify(&mut r);
    let r = &r[0];
    assert_eq!(r.twists_tried, Some(18));
    assert_eq!(r.verdict, mrr_screening::Verdict::Accept, "{:?}", r.reasons);
    assert!(r.id.starts_with("thesis:AR-AR-AR@"), "{}", r.id);
    assert_eq!(r.twists_that_work.first(), Some(&r.id));
    // Each named id, resolved on its own and screened without the search,
    // passes: the search reports what an independent run confirms.
    for w in &r.twists_that_work {
        let a = resolve(catalog(), w).unwrap();
        let mut alone = vec![screen_assembly(&a, index, &base).unwrap()];
        classify(&mut alone);
        assert_ne!(
            alone[0].verdict,
            mrr_screening::Verdict::Reject,
            "{w}: {:?}",
            alone[0].reasons
        );
        assert!(alone[0].home_floor.is_none(), "{w}");
    }
    // With the back-seat task no change reaches the screws, and the reason
    // says the search was made.
    let task = Config {
        twist_search: true,
        coarse: mrr_screening::COARSE_SAMPLES,
        ..back_seat(0.0)
    };
    let mut t = screen_range(&e, index..index + 1, &task, &|| {}).unwrap();
    classify(&mut t);
    assert_eq!(t[0].verdict, mrr_screening::Verdict::Reject);
    assert!(t[0].twists_that_work.is_empty());
    assert!(
        t[0].reasons
            .iter()
            .any(|x| x.contains("no other key twist at one mate passes either (18 tried)")),
        "{:?}",
        t[0].reasons
    );
}
