//! The kinematic model of a serial assembly: joint axes, body frames, parts
//! (the URDF links) with their inertials and geometry, and the tool.
//!
//! Frames. The root frame is the base flange's. Body 0 is everything fixed
//! to it; body `i` is everything that joint `i` moves: its rotor, bracket,
//! the tubes after it and the next joint's stator. Body `i`'s frame is joint
//! `i`'s module frame (z on the joint axis), turned by `q_i`.
//!
//! Mass properties. Every part is a catalog solid with its mass spread
//! uniformly through its primitive envelope: a joint's stator is its housing
//! cylinder (or box) less the rotor slab, carrying the module's rotational
//! mass less its rotor mass; the rotor slab carries the rotor mass; a
//! pivotal joint's yoke carries the pivotal minus the rotational mass of
//! thesis table 2.5; tubes are hollow cylinders; flanges solid discs. A
//! body's inertia is the parts' combined by the parallel-axis theorem.

use crate::error::Error;
use crate::pose::{JointOrigin, Pose};
use mrr_assembly::{Assembly, JointKind, Mate, Visit};
use mrr_catalog::{Module, Role, Shape, Solid};
use nalgebra::{Matrix3, Vector3};

/// Mass, centre of mass and inertia about the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProps {
    /// kg.
    pub mass: f64,
    /// Centre of mass, m, in the owning frame.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, kg m^2, in the owning frame's axes.
    pub inertia: Matrix3<f64>,
}

impl MassProps {
    /// Nothing.
    pub const ZERO: MassProps = MassProps {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// Expressed in a frame where the owning frame is `pose`.
    pub fn transformed(&self, pose: &Pose) -> MassProps {
        MassProps {
            mass: self.mass,
            com: pose.transform_point(&self.com),
            inertia: pose.rot * self.inertia * pose.rot.transpose(),
        }
    }

    /// Two bodies combined (both in the same frame).
    pub fn combine(&self, o: &MassProps) -> MassProps {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return MassProps::ZERO;
        }
        let com = (self.com * self.mass + o.com * o.mass) / m;
        let shift = |mp: &MassProps| {
            let d = mp.com - com;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mp.mass
        };
        MassProps {
            mass: m,
            com,
            inertia: self.inertia + o.inertia + shift(self) + shift(o),
        }
    }
}

/// A primitive for visual and collision geometry, placed in its part frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// The primitive (axis along its own z).
    pub shape: Shape,
    /// Where its centre sits in the part frame (axes aligned with the part's).
    pub center: Vector3<f64>,
}

/// How a part hangs from its parent in the URDF tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartJoint {
    /// The root part.
    Root,
    /// Rigidly fixed to its parent part.
    Fixed,
    /// Moved by this joint (index into [`Model::joints`]).
    Revolute(usize),
}

/// A rigid part of the robot: one URDF link.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Stable name: `base`, `j1_stator`, `j1_rotor`, `j1_bracket`, `l1`, `tool`, `tcp`.
    pub name: String,
    /// The module it belongs to (empty for the tool centre point).
    pub module: String,
    /// The body that carries it.
    pub body: usize,
    /// The part frame in its body's frame.
    pub offset: Pose,
    /// Parent part in the URDF tree.
    pub parent: Option<usize>,
    /// The joint to the parent.
    pub joint: PartJoint,
    /// Inertial in the part frame; `None` for massless frames (the TCP).
    pub inertial: Option<MassProps>,
    /// Visual and collision geometry.
    pub geometry: Option<Geometry>,
}

/// One actuated joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Instance name (`j1`, ...).
    pub name: String,
    /// Catalog module.
    pub module: String,
    /// Rotational or pivotal, from the geometry.
    pub kind: JointKind,
    /// Input and output ports used.
    pub ports: (String, String),
    /// Lower limit, rad.
    pub lower: f64,
    /// Upper limit, rad.
    pub upper: f64,
    /// Rated output torque, N m (URDF effort).
    pub effort: f64,
    /// Peak output torque, N m.
    pub peak_effort: f64,
    /// Rated output speed, rad/s (URDF velocity).
    pub velocity: f64,
    /// Viscous friction referred to the output, N m s/rad: the harmonic
    /// drive's output-side F_ld plus the motor's F_md through the gear,
    /// N^2 F_md (URDF dynamics damping).
    pub damping: f64,
    /// Coulomb friction referred to the output, N m: F_ls + N F_ms (URDF
    /// dynamics friction).
    pub friction: f64,
}

/// The kinematic and mass model of a serial assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Assembly id.
    pub id: String,
    /// The joints, base to tool.
    pub joints: Vec<Joint>,
    /// Joint `i`'s frame at q = 0 in body `i`'s parent frame (body i-1).
    pub(crate) origins: Vec<JointOrigin>,
    /// The tool centre point in the last body's frame.
    pub(crate) tool: Pose,
    /// Mass properties of bodies 0..=n, each in its own frame.
    pub bodies: Vec<MassProps>,
    /// The URDF links, parents before children.
    pub parts: Vec<Part>,
}

fn solid_part(solid: &Solid) -> (MassProps, Geometry) {
    let mp = MassProps {
        mass: solid.mass,
        com: solid.center,
        inertia: solid.shape.inertia(solid.mass),
    };
    (
        mp,
        Geometry {
            shape: solid.shape,
            center: solid.center,
        },
    )
}

/// The frame of a mated child: `parent_port * Rz(twist) * Rx(pi) * child_port^-1`.
pub fn mate_transform(parent_port: &Pose, twist: f64, child_port: &Pose) -> Pose {
    let flip = Pose {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
        pos: Vector3::zeros(),
    };
    parent_port * &Pose::rot_z(twist) * flip * child_port.inverse()
}

/// The checks a model needs of its assembly: serial (every instance
/// carries at most one child), ending in a tool flange, with a joint.
/// Returns the number of joints and, per visit, the mate its output port
/// takes part in.
fn serial<'a, 'c>(
    asm: &Assembly<'c>,
    visits: &[Visit<'a, 'c>],
) -> Result<(usize, Vec<Option<&'a Mate<'c>>>), Error> {
    let mut children = vec![0usize; visits.len()];
    let mut out_mates = vec![None; visits.len()];
    for v in visits {
        if let Some((p, mate)) = v.parent {
            children[p] += 1;
            out_mates[p] = Some(mate);
        }
    }
    if let Some(i) = children.iter().position(|&c| c > 1) {
        return Err(Error::NotSerial {
            assembly: asm.id.clone(),
            instance: visits[i].node.name.clone(),
            children: children[i],
        });
    }
    let last = visits
        .last()
        .map(|v| v.node)
        .ok_or_else(|| Error::NoJoint {
            assembly: asm.id.clone(),
        })?;
    if last.module.role != Role::Tool {
        return Err(Error::NoTool {
            assembly: asm.id.clone(),
            instance: last.name.clone(),
        });
    }
    let n = visits
        .iter()
        .filter(|v| v.node.module.role == Role::Joint)
        .count();
    if n == 0 {
        return Err(Error::NoJoint {
            assembly: asm.id.clone(),
        });
    }
    Ok((n, out_mates))
}

/// A model under construction: what the walk from the base has placed.
struct Walk {
    id: String,
    joints: Vec<Joint>,
    origins: Vec<JointOrigin>,
    parts: Vec<Part>,
    /// Per visit: the module frame in the root frame at q = 0, the body
    /// that carries its output side, and the part that carries it.
    world: Vec<Pose>,
    out_body: Vec<usize>,
    out_part: Vec<usize>,
    /// Root-frame pose of each body frame at q = 0.
    body_world: Vec<Pose>,
    tool: Pose,
}

/// Where a visited module sits: its frame in the root frame at q = 0, the
/// body it is fixed to, and its fixed part's index.
#[derive(Clone, Copy)]
struct Placed {
    world: Pose,
    body: usize,
    fixed: usize,
}

impl Walk {
    /// Place a module by its mate and add its fixed part (a joint's stator,
    /// or the whole tube or flange).
    fn place(&mut self, v: &Visit<'_, '_>) -> Placed {
        let m: &Module = v.node.module;
        let (world, body, parent_part) = match v.parent {
            None => (Pose::IDENTITY, 0, None),
            Some((p, mate)) => {
                let t = self.world[p]
                    * mate_transform(
                        &Pose::from_isometry(&mate.parent_port.frame),
                        mate.twist,
                        &Pose::from_isometry(&mate.child_port.frame),
                    );
                (t, self.out_body[p], Some(self.out_part[p]))
            }
        };
        self.world.push(world);
        let (mp, geom) = solid_part(&m.fixed_solid());
        let name = if m.role == Role::Joint {
            format!("{}_stator", v.node.name)
        } else {
            v.node.name.clone()
        };
        let fixed = self.parts.len();
        self.parts.push(Part {
            name,
            module: m.name.clone(),
            body,
            offset: self.body_world[body].inverse() * world,
            parent: parent_part,
            joint: if parent_part.is_some() {
                PartJoint::Fixed
            } else {
                PartJoint::Root
            },
            inertial: Some(mp),
            geometry: Some(geom),
        });
        Placed { world, body, fixed }
    }

    /// The output side of a module stays on its body and fixed part.
    fn carry_on(&mut self, at: Placed) {
        self.out_body.push(at.body);
        self.out_part.push(at.fixed);
    }

    /// A joint: its range from the output port it uses, a new body, the
    /// rotor part, and a pivotal joint's bracket.
    fn joint(
        &mut self,
        v: &Visit<'_, '_>,
        at: Placed,
        out_mate: Option<&Mate<'_>>,
    ) -> Result<(), Error> {
        let m: &Module = v.node.module;
        let (Some(spec), Some(rotor)) = (m.joint.as_ref(), m.rotor_solid()) else {
            return Err(Error::NotAJointModule {
                assembly: self.id.clone(),
                module: m.name.clone(),
            });
        };
        let out_port = out_mate.map(|mm| mm.parent_port);
        let range = self.range(v, m, out_port)?;
        let i = self.joints.len();
        self.joints.push(Joint {
            name: v.node.name.clone(),
            module: m.name.clone(),
            kind: out_port.map_or(JointKind::Rotational, JointKind::of_output),
            ports: (
                v.parent
                    .map(|(_, mm)| mm.child_port.name.clone())
                    .unwrap_or_default(),
                out_port.map(|p| p.name.clone()).unwrap_or_default(),
            ),
            lower: range.0,
            upper: range.1,
            effort: spec.output.rated_torque,
            peak_effort: spec.output.peak_torque,
            velocity: spec.output.rated_speed,
            damping: spec.drive.viscous_friction
                + spec.drive.ratio * spec.drive.ratio * spec.motor.viscous_friction,
            friction: spec.drive.coulomb_friction + spec.drive.ratio * spec.motor.coulomb_friction,
        });
        self.origins.push(JointOrigin::new(
            self.body_world[at.body].inverse() * at.world,
        ));
        self.body_world.push(at.world);
        let body = i + 1;
        let (mp, geom) = solid_part(&rotor);
        let rotor_ix = self.parts.len();
        self.parts.push(Part {
            name: format!("{}_rotor", v.node.name),
            module: m.name.clone(),
            body,
            offset: Pose::IDENTITY,
            parent: Some(at.fixed),
            joint: PartJoint::Revolute(i),
            inertial: Some(mp),
            geometry: Some(geom),
        });
        if let Some(b) = out_port
            .and_then(|p| p.bracket.as_ref())
            .filter(|b| b.mass > 0.0)
        {
            let (mp, geom) = solid_part(b);
            self.parts.push(Part {
                name: format!("{}_bracket", v.node.name),
                module: m.name.clone(),
                body,
                offset: Pose::IDENTITY,
                parent: Some(rotor_ix),
                joint: PartJoint::Fixed,
                inertial: Some(mp),
                geometry: Some(geom),
            });
        }
        self.out_body.push(body);
        self.out_part.push(rotor_ix);
        Ok(())
    }

    /// A joint's range: that of the output port carrying the next body; a
    /// joint with nothing after it takes its module's first range, or a
    /// full turn.
    fn range(
        &self,
        v: &Visit<'_, '_>,
        m: &Module,
        out_port: Option<&mrr_catalog::Port>,
    ) -> Result<(f64, f64), Error> {
        match out_port {
            Some(p) => p.range.ok_or_else(|| Error::NoRange {
                assembly: self.id.clone(),
                joint: v.node.name.clone(),
                port: p.name.clone(),
            }),
            None => Ok(m
                .ports
                .iter()
                .filter_map(|p| p.range)
                .next()
                .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI))),
        }
    }

    /// The tool flange: the tool centre point, as a massless `tcp` part.
    fn tool(&mut self, m: &Module, at: Placed) {
        let tcp = m.tcp.unwrap_or_else(Vector3::zeros);
        let tcp_world = at.world * Pose::translation(tcp.x, tcp.y, tcp.z);
        self.tool = self.body_world[at.body].inverse() * tcp_world;
        self.parts.push(Part {
            name: "tcp".into(),
            module: String::new(),
            body: at.body,
            offset: self.tool,
            parent: Some(at.fixed),
            joint: PartJoint::Fixed,
            inertial: None,
            geometry: None,
        });
        self.carry_on(at);
    }

    /// The model: each body's mass properties from its parts.
    fn finish(self) -> Model {
        let mut bodies = vec![MassProps::ZERO; self.joints.len() + 1];
        for p in &self.parts {
            if let Some(mp) = &p.inertial {
                bodies[p.body] = bodies[p.body].combine(&mp.transformed(&p.offset));
            }
        }
        Model {
            id: self.id,
            joints: self.joints,
            origins: self.origins,
            tool: self.tool,
            bodies,
            parts: self.parts,
        }
    }
}

impl Model {
    /// Build the model of a serial assembly: walk it from the base, place
    /// every module by its mate, and collect joints, parts and bodies.
    pub fn new(asm: &Assembly<'_>) -> Result<Model, Error> {
        let visits: Vec<_> = asm.walk().collect();
        let (n, out_mates) = serial(asm, &visits)?;
        let mut w = Walk {
            id: asm.id.clone(),
            joints: Vec::with_capacity(n),
            origins: Vec::with_capacity(n),
            parts: Vec::with_capacity(visits.len() * 2 + 1),
            world: Vec::with_capacity(visits.len()),
            out_body: Vec::with_capacity(visits.len()),
            out_part: Vec::with_capacity(visits.len()),
            body_world: vec![Pose::IDENTITY],
            tool: Pose::IDENTITY,
        };
        for v in &visits {
            let at = w.place(v);
            match v.node.module.role {
                Role::Joint => w.joint(v, at, out_mates[v.index])?,
                Role::Tool => w.tool(v.node.module, at),
                Role::Base | Role::Tube => w.carry_on(at),
            }
        }
        let mut m = w.finish();
        // A named assembly's own ranges (a test stand's) replace the ports'.
        if let Some(r) = asm.ranges() {
            for (j, &(lo, hi)) in m.joints.iter_mut().zip(r) {
                (j.lower, j.upper) = (lo, hi);
            }
        }
        Ok(m)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The tool centre point in the last body's frame.
    pub fn tool_offset(&self) -> &Pose {
        &self.tool
    }

    /// The joint origins, with their fast composition.
    pub fn joint_origins(&self) -> &[JointOrigin] {
        &self.origins
    }

    /// Joint `i`'s frame at q = 0 in its parent body's frame.
    pub fn joint_origin(&self, i: usize) -> &Pose {
        &self.origins[i].pose
    }

    /// Lower and upper limits, rad.
    pub fn limits(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.joints.iter().map(|j| (j.lower, j.upper))
    }

    /// Refuse `q` unless it has one value per joint and each lies within
    /// its joint's range (1e-12 rad of round-off allowed): the first joint
    /// outside is named with its range and kind.
    pub fn check_limits(&self, q: &[f64]) -> Result<(), Error> {
        if q.len() != self.dof() {
            return Err(Error::WrongLength {
                given: q.len(),
                dof: self.dof(),
            });
        }
        for (v, joint) in q.iter().zip(&self.joints) {
            if !(*v >= joint.lower - 1e-12 && *v <= joint.upper + 1e-12) {
                return Err(Error::OutsideRange {
                    joint: joint.name.clone(),
                    value: *v,
                    lower: joint.lower,
                    upper: joint.upper,
                    kind: joint.kind.as_str(),
                });
            }
        }
        Ok(())
    }

    /// The centre of every part's geometry (its frame origin when it has
    /// none) in the root frame at `q`, parts in order: the skeleton the
    /// reports draw.
    pub fn part_centres(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let mut frames = vec![Pose::IDENTITY; self.dof()];
        let mut poses = vec![Pose::IDENTITY; self.parts.len()];
        self.part_poses(q, &mut frames, &mut poses);
        self.parts
            .iter()
            .zip(&poses)
            .map(|(p, t)| {
                let c = t.transform_point(
                    &p.geometry
                        .as_ref()
                        .map_or(nalgebra::Vector3::zeros(), |g| g.center),
                );
                [c.x, c.y, c.z]
            })
            .collect()
    }

    /// Total mass of the moving bodies and the base.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Index of a part by name.
    pub fn part(&self, name: &str) -> Option<usize> {
        self.parts.iter().position(|p| p.name == name)
    }
}
