//! The model of a chain of Timor modules ([`mrr_assembly::TimorChain`]).
//!
//! It is placed as Timor's `to_pin_robot` places it: the base connector's
//! frame is `rotX(pi)` in the root frame (Timor's identity base placement),
//! a body sits at its connector's frame times the connector pose's
//! inverse, mated connectors differ by `rotX(pi)`, a joint's frame is its
//! parent body's frame times `poseParent`, the joint turns about its z, and
//! the child body sits at `poseChild` from it (a joint met from its child
//! body is walked backwards with the inverse poses, as Timor's graph walks
//! it). Each Timor body becomes one part with its own inertial; each joint a
//! massless part in the joint frame, so the model's bodies, the dynamics and
//! the URDF take the chain unchanged. The tool is the last module's free
//! connector, Timor's `tcp`.
//!
//! Revolute and fixed joints are modelled; a prismatic joint is refused
//! with the module's name (the model's joints turn about z).

use crate::error::Error;
use crate::model::{Geometry, Joint, MassProps, Model, Part, PartJoint};
use crate::pose::{JointOrigin, Pose};
use mrr_assembly::{JointKind, TimorChain};
use mrr_catalog::Shape;
use mrr_catalog::timor::{GeometryShape, JointType, Module};
use nalgebra::{Matrix3, Matrix4, Vector3};

/// A homogeneous matrix as a pose.
pub fn pose_of(m: &Matrix4<f64>) -> Pose {
    Pose {
        rot: m.fixed_view::<3, 3>(0, 0).into_owned(),
        pos: m.fixed_view::<3, 1>(0, 3).into_owned(),
    }
}

/// `rotX(pi)`, exactly.
const FLIP_X: Pose = Pose {
    rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
    pos: Vector3::new(0.0, 0.0, 0.0),
};

/// The primitive of a Timor geometry, where the model's shapes have one
/// (boxes and cylinders; spheres and meshes stay in the database).
fn shape_of(g: &GeometryShape) -> Option<Shape> {
    match *g {
        GeometryShape::Box { x, y, z } => Some(Shape::Box {
            size: Vector3::new(x, y, z),
        }),
        GeometryShape::Cylinder { r, z } => Some(Shape::Cylinder {
            radius: r,
            length: z,
        }),
        GeometryShape::Sphere { .. } | GeometryShape::Mesh { .. } => None,
    }
}

struct Build {
    id: String,
    joints: Vec<Joint>,
    origins: Vec<JointOrigin>,
    parts: Vec<Part>,
}

impl Build {
    fn refuse(&self, module: &str, reason: String) -> Error {
        Error::Unsupported {
            assembly: self.id.clone(),
            module: module.to_owned(),
            reason,
        }
    }

    /// Module `m`'s body `k` (instance `name`) as a part on mrr body
    /// `body` at `at`, hanging from `parent` by a fixed joint (the root
    /// part without one), and a part for each of its collision primitives;
    /// the index of the body's part.
    fn add_body(
        &mut self,
        m: &Module,
        name: &str,
        k: usize,
        body: usize,
        at: Pose,
        parent: Option<usize>,
    ) -> usize {
        let tb = &m.bodies[k];
        let ix = self.parts.len();
        self.parts.push(Part {
            name: format!("{name}.{}", tb.id),
            module: m.id.clone(),
            body,
            offset: at,
            parent,
            joint: if parent.is_some() {
                PartJoint::Fixed
            } else {
                PartJoint::Root
            },
            inertial: Some(MassProps {
                mass: tb.mass,
                com: tb.r_com,
                inertia: tb.inertia,
            }),
            geometry: None,
        });
        for (g, geom) in tb.collision.iter().enumerate() {
            if let Some(shape) = shape_of(&geom.shape) {
                self.parts.push(Part {
                    name: format!("{name}.{}.c{g}", tb.id),
                    module: m.id.clone(),
                    body,
                    offset: at * pose_of(&geom.pose),
                    parent: Some(ix),
                    joint: PartJoint::Fixed,
                    inertial: None,
                    geometry: Some(Geometry {
                        shape,
                        center: Vector3::zeros(),
                    }),
                });
            }
        }
        ix
    }

    /// The chain's module `pos` (instance `name`), entered at `entry` (its
    /// entry body, the mrr body, the pose there and the part it hangs
    /// from): its bodies and joints from the entry to the exit, then the
    /// bodies off that path. Returns the exit connector's pose, the mrr
    /// body it is on and the part it hangs from.
    fn module(
        &mut self,
        chain: &TimorChain<'_>,
        pos: usize,
        name: &str,
        entry: Entry,
    ) -> Result<(Pose, usize, usize), Error> {
        let m = chain.module(pos);
        let (entry_body, body, entry_pose, parent_part) = entry;
        // The body the chain leaves by: the next mate's, or the tool's.
        let exit = chain.mates.get(pos).map_or(chain.tool, |(from, _)| *from);
        debug_assert_eq!(exit.module, pos);
        let Some(path) = tree_path(m, entry_body, exit.body) else {
            return Err(self.refuse(&m.id, "its bodies are not joined by its joints".into()));
        };
        // Per Timor body: mrr body, pose in that body's frame, part.
        let mut placed: Vec<Option<(usize, Pose, usize)>> = vec![None; m.bodies.len()];
        let ix = self.add_body(m, name, entry_body, body, entry_pose, parent_part);
        placed[entry_body] = Some((body, entry_pose, ix));
        let last = self.walk(m, name, &path, &mut placed, (body, entry_pose, ix))?;
        self.hang_off_path(m, name, &mut placed)?;
        let (eb, ep, epart) = placed[exit.body].unwrap_or(last);
        let c = &m.bodies[exit.body].connectors[exit.connector];
        let out = ep * pose_of(&c.pose);
        self.classify(m, &path, &out);
        Ok((out, eb, epart))
    }

    /// The bodies and joints along `path` from `start` (mrr body, pose,
    /// part), each body into `placed`; where the walk ends.
    fn walk(
        &mut self,
        m: &Module,
        name: &str,
        path: &[(usize, bool)],
        placed: &mut [Option<(usize, Pose, usize)>],
        start: (usize, Pose, usize),
    ) -> Result<(usize, Pose, usize), Error> {
        let (mut body, mut at, mut cur_part) = start;
        for &(k, forward) in path {
            let j = &m.joints[k];
            let (into, out, next) = if forward {
                (pose_of(&j.parent_pose), pose_of(&j.child_pose), j.child)
            } else {
                (
                    pose_of(&j.child_pose).inverse(),
                    pose_of(&j.parent_pose).inverse(),
                    j.parent,
                )
            };
            let frame = at * into;
            match j.kind {
                JointType::Fixed => {
                    at = frame * out;
                    cur_part = self.add_body(m, name, next, body, at, Some(cur_part));
                }
                JointType::Prismatic => {
                    return Err(self.refuse(
                        &m.id,
                        format!(
                            "joint `{}` is prismatic; the model's joints are revolute",
                            j.id
                        ),
                    ));
                }
                JointType::Revolute => {
                    let i = self.joints.len();
                    self.origins.push(JointOrigin::new(frame));
                    self.joints.push(Joint {
                        name: format!("{name}.{}", j.id),
                        module: m.id.clone(),
                        kind: JointKind::Rotational,
                        ports: (String::new(), String::new()),
                        lower: j.lower,
                        upper: j.upper,
                        effort: j.peak_torque,
                        peak_effort: j.peak_torque,
                        velocity: j.velocity,
                        damping: j.friction_viscous,
                        friction: j.friction_coulomb,
                    });
                    body = i + 1;
                    let jp = self.parts.len();
                    self.parts.push(Part {
                        name: format!("{name}.{}", j.id),
                        module: m.id.clone(),
                        body,
                        offset: Pose::IDENTITY,
                        parent: Some(cur_part),
                        joint: PartJoint::Revolute(i),
                        inertial: None,
                        geometry: None,
                    });
                    at = out;
                    cur_part = self.add_body(m, name, next, body, at, Some(jp));
                }
            }
            placed[next] = Some((body, at, cur_part));
        }
        Ok((body, at, cur_part))
    }

    /// Bodies off the path hang from it by fixed joints only.
    fn hang_off_path(
        &mut self,
        m: &Module,
        name: &str,
        placed: &mut [Option<(usize, Pose, usize)>],
    ) -> Result<(), Error> {
        let mut grew = true;
        while grew {
            grew = false;
            for j in &m.joints {
                let (from, to, fwd) = match (placed[j.parent], placed[j.child]) {
                    (Some(_), None) => (j.parent, j.child, true),
                    (None, Some(_)) => (j.child, j.parent, false),
                    _ => continue,
                };
                if j.kind != JointType::Fixed {
                    return Err(self.refuse(
                        &m.id,
                        format!(
                            "joint `{}` moves a body off the chain: only serial modules are modelled",
                            j.id
                        ),
                    ));
                }
                let Some((bb, p, part)) = placed[from] else {
                    continue;
                };
                let t = if fwd {
                    p * pose_of(&j.parent_pose) * pose_of(&j.child_pose)
                } else {
                    p * pose_of(&j.child_pose).inverse() * pose_of(&j.parent_pose).inverse()
                };
                let ix = self.add_body(m, name, to, bb, t, Some(part));
                placed[to] = Some((bb, t, ix));
                grew = true;
            }
        }
        Ok(())
    }

    /// A joint is rotational when what it carries leaves along its axis
    /// (within 45 deg: the next joint's axis, or the module's exit
    /// connector's normal, `out`), pivotal otherwise.
    fn classify(&mut self, m: &Module, path: &[(usize, bool)], out: &Pose) {
        let n_here = path
            .iter()
            .filter(|(k, _)| m.joints[*k].kind == JointType::Revolute)
            .count();
        for i in self.joints.len() - n_here..self.joints.len() {
            let along = if i + 1 < self.joints.len() {
                self.origins[i + 1].pose.rot[(2, 2)]
            } else {
                out.rot[(2, 2)]
            };
            if along.abs() < std::f64::consts::FRAC_1_SQRT_2 {
                self.joints[i].kind = JointKind::Pivotal;
            }
        }
    }
}

/// Where a module is entered: its entry body, the mrr body, the body's
/// pose there, and the part it hangs from.
type Entry = (usize, usize, Pose, Option<usize>);

/// Each module's instance name: Timor names a module's second instance
/// `ID-1`, its third `ID-2`.
fn instance_names(chain: &TimorChain<'_>) -> Vec<String> {
    let mut names: Vec<String> = Vec::with_capacity(chain.modules.len());
    for pos in 0..chain.modules.len() {
        let id = &chain.module(pos).id;
        let earlier = (0..pos).filter(|&p| chain.module(p).id == *id).count();
        names.push(if earlier == 0 {
            id.clone()
        } else {
            format!("{id}-{earlier}")
        });
    }
    names
}

/// The path of joints from body `from` to body `to` in a module's tree:
/// `(joint index, forward)` steps, forward meaning parent to child.
fn tree_path(m: &Module, from: usize, to: usize) -> Option<Vec<(usize, bool)>> {
    let n = m.bodies.len();
    let mut prev: Vec<Option<(usize, usize, bool)>> = vec![None; n];
    let mut seen = vec![false; n];
    seen[from] = true;
    let mut queue = std::collections::VecDeque::from([from]);
    while let Some(b) = queue.pop_front() {
        for (k, j) in m.joints.iter().enumerate() {
            let next = if j.parent == b {
                Some((j.child, true))
            } else if j.child == b {
                Some((j.parent, false))
            } else {
                None
            };
            if let Some((c, fwd)) = next
                && !seen[c]
            {
                seen[c] = true;
                prev[c] = Some((b, k, fwd));
                queue.push_back(c);
            }
        }
    }
    if !seen[to] {
        return None;
    }
    let mut path = Vec::new();
    let mut b = to;
    while b != from {
        let (p, k, fwd) = prev[b]?;
        path.push((k, fwd));
        b = p;
    }
    path.reverse();
    Some(path)
}

impl Model {
    /// The model of a chain of Timor modules, placed as Timor places it.
    pub fn from_timor(chain: &TimorChain<'_>) -> Result<Model, Error> {
        let mut b = Build {
            id: chain.id.clone(),
            joints: Vec::new(),
            origins: Vec::new(),
            parts: Vec::new(),
        };
        let names = instance_names(chain);
        // Where the entry body of the next module sits: its mrr body, its
        // pose there, and the part it hangs from.
        let base = chain.base;
        let m0 = chain.module(0);
        let c0 = &m0.bodies[base.body].connectors[base.connector];
        let mut entry: Entry = (
            base.body,
            0usize,
            FLIP_X * pose_of(&c0.pose).inverse(),
            None::<usize>,
        );
        let mut tool = Pose::IDENTITY;
        for pos in 0..chain.modules.len() {
            let (out, eb, epart) = b.module(chain, pos, &names[pos], entry)?;
            match chain.mates.get(pos) {
                Some((_, into)) => {
                    let nm = chain.module(pos + 1);
                    let nc = &nm.bodies[into.body].connectors[into.connector];
                    entry = (
                        into.body,
                        eb,
                        out * FLIP_X * pose_of(&nc.pose).inverse(),
                        Some(epart),
                    );
                }
                None => {
                    tool = out;
                    b.parts.push(Part {
                        name: "tcp".into(),
                        module: String::new(),
                        body: eb,
                        offset: out,
                        parent: Some(epart),
                        joint: PartJoint::Fixed,
                        inertial: None,
                        geometry: None,
                    });
                }
            }
        }
        if b.joints.is_empty() {
            return Err(Error::NoJoint {
                assembly: b.id.clone(),
            });
        }
        let mut bodies = vec![MassProps::ZERO; b.joints.len() + 1];
        for p in &b.parts {
            if let Some(mp) = &p.inertial {
                bodies[p.body] = bodies[p.body].combine(&mp.transformed(&p.offset));
            }
        }
        Ok(Model {
            id: b.id,
            joints: b.joints,
            origins: b.origins,
            tool,
            bodies,
            parts: b.parts,
        })
    }
}

/// What [`space_fk`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpaceFk {
    /// Assemblies walked.
    pub assemblies: u64,
    /// Of them, modelled and sampled (the others have a joint the model
    /// refuses, or more joints than the Halton sequence has dimensions).
    pub built: u64,
    /// Tool poses computed.
    pub poses: u64,
    /// The sum of every tool position's coordinates: the same sum from
    /// another implementation of the same work says it did the same work.
    pub checksum: f64,
}

/// The joint values of sample `k` of a chain with these limits: the
/// Halton sample ([`crate::sample::joint_sample`]) within the limits, an
/// unlimited side taken at one half turn.
pub fn sample_within(k: usize, limits: &[(f64, f64)], q: &mut [f64]) {
    use std::f64::consts::PI;
    let mut clamped = [(0.0, 0.0); crate::sample::PRIMES.len()];
    for (c, &(lo, hi)) in clamped.iter_mut().zip(limits) {
        *c = (lo.max(-PI), hi.min(PI));
    }
    crate::sample::joint_sample(k, &clamped[..limits.len()], q);
}

/// Walk a Science2019 space, build every assembly's model and compute its
/// tool pose at `poses` samples ([`sample_within`]): the work a design
/// search does per candidate, and the one Timor is measured on.
pub fn space_fk(space: &mrr_assembly::Science2019<'_>, poses: usize) -> SpaceFk {
    let db = space.db();
    let mut out = SpaceFk {
        assemblies: 0,
        built: 0,
        poses: 0,
        checksum: 0.0,
    };
    let mut limits = Vec::new();
    let mut q = Vec::new();
    let mut cursor = space.cursor();
    while let Some(modules) = cursor.next() {
        out.assemblies += 1;
        let Ok(model) = TimorChain::from_serial(db, modules)
            .map_err(|_| ())
            .and_then(|c| Model::from_timor(&c).map_err(|_| ()))
        else {
            continue;
        };
        if model.dof() > crate::sample::PRIMES.len() {
            // Beyond the Halton sequence's dimensions: not sampled.
            continue;
        }
        out.built += 1;
        limits.clear();
        limits.extend(model.limits());
        q.resize(model.dof(), 0.0);
        for k in 0..poses {
            sample_within(k, &limits, &mut q);
            let t = model.tool_pose(&q);
            out.checksum += t.pos.x + t.pos.y + t.pos.z;
            out.poses += 1;
        }
    }
    out
}
