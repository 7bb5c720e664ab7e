//! The YAML schema, as serde reads it. Field names carry their units
//! (`_mm`, `_deg`, `_rpm`); [`crate::convert`] turns them into SI once.
//! Every struct rejects unknown fields, so a typo is an error, never ignored.

use serde::Deserialize;
use std::collections::BTreeMap;

/// One catalog file: any subset of the sections.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct File {
    #[serde(default)]
    pub interfaces: BTreeMap<String, Interface>,
    #[serde(default)]
    pub joints: BTreeMap<String, Joint>,
    #[serde(default)]
    pub links: BTreeMap<String, Link>,
    #[serde(default)]
    pub layouts: BTreeMap<String, Layout>,
    #[serde(default)]
    pub assemblies: BTreeMap<String, Assembly>,
    #[serde(default)]
    pub tasks: BTreeMap<String, Task>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interface {
    #[serde(default)]
    pub description: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    #[serde(default)]
    pub family: Option<String>,
    #[serde(default)]
    pub description: String,
    pub motor: Motor,
    pub harmonic_drive: HarmonicDrive,
    #[serde(default)]
    pub bearing: Option<Bearing>,
    #[serde(default)]
    pub driver: Option<Driver>,
    pub output: Output,
    pub mass: JointMass,
    #[serde(with = "serde_yaml::with::singleton_map")]
    pub housing: Shape,
    pub rotor_length_mm: f64,
    pub ports: Vec<Port>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    pub model: String,
    pub rated_torque_nm: f64,
    pub rated_speed_rpm: f64,
    pub rated_power_w: f64,
    pub peak_torque_nm: f64,
    pub rotor_inertia_kgm2: f64,
    pub viscous_friction_nms: f64,
    pub coulomb_friction_nm: f64,
    #[serde(default)]
    pub stribeck_friction_nm: f64,
    #[serde(default)]
    pub stribeck_velocity_rad_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicDrive {
    pub model: String,
    pub ratio: f64,
    pub max_input_speed_rpm: f64,
    pub rated_torque_nm: f64,
    pub inertia_kgm2: f64,
    pub stiffness_k1_nm_per_rad: f64,
    pub stiffness_k3_nm_per_rad3: f64,
    pub viscous_friction_nms: f64,
    pub coulomb_friction_nm: f64,
    #[serde(default)]
    pub stribeck_friction_nm: f64,
    #[serde(default)]
    pub stribeck_velocity_rad_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bearing {
    pub model: String,
    pub bore_mm: f64,
    pub outside_diameter_mm: f64,
    pub static_radial_load_kg: f64,
    pub dynamic_radial_load_kg: f64,
    pub mass_kg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driver {
    pub power_input_vac: String,
    pub control_modes: Vec<String>,
    pub feedback: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    pub rated_power_w: f64,
    pub rated_speed_rpm: f64,
    pub rated_torque_nm: f64,
    pub peak_torque_nm: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointMass {
    #[serde(default)]
    pub rotational_kg: Option<f64>,
    #[serde(default)]
    pub pivotal_kg: Option<f64>,
    pub rotor_kg: f64,
}

/// A primitive envelope; exactly one key.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Shape {
    Cylinder {
        diameter_mm: f64,
        length_mm: f64,
    },
    Tube {
        outer_diameter_mm: f64,
        wall_mm: f64,
        length_mm: f64,
    },
    Box {
        size_mm: [f64; 3],
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Port {
    pub name: String,
    pub side: String,
    pub kind: String,
    pub interface: String,
    pub origin_mm: [f64; 3],
    pub normal: [f64; 3],
    pub key: [f64; 3],
    pub keyways_deg: Vec<f64>,
    #[serde(default)]
    pub range_deg: Option<[f64; 2]>,
    #[serde(default)]
    pub bracket: Option<Bracket>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bracket {
    pub box_mm: [f64; 3],
    pub center_mm: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    #[serde(default)]
    pub family: Option<String>,
    #[serde(default)]
    pub description: String,
    pub role: String,
    pub mass_kg: f64,
    #[serde(with = "serde_yaml::with::singleton_map")]
    pub shape: Shape,
    #[serde(default)]
    pub tcp_mm: Option<[f64; 3]>,
    pub ports: Vec<Port>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layout {
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub sequence: Vec<Element>,
    /// A sequence rule instead of a fixed `sequence`: the base flange,
    /// `joints.count` joints chosen from `joints.from`, the tubes that may
    /// join them, and the tool flange.
    #[serde(default)]
    pub base: Option<String>,
    #[serde(default)]
    pub joints: Option<JointChoice>,
    #[serde(default)]
    pub tubes: Vec<String>,
    #[serde(default)]
    pub tool: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointChoice {
    pub count: usize,
    pub from: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Element {
    pub module: String,
    #[serde(default)]
    pub twist_deg: f64,
}

/// A named assembly: either a layout with its port choices fixed, or an
/// explicit graph of instances and mates.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assembly {
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub layout: Option<String>,
    #[serde(default)]
    pub ports: Option<Vec<String>>,
    #[serde(default)]
    pub twists_deg: Option<Vec<f64>>,
    #[serde(default)]
    pub ranges_deg: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    pub instances: Option<BTreeMap<String, String>>,
    #[serde(default)]
    pub mates: Option<Vec<Mate>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mate {
    pub parent: String,
    pub child: String,
    #[serde(default)]
    pub twist_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub payload_kg: Option<f64>,
    #[serde(default)]
    pub bases: Vec<TaskBase>,
    #[serde(default)]
    pub obstacles: Vec<TaskObstacle>,
    pub points: Vec<TaskPoint>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskObstacle {
    pub name: String,
    #[serde(with = "serde_yaml::with::singleton_map")]
    pub shape: Shape,
    pub position_mm: [f64; 3],
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskBase {
    pub name: String,
    pub position_mm: [f64; 3],
    #[serde(default)]
    pub rpy_deg: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskPoint {
    pub name: String,
    pub position_mm: [f64; 3],
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    #[serde(default)]
    pub tolerance: Option<Tolerance>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    pub position_mm: f64,
    #[serde(default)]
    pub angle_deg: Option<f64>,
}
