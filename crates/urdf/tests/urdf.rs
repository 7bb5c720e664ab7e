//! URDF read back with urdf-rs equals the model; URDF forward kinematics
//! (child = parent * origin * Rot(axis, q)) equals the model's; urdfdom's
//! `check_urdf` accepts every thesis assembly.

use mrr_assembly::{Enumeration, resolve};
use mrr_kinematics::{Model, PartJoint, Pose};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::HashMap;
use std::path::PathBuf;

fn models() -> Vec<Model> {
    let cat = mrr_catalog::embedded().unwrap();
    let mut v: Vec<Model> = Enumeration::new(&cat, "thesis")
        .unwrap()
        .iter()
        .map(|a| Model::new(&a.unwrap()).unwrap())
        .collect();
    for n in ["puma", "scara", "puma6", "esi-config1", "esi-config2"] {
        v.push(Model::new(&resolve(&cat, n).unwrap()).unwrap());
    }
    v
}

fn pose_of(o: &urdf_rs::Pose) -> Pose {
    let r = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
    Pose::new(*r.matrix(), Vector3::new(o.xyz[0], o.xyz[1], o.xyz[2]))
}

/// Poses of all links by URDF semantics at joint values `q` (by joint name).
fn urdf_fk(robot: &urdf_rs::Robot, q: &HashMap<String, f64>) -> HashMap<String, Pose> {
    let mut poses: HashMap<String, Pose> = HashMap::new();
    let children: std::collections::HashSet<_> =
        robot.joints.iter().map(|j| j.child.link.clone()).collect();
    let root = robot
        .links
        .iter()
        .find(|l| !children.contains(&l.name))
        .unwrap();
    poses.insert(root.name.clone(), Pose::IDENTITY);
    // Joints are written parents first.
    for j in &robot.joints {
        let parent = poses[&j.parent.link];
        let mut t = parent * pose_of(&j.origin);
        if j.joint_type == urdf_rs::JointType::Revolute {
            let axis = nalgebra::Unit::new_normalize(Vector3::new(
                j.axis.xyz[0],
                j.axis.xyz[1],
                j.axis.xyz[2],
            ));
            let r = Rotation3::from_axis_angle(&axis, q[&j.name]);
            t = t * Pose::new(*r.matrix(), Vector3::zeros());
        }
        poses.insert(j.child.link.clone(), t);
    }
    poses
}

#[test]
fn urdf_read_back_equals_the_model() {
    for m in models() {
        let xml = mrr_urdf::to_string(&m, &m.id).unwrap();
        let robot = urdf_rs::read_from_string(&xml).unwrap();
        assert_eq!(robot.links.len(), m.parts.len(), "{}", m.id);
        for (link, part) in robot.links.iter().zip(&m.parts) {
            assert_eq!(link.name, part.name);
            if let Some(mp) = &part.inertial {
                assert!((link.inertial.mass.value - mp.mass).abs() < 1e-12);
                let c = &link.inertial.origin.xyz;
                assert!((Vector3::new(c[0], c[1], c[2]) - mp.com).norm() < 1e-12);
                let i = &link.inertial.inertia;
                let im = Matrix3::new(
                    i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
                );
                assert!((im - mp.inertia).abs().max() < 1e-12);
            }
        }
        let revolute: Vec<_> = robot
            .joints
            .iter()
            .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
            .collect();
        assert_eq!(revolute.len(), m.dof());
        for (j, mj) in revolute.iter().zip(&m.joints) {
            assert_eq!(j.name, mj.name);
            assert_eq!(j.axis.xyz.0, [0.0, 0.0, 1.0]);
            assert_eq!((j.limit.lower, j.limit.upper), (mj.lower, mj.upper));
            assert_eq!((j.limit.effort, j.limit.velocity), (mj.effort, mj.velocity));
        }
        // Kinematics through the URDF's origins and axes.
        for k in 0..5 {
            let q: Vec<f64> = m
                .joints
                .iter()
                .enumerate()
                .map(|(i, j)| {
                    j.lower
                        + (j.upper - j.lower)
                            * (0.1 + 0.8 * (((k * 5 + i) as f64) * 0.61).sin().abs())
                })
                .collect();
            let by_name: HashMap<String, f64> = m
                .joints
                .iter()
                .zip(&q)
                .map(|(j, v)| (j.name.clone(), *v))
                .collect();
            let poses = urdf_fk(&robot, &by_name);
            let mut frames = vec![Pose::IDENTITY; m.dof()];
            let mut ours = vec![Pose::IDENTITY; m.parts.len()];
            m.part_poses(&q, &mut frames, &mut ours);
            for (part, p) in m.parts.iter().zip(&ours) {
                assert!(
                    poses[&part.name].max_diff(p) < 1e-9,
                    "{}: link {} differs",
                    m.id,
                    part.name
                );
            }
            assert!(poses["tcp"].max_diff(&m.tool_pose(&q)) < 1e-9);
        }
        assert!(m.parts.iter().any(|p| matches!(p.joint, PartJoint::Root)));
    }
}

#[test]
fn check_urdf_accepts_every_thesis_assembly() {
    let found = std::process::Command::new("check_urdf")
        .arg("--help")
        .output()
        .is_ok();
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install check_urdf (Debian liburdfdom-tools)"
        );
        eprintln!(
            "check_urdf not installed (apt-get install liburdfdom-tools): skipping outside CI"
        );
        return;
    }
    let dir: PathBuf = std::env::temp_dir().join(format!("mrr-urdf-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cat = mrr_catalog::embedded().unwrap();
    let e = Enumeration::new(&cat, "thesis").unwrap();
    assert_eq!(e.len(), 64);
    for a in e.iter() {
        let a = a.unwrap();
        let m = Model::new(&a).unwrap();
        let path = dir.join(format!("{}.urdf", a.id.replace(':', "_")));
        std::fs::write(&path, mrr_urdf::to_string(&m, &a.id).unwrap()).unwrap();
        let out = std::process::Command::new("check_urdf")
            .arg(&path)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && text.contains("Successfully Parsed"),
            "{}: {text}{}",
            a.id,
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(text.contains("root Link: base"), "{}", a.id);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fixed_joints_carry_no_limit_massless_links_no_inertial_and_revolute_joints_their_friction() {
    let cat = mrr_catalog::embedded().unwrap();
    for m in models() {
        let xml = mrr_urdf::to_string(&m, &m.id).unwrap();
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"utf-8\"?>"));
        for block in xml.split("<joint ").skip(1) {
            let block = &block[..block.find("</joint>").unwrap()];
            if block.contains("type=\"fixed\"") {
                assert!(
                    !block.contains("<limit") && !block.contains("<dynamics"),
                    "{block}"
                );
            }
        }
        // The tcp is a frame: a bare link, no zero-mass inertial.
        assert!(xml.contains("<link name=\"tcp\"/>"), "{}", m.id);
        assert!(!xml.contains("<mass value=\"0\""), "{}", m.id);
        let robot = urdf_rs::read_from_string(&xml).unwrap();
        for j in &m.joints {
            // Friction referred to the output through the gear: the
            // harmonic drive's output-side figures plus the motor's, N^2
            // times (viscous) and N times (Coulomb).
            let spec = cat.module(&j.module).unwrap().joint.as_ref().unwrap();
            let n = spec.drive.ratio;
            let damping = spec.drive.viscous_friction + n * n * spec.motor.viscous_friction;
            let friction = spec.drive.coulomb_friction + n * spec.motor.coulomb_friction;
            let u = robot.joints.iter().find(|u| u.name == j.name).unwrap();
            let d = u.dynamics.as_ref().expect("dynamics");
            assert!((d.damping - damping).abs() < 1e-12 && (d.friction - friction).abs() < 1e-12);
        }
    }
}
