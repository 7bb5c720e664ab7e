//! The typed catalog, in SI units (m, kg, s, rad, N m). Built only by the
//! loader, after validation: every number here is finite and in range.

use crate::error::Source;
use nalgebra::{Isometry3, Matrix3, Vector3};
use std::collections::BTreeMap;

/// Which body of a module a port is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// On the stator (joint housing) or the proximal end of a link.
    Input,
    /// On the rotor (joint output) or the distal end of a link.
    Output,
}

/// The direction of a port relative to the module's axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PortKind {
    /// On an end face; normal along the axis.
    Axial,
    /// On the side; normal perpendicular to the axis.
    Radial,
}

impl PortKind {
    /// `A` or `R`, as used in assembly ids.
    pub fn letter(self) -> char {
        match self {
            PortKind::Axial => 'A',
            PortKind::Radial => 'R',
        }
    }
    /// The kind with this id letter.
    pub fn from_letter(c: char) -> Option<Self> {
        match c {
            'A' | 'a' => Some(PortKind::Axial),
            'R' | 'r' => Some(PortKind::Radial),
            _ => None,
        }
    }
}

/// What a module is in an assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// An actuated revolute joint module: stator, rotor, ports on both.
    Joint,
    /// A rigid link tube.
    Tube,
    /// The base flange: the root of every assembly.
    Base,
    /// The tool flange: the end of the chain, carrying the tool centre point.
    Tool,
}

/// A primitive envelope, centred on its own origin, its axis along z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A solid cylinder.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// A hollow cylinder.
    Tube {
        /// Outer radius, m.
        outer_radius: f64,
        /// Inner radius, m.
        inner_radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// A box.
    Box {
        /// Edge lengths along x, y, z, m.
        size: Vector3<f64>,
    },
}

impl Shape {
    /// Extent along z.
    pub fn length(&self) -> f64 {
        match *self {
            Shape::Cylinder { length, .. } | Shape::Tube { length, .. } => length,
            Shape::Box { size } => size.z,
        }
    }

    /// The same cross-section with another length along z.
    pub fn with_length(&self, new_length: f64) -> Shape {
        match *self {
            Shape::Cylinder { radius, .. } => Shape::Cylinder {
                radius,
                length: new_length,
            },
            Shape::Tube {
                outer_radius,
                inner_radius,
                ..
            } => Shape::Tube {
                outer_radius,
                inner_radius,
                length: new_length,
            },
            Shape::Box { size } => Shape::Box {
                size: Vector3::new(size.x, size.y, new_length),
            },
        }
    }

    /// Inertia tensor of `mass` spread uniformly through the shape, about its
    /// centre, in its own axes.
    pub fn inertia(&self, mass: f64) -> Matrix3<f64> {
        let (ixx, iyy, izz) = match *self {
            Shape::Cylinder {
                radius: r,
                length: h,
            } => {
                let t = mass * (3.0 * r * r + h * h) / 12.0;
                (t, t, mass * r * r / 2.0)
            }
            Shape::Tube {
                outer_radius: a,
                inner_radius: b,
                length: h,
            } => {
                let t = mass * (3.0 * (a * a + b * b) + h * h) / 12.0;
                (t, t, mass * (a * a + b * b) / 2.0)
            }
            Shape::Box { size: s } => (
                mass * (s.y * s.y + s.z * s.z) / 12.0,
                mass * (s.x * s.x + s.z * s.z) / 12.0,
                mass * (s.x * s.x + s.y * s.y) / 12.0,
            ),
        };
        Matrix3::from_diagonal(&Vector3::new(ixx, iyy, izz))
    }
}

/// A rigid solid of a module: a shape placed in the module frame, with mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    /// The envelope.
    pub shape: Shape,
    /// The shape's centre in the module frame (its axes are the module's).
    pub center: Vector3<f64>,
    /// Mass, kg; uniform through the shape.
    pub mass: f64,
}

/// A connection port: a frame on one body of a module.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Unique within its module.
    pub name: String,
    /// Input (stator) or output (rotor).
    pub side: Side,
    /// Axial or radial.
    pub kind: PortKind,
    /// Mates only with the same interface.
    pub interface: String,
    /// In the module frame: z is the outward normal, x the key reference.
    pub frame: Isometry3<f64>,
    /// Keyway angles about the normal, rad, from the key reference.
    pub keyways: Vec<f64>,
    /// Joint range when this output port carries the next body, rad.
    pub range: Option<(f64, f64)>,
    /// A bracket that is mounted only when this port is used (the yoke of a
    /// pivotal joint); its mass is the module's pivotal minus rotational mass.
    pub bracket: Option<Solid>,
    /// Where the port is defined.
    pub source: Source,
}

/// Motor figures (thesis table 2.1, plus assumed ones).
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    /// Model designation.
    pub model: String,
    /// Continuous torque, N m.
    pub rated_torque: f64,
    /// Rated speed, rad/s.
    pub rated_speed: f64,
    /// Rated power, W.
    pub rated_power: f64,
    /// Peak torque, N m.
    pub peak_torque: f64,
    /// Rotor inertia, kg m^2.
    pub rotor_inertia: f64,
    /// Viscous friction F_md, N m s/rad.
    pub viscous_friction: f64,
    /// Coulomb friction F_ms, N m.
    pub coulomb_friction: f64,
    /// Stribeck excess over the Coulomb level at rest (breakaway is
    /// `coulomb_friction + stribeck_friction`), N m.
    pub stribeck_friction: f64,
    /// Speed over which the Stribeck excess decays, rad/s.
    pub stribeck_velocity: f64,
}

/// Harmonic drive figures (thesis table 2.3 and section 3.2).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicDrive {
    /// Model designation.
    pub model: String,
    /// Reduction ratio N.
    pub ratio: f64,
    /// Maximum input speed, rad/s.
    pub max_input_speed: f64,
    /// Rated output torque, N m.
    pub rated_torque: f64,
    /// Wave generator inertia, kg m^2.
    pub inertia: f64,
    /// Linear flexspline stiffness K1 (thesis K_s1), N m/rad.
    pub k1: f64,
    /// Cubic flexspline stiffness K3 (thesis K_s2), N m/rad^3.
    pub k3: f64,
    /// Output-side viscous friction F_ld, N m s/rad.
    pub viscous_friction: f64,
    /// Output-side Coulomb friction F_ls, N m.
    pub coulomb_friction: f64,
    /// Output-side Stribeck excess over the Coulomb level at rest, N m.
    pub stribeck_friction: f64,
    /// Output speed over which the Stribeck excess decays, rad/s.
    pub stribeck_velocity: f64,
}

/// Bearing figures (thesis table 2.4).
#[derive(Debug, Clone, PartialEq)]
pub struct Bearing {
    /// Model designation.
    pub model: String,
    /// Bore diameter, m.
    pub bore: f64,
    /// Outside diameter, m.
    pub outside_diameter: f64,
    /// Static radial load rating, kg.
    pub static_radial_load_kg: f64,
    /// Dynamic radial load rating, kg.
    pub dynamic_radial_load_kg: f64,
    /// Mass, kg.
    pub mass: f64,
}

/// Drive electronics (thesis table 2.2).
#[derive(Debug, Clone, PartialEq)]
pub struct Driver {
    /// Supply voltage, as printed.
    pub power_input_vac: String,
    /// Control modes.
    pub control_modes: Vec<String>,
    /// Feedback signals.
    pub feedback: Vec<String>,
}

/// Joint output figures (thesis table 2.5).
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Rated output power, W.
    pub rated_power: f64,
    /// Rated output speed, rad/s.
    pub rated_speed: f64,
    /// Rated output torque, N m.
    pub rated_torque: f64,
    /// Peak output torque, N m.
    pub peak_torque: f64,
}

/// Everything about a joint module beyond its geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Motor.
    pub motor: Motor,
    /// Harmonic drive.
    pub drive: HarmonicDrive,
    /// Bearing, where known.
    pub bearing: Option<Bearing>,
    /// Drive electronics, where known.
    pub driver: Option<Driver>,
    /// Output ratings.
    pub output: Output,
    /// Mass as a rotational joint (no bracket), kg.
    pub mass_rotational: Option<f64>,
    /// Mass as a pivotal joint (with its bracket), kg.
    pub mass_pivotal: Option<f64>,
    /// The rotating part of the module, kg.
    pub rotor_mass: f64,
    /// Length of the rotor slab at the +z end of the housing, m.
    pub rotor_length: f64,
}

impl JointSpec {
    /// Mass without any bracket.
    pub fn base_mass(&self) -> f64 {
        self.mass_rotational.or(self.mass_pivotal).unwrap_or(0.0)
    }
    /// Mass of a bracket, the pivotal minus the rotational mass (0 when the
    /// catalog gives only one of them).
    pub fn bracket_mass(&self) -> f64 {
        match (self.mass_rotational, self.mass_pivotal) {
            (Some(r), Some(p)) => p - r,
            _ => 0.0,
        }
    }
}

/// A catalog module: a joint, a tube or a flange.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// Unique name.
    pub name: String,
    /// Module family (`mrr` for the thesis's own, `esi`, ...).
    pub family: String,
    /// Free text.
    pub description: String,
    /// Its role in an assembly.
    pub role: Role,
    /// The envelope, spanning z = 0 .. length in the module frame.
    pub envelope: Shape,
    /// Mass of a link or flange, kg (joints: see [`JointSpec`]).
    pub mass: f64,
    /// Joint data; `Some` exactly when `role` is [`Role::Joint`].
    pub joint: Option<JointSpec>,
    /// Tool centre point in the module frame (tool flanges only).
    pub tcp: Option<Vector3<f64>>,
    /// Ports, in catalog order.
    pub ports: Vec<Port>,
    /// Where the module is defined.
    pub source: Source,
}

impl Module {
    /// The port of this name.
    pub fn port(&self, name: &str) -> Option<&Port> {
        self.ports.iter().find(|p| p.name == name)
    }

    /// Ports of one side, in catalog order.
    pub fn ports_on(&self, side: Side) -> impl Iterator<Item = &Port> {
        self.ports.iter().filter(move |p| p.side == side)
    }

    /// The port of this side and kind.
    pub fn port_of(&self, side: Side, kind: PortKind) -> Option<&Port> {
        self.ports.iter().find(|p| p.side == side && p.kind == kind)
    }

    /// The fixed (stator) solid: a link's whole body, or a joint's housing
    /// less its rotor slab.
    pub fn fixed_solid(&self) -> Solid {
        let len = self.envelope.length();
        match &self.joint {
            None => Solid {
                shape: self.envelope,
                center: Vector3::new(0.0, 0.0, len / 2.0),
                mass: self.mass,
            },
            Some(j) => {
                let l = len - j.rotor_length;
                Solid {
                    shape: self.envelope.with_length(l),
                    center: Vector3::new(0.0, 0.0, l / 2.0),
                    mass: j.base_mass() - j.rotor_mass,
                }
            }
        }
    }

    /// The rotor solid of a joint: the slab at the +z end of the housing.
    pub fn rotor_solid(&self) -> Option<Solid> {
        let j = self.joint.as_ref()?;
        let len = self.envelope.length();
        Some(Solid {
            shape: self.envelope.with_length(j.rotor_length),
            center: Vector3::new(0.0, 0.0, len - j.rotor_length / 2.0),
            mass: j.rotor_mass,
        })
    }
}

/// A mechanical interface.
#[derive(Debug, Clone, PartialEq)]
pub struct Interface {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Where it is declared.
    pub source: Source,
}

/// One element of a layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Module name.
    pub module: String,
    /// Key twist of the mate with the previous element, rad.
    pub twist: f64,
    /// Where it is written.
    pub source: Source,
}

/// A module sequence with its port choices open, or a rule that chooses
/// the sequence too.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Base flange first, tool flange last; empty when `rule` chooses them.
    pub elements: Vec<Element>,
    /// The modules chosen, not fixed: `n` joints from a set, in any order.
    pub rule: Option<SequenceRule>,
    /// Where it is defined.
    pub source: Source,
}

/// A layout that chooses its module sequence: the base flange, then
/// `count` joints, each any of `joints`, with each pair of neighbours
/// joined directly when their interfaces fit or by one of `tubes` whose
/// ends fit them, then the tool flange. Every element's twist is 0; key
/// twists are searched, not enumerated.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceRule {
    /// The base flange.
    pub base: Element,
    /// Number of joints.
    pub count: usize,
    /// The joint modules to choose from, in the order that numbers them.
    pub joints: Vec<Element>,
    /// The tubes that may join two neighbours, in order.
    pub tubes: Vec<Element>,
    /// The tool flange.
    pub tool: Element,
    /// Where `joints` is written.
    pub source: Source,
}

/// One port choice of a named assembly: `(input kind, output kind)` of a joint.
#[derive(Debug, Clone, PartialEq)]
pub struct PortChoice {
    /// Input port kind.
    pub input: PortKind,
    /// Output port kind.
    pub output: PortKind,
    /// Where it is written.
    pub source: Source,
}

/// One instance of a graph-form assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// Instance name, unique within the assembly.
    pub name: String,
    /// Module name.
    pub module: String,
    /// Where it is written.
    pub source: Source,
}

/// One mate of a graph-form assembly: `parent.port` carries `child.port`.
#[derive(Debug, Clone, PartialEq)]
pub struct MateDef {
    /// Parent instance and port.
    pub parent: (String, String),
    /// Child instance and port.
    pub child: (String, String),
    /// Key twist, rad.
    pub twist: f64,
    /// Where it is written.
    pub source: Source,
}

/// How a named assembly is given.
#[derive(Debug, Clone, PartialEq)]
pub enum AssemblyForm {
    /// A layout with every port choice fixed.
    Layout {
        /// Layout name.
        layout: String,
        /// One choice per joint, in layout order.
        ports: Vec<PortChoice>,
        /// Twists overriding the layout's, one per mate.
        twists: Option<Vec<f64>>,
        /// Joint ranges overriding the ports', one per joint, rad: for a
        /// mounting that allows more than a module's catalog range, which
        /// assumes a neighbouring link (a test stand).
        ranges: Option<Vec<(f64, f64)>>,
    },
    /// An explicit graph.
    Graph {
        /// Module instances.
        instances: Vec<Instance>,
        /// Port mates.
        mates: Vec<MateDef>,
    },
}

/// A named assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct AssemblyDef {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The definition.
    pub form: AssemblyForm,
    /// Where it is defined.
    pub source: Source,
}

/// A task point.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPoint {
    /// Name.
    pub name: String,
    /// Position in the task's frame (the robot's root frame when the task
    /// names no bases), m.
    pub position: Vector3<f64>,
    /// The direction the tool's z axis must point in, a unit vector in the
    /// task's frame (a screw's axis, into the screw); `None`: any
    /// orientation. The turn about it is free.
    pub axis: Option<Vector3<f64>>,
    /// How near the tool must come.
    pub tolerance: Tolerance,
}

/// How near a task point the tool must come.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Distance of the tool centre point from the point, m.
    pub position: f64,
    /// Angle of the tool's z axis from the point's axis, rad.
    pub angle: f64,
}

impl Tolerance {
    /// What a point that gives none gets: 0.01 mm and 0.001 deg, the
    /// inverse kinematics' own convergence.
    pub const DEFAULT: Tolerance = Tolerance {
        position: 1e-5,
        angle: 1.745_329_251_994_33e-5,
    };
}

/// A place the robot's base flange may be mounted: its frame in the
/// task's frame, whose z = 0 is the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskBase {
    /// Name.
    pub name: String,
    /// The base flange's frame (the robot's root frame) in the task's frame.
    pub pose: Isometry3<f64>,
}

/// A fixed body in the task's world that no part of the robot may meet.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskObstacle {
    /// Name.
    pub name: String,
    /// Its envelope (a tube counts as its outer cylinder), centred on its
    /// frame, cylinders along its z axis.
    pub shape: Shape,
    /// Its frame in the task's frame.
    pub pose: Isometry3<f64>,
}

/// A set of points a robot must reach, what it carries there, where it
/// may stand, and what stands in its way.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The load at the tool centre point, kg, if the task names one.
    pub payload_kg: Option<f64>,
    /// Candidate base mountings, in order of preference; empty: the robot
    /// stands at the task frame's origin on its floor.
    pub bases: Vec<TaskBase>,
    /// Fixed bodies in the task's frame that the robot must not meet.
    pub obstacles: Vec<TaskObstacle>,
    /// The points.
    pub points: Vec<TaskPoint>,
}

/// A validated catalog.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Catalog {
    /// Interfaces by name.
    pub interfaces: BTreeMap<String, Interface>,
    /// Joints, tubes and flanges by name.
    pub modules: BTreeMap<String, Module>,
    /// Layouts by name.
    pub layouts: BTreeMap<String, Layout>,
    /// Named assemblies by name.
    pub assemblies: BTreeMap<String, AssemblyDef>,
    /// Tasks by name.
    pub tasks: BTreeMap<String, Task>,
    /// A Timor module database, when the catalog is one (`modules.json`).
    pub timor: Option<crate::timor::ModuleDb>,
}

impl Catalog {
    /// The module of this name.
    pub fn module(&self, name: &str) -> Option<&Module> {
        self.modules.get(name)
    }
}
