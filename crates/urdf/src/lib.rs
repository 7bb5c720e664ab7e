//! URDF export of a modular robot's kinematic model, through urdf-rs. The
//! only crate that knows URDF.
//!
//! Every part of the model becomes a link (`base`, `j1_stator`, `j1_rotor`,
//! `j1_bracket`, `l1`, ..., `tool`, `tcp`), with its inertial, and one
//! primitive as both visual and collision geometry (tubes as their outer
//! cylinder: URDF has no hollow primitive). Joints between parts are fixed,
//! except stator to rotor: revolute, about the rotor's z axis, with the
//! catalog range as limits, the rated output torque as effort and the rated
//! output speed as velocity.
//!
//! ```
//! let catalog = mrr_catalog::embedded().unwrap();
//! let asm = mrr_assembly::resolve(&catalog, "puma").unwrap();
//! let model = mrr_kinematics::Model::new(&asm).unwrap();
//! let xml = mrr_urdf::to_string(&model, "puma").unwrap();
//! assert!(xml.contains(r#"<joint name="j1" type="revolute">"#));
//! ```

use mrr_kinematics::{Model, PartJoint, Pose, Shape};
use urdf_rs as u;

/// Why a URDF could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// urdf-rs failed to serialize the robot.
    #[error("cannot write the URDF of `{robot}`")]
    Write {
        /// Robot name.
        robot: String,
        /// The cause.
        #[source]
        source: u::UrdfError,
    },
}

/// URDF origin of a pose: xyz and fixed-axis roll, pitch, yaw
/// (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn origin(p: &Pose) -> u::Pose {
    let (r, pi, y) = rpy(&p.rot);
    u::Pose {
        xyz: u::Vec3(clean3([p.pos.x, p.pos.y, p.pos.z])),
        rpy: u::Vec3(clean3([r, pi, y])),
    }
}

/// Roll, pitch, yaw of a rotation matrix, by atan2 throughout: nalgebra's
/// `euler_angles` takes the pitch from an arcsine, which loses half the
/// digits near +-90 deg (1e-8 rad) where modular assemblies often sit.
pub fn rpy(r: &nalgebra::Matrix3<f64>) -> (f64, f64, f64) {
    let cp = r[(0, 0)].hypot(r[(1, 0)]);
    let pitch = (-r[(2, 0)]).atan2(cp);
    if cp > 1e-9 {
        (
            r[(2, 1)].atan2(r[(2, 2)]),
            pitch,
            r[(1, 0)].atan2(r[(0, 0)]),
        )
    } else {
        // Gimbal lock: only roll -+ yaw is defined; put it all in yaw.
        (0.0, pitch, (-r[(0, 1)]).atan2(r[(1, 1)]))
    }
}

/// Round off float noise (|x| < 1e-15 to 0) so that files are stable.
fn clean(x: f64) -> f64 {
    if x.abs() < 1e-15 { 0.0 } else { x }
}

fn clean3(v: [f64; 3]) -> [f64; 3] {
    [clean(v[0]), clean(v[1]), clean(v[2])]
}

fn geometry(s: &Shape) -> u::Geometry {
    match *s {
        Shape::Cylinder { radius, length } => u::Geometry::Cylinder { radius, length },
        Shape::Tube {
            outer_radius,
            length,
            ..
        } => u::Geometry::Cylinder {
            radius: outer_radius,
            length,
        },
        Shape::Box { size } => u::Geometry::Box {
            size: u::Vec3([size.x, size.y, size.z]),
        },
    }
}

fn material_for(name: &str) -> &'static str {
    if name.ends_with("_rotor") || name.ends_with("_bracket") {
        "rotor"
    } else if name.ends_with("_stator") {
        "housing"
    } else {
        "link"
    }
}

/// The robot of a model.
pub fn to_robot(model: &Model, name: &str) -> u::Robot {
    let q0 = vec![0.0; model.dof()];
    let mut frames = vec![Pose::IDENTITY; model.dof()];
    let mut poses = vec![Pose::IDENTITY; model.parts.len()];
    model.part_poses(&q0, &mut frames, &mut poses);
    let materials: Vec<u::Material> = [
        ("housing", [0.75, 0.75, 0.78, 1.0]),
        ("rotor", [0.25, 0.25, 0.3, 1.0]),
        ("link", [0.85, 0.6, 0.2, 1.0]),
    ]
    .iter()
    .map(|(n, rgba)| u::Material {
        name: (*n).into(),
        color: Some(u::Color {
            rgba: u::Vec4(*rgba),
        }),
        texture: None,
    })
    .collect();
    let mut links = Vec::with_capacity(model.parts.len());
    let mut joints = Vec::with_capacity(model.parts.len());
    for (k, part) in model.parts.iter().enumerate() {
        let inertial = match &part.inertial {
            Some(mp) => u::Inertial {
                origin: u::Pose {
                    xyz: u::Vec3(clean3([mp.com.x, mp.com.y, mp.com.z])),
                    rpy: u::Vec3([0.0; 3]),
                },
                mass: u::Mass { value: mp.mass },
                inertia: u::Inertia {
                    ixx: clean(mp.inertia[(0, 0)]),
                    ixy: clean(mp.inertia[(0, 1)]),
                    ixz: clean(mp.inertia[(0, 2)]),
                    iyy: clean(mp.inertia[(1, 1)]),
                    iyz: clean(mp.inertia[(1, 2)]),
                    izz: clean(mp.inertia[(2, 2)]),
                },
            },
            None => u::Inertial::default(),
        };
        let (visual, collision) = match &part.geometry {
            Some(g) => {
                let o = u::Pose {
                    xyz: u::Vec3(clean3([g.center.x, g.center.y, g.center.z])),
                    rpy: u::Vec3([0.0; 3]),
                };
                let material = Some(u::Material {
                    name: material_for(&part.name).into(),
                    color: None,
                    texture: None,
                });
                (
                    vec![u::Visual {
                        name: None,
                        origin: o.clone(),
                        geometry: geometry(&g.shape),
                        material,
                    }],
                    vec![u::Collision {
                        name: None,
                        origin: o,
                        geometry: geometry(&g.shape),
                    }],
                )
            }
            None => (vec![], vec![]),
        };
        links.push(u::Link {
            name: part.name.clone(),
            inertial,
            visual,
            collision,
        });
        let Some(parent) = part.parent else { continue };
        let rel = poses[parent].inverse() * poses[k];
        let (joint_type, jname, limit) = match part.joint {
            PartJoint::Revolute(i) => {
                let j = &model.joints[i];
                let limit = u::JointLimit {
                    lower: j.lower,
                    upper: j.upper,
                    effort: j.effort,
                    velocity: j.velocity,
                    ..Default::default()
                };
                (u::JointType::Revolute, j.name.clone(), limit)
            }
            _ => (
                u::JointType::Fixed,
                format!("{}_to_{}", model.parts[parent].name, part.name),
                u::JointLimit::default(),
            ),
        };
        joints.push(u::Joint {
            name: jname,
            joint_type,
            origin: origin(&rel),
            parent: u::LinkName {
                link: model.parts[parent].name.clone(),
            },
            child: u::LinkName {
                link: part.name.clone(),
            },
            axis: u::Axis {
                xyz: u::Vec3([0.0, 0.0, 1.0]),
            },
            limit,
            calibration: None,
            dynamics: None,
            mimic: None,
            safety_controller: None,
        });
    }
    u::Robot {
        name: name.to_owned(),
        version: None,
        links,
        joints,
        materials,
    }
}

/// The URDF text of a model.
pub fn to_string(model: &Model, name: &str) -> Result<String, Error> {
    u::write_to_string(&to_robot(model, name)).map_err(|source| Error::Write {
        robot: name.to_owned(),
        source,
    })
}
