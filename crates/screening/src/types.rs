//! What screening reports: the per-assembly record and its parts.

use crate::Task;
use mrr_assembly::{Assembly, JointKind};
use mrr_kinematics::{DhTable, Model};
use serde::{Deserialize, Serialize};

/// Minimum, median and maximum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Minimum.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// Maximum.
    pub max: f64,
}

impl Stats {
    pub(crate) fn of(v: &mut [f64]) -> Stats {
        if v.is_empty() {
            return Stats {
                min: 0.0,
                median: 0.0,
                max: 0.0,
            };
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Stats {
            min: v[0],
            median,
            max: v[n - 1],
        }
    }
}

/// Singular-value statistics over the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manipulability {
    /// The product of the task Jacobian's singular values.
    pub manipulability: Stats,
    /// Smallest over largest singular value.
    pub inverse_condition: Stats,
    /// Fraction of samples whose inverse condition number is below the threshold.
    pub near_singular_fraction: f64,
    /// That threshold.
    pub near_singular_threshold: f64,
}

/// A joint's range: the catalog's and the one interference leaves about home.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointRange {
    /// Joint instance.
    pub joint: String,
    /// Catalog range, rad.
    pub catalog: [f64; 2],
    /// Largest collision-free interval about q = 0 within the catalog range,
    /// moving this joint alone; `None` when home itself collides.
    pub interference: Option<[f64; 2]>,
}

/// One task point's reachability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Point name.
    pub name: String,
    /// Whether an IK solution exists within limits and without collision.
    pub reachable: bool,
    /// That solution, rad.
    pub q: Option<Vec<f64>>,
    /// Manipulability there.
    pub manipulability: Option<f64>,
    /// The static torque of each joint there (gravity and payload), N m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_nm: Option<Vec<f64>>,
    /// Whether every joint holds that torque within its rated torque. The
    /// search prefers a solution that does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub within_rated: Option<bool>,
    /// Distance of the tool centre point from the point at that solution, m.
    #[serde(default)]
    pub position_error_m: Option<f64>,
    /// Angle of the tool z axis from the point's axis there, rad; `None`
    /// when the point names no axis or the task rows are the position only.
    #[serde(default)]
    pub axis_error_rad: Option<f64>,
}

impl PointResult {
    pub(crate) fn unreached(name: &str) -> Self {
        PointResult {
            name: name.to_owned(),
            reachable: false,
            q: None,
            manipulability: None,
            torque_nm: None,
            within_rated: None,
            position_error_m: None,
            axis_error_rad: None,
        }
    }
}

/// A part that meets one of the task's obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleContact {
    /// The part.
    pub part: String,
    /// The obstacle's name.
    pub obstacle: String,
}

/// A part below the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorContact {
    /// The part.
    pub part: String,
    /// How far its lowest point is below the floor, m.
    pub depth_m: f64,
}

/// One joint's static torque over the sampled joint space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTorque {
    /// Joint instance.
    pub joint: String,
    /// Rated (continuous) output torque, N m.
    pub rated_nm: f64,
    /// Peak output torque, N m.
    pub peak_nm: f64,
    /// The largest static torque found, N m: the sample's largest, refined
    /// by a local ascent within the limits when it comes within 10 % of
    /// the rating. A value the joint must hold at `q`, not a bound.
    pub max_found_nm: f64,
    /// Where, rad.
    pub q: Vec<f64>,
}

/// Static torque feasibility: what each joint must hold still against
/// gravity and the payload, against its ratings.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TorqueResult {
    /// The payload at the tool centre point, kg.
    pub payload_kg: f64,
    /// Fraction of the samples where some joint needs more than its rated
    /// torque.
    pub over_rated_fraction: f64,
    /// Fraction where some joint needs more than its peak torque.
    pub over_peak_fraction: f64,
    /// Per joint.
    pub joints: Vec<JointTorque>,
}

/// Task reachability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskResult {
    /// Points.
    pub points: Vec<PointResult>,
    /// Fraction reachable.
    pub reachable_fraction: f64,
}

/// A sample kept for plots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SamplePoint {
    /// Tool position, m.
    pub tool: [f64; 3],
    /// Manipulability.
    pub manipulability: f64,
    /// Inverse condition number.
    pub inverse_condition: f64,
    /// Collision-free.
    pub free: bool,
}

/// How far one assembly's screening went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Every figure over the full sample, with collision, task and torque.
    #[default]
    Full,
    /// Structurally singular after the coarse stage's random samples:
    /// ranks, manipulability, reach and workspace over those samples, the
    /// DH table, mass and modules; no collision, task, torque or joint
    /// ranges.
    Coarse,
}

/// The verdict on one assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Not classified yet (a shard's record before the merge): `""`.
    #[serde(rename = "")]
    Pending,
    /// Non-singular, free at home, every task point reached, first of its class.
    Accept,
    /// Acceptable, but with the same kinematics as an earlier assembly.
    Duplicate,
    /// Structurally singular, colliding at home, or missing a task point.
    Reject,
}

impl Verdict {
    /// `accept`, `duplicate`, `reject`, or empty while pending.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pending => "",
            Verdict::Accept => "accept",
            Verdict::Duplicate => "duplicate",
            Verdict::Reject => "reject",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// The screening result of one assembly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AssemblyResult {
    /// Assembly id.
    pub id: String,
    /// Enumeration index.
    pub index: u64,
    /// How far the screening went: `full`, or `coarse` for an assembly
    /// the coarse stage found structurally singular, whose record holds
    /// only what that stage computed.
    #[serde(default)]
    pub stage: Stage,
    /// The joint-space samples its sampled figures are over.
    #[serde(default)]
    pub samples_used: usize,
    /// The task's base mounting the figures are for (the first under which
    /// the assembly is not rejected, else the first); `null` when the task
    /// names no bases.
    #[serde(default)]
    pub base: Option<String>,
    /// Joint kinds.
    pub joint_kinds: Vec<JointKind>,
    /// `position` or `pose`.
    pub task_rows: Task,
    /// Generic rank of the full 6 x n Jacobian: the number of independent
    /// tool motions the chain has (1 when all axes are collinear).
    pub generic_rank: usize,
    /// Generic rank of the task Jacobian (its largest rank over the samples).
    pub task_rank: usize,
    /// Whether the task rank is below min(n, task rows).
    pub structurally_singular: bool,
    /// Its inverse kinematics' family, from its axes at home
    /// ([`mrr_kinematics::Family::as_str`]): `position-3r` and
    /// `spherical-wrist` have a closed form, `two-intersecting` a 1-D
    /// search, `general` only the numeric search.
    #[serde(default)]
    pub ik_family: String,
    /// The equivalence class (the id of its first member).
    pub equivalence_class: String,
    /// Singular-value statistics.
    pub manipulability: Manipulability,
    /// Largest tool distance from the first joint axis over the sample and
    /// the task points reached, m (a reach found, not a bound).
    pub reach: f64,
    /// The reach beyond the farthest task point, both measured from the
    /// first joint axis, m; `null` without task points.
    #[serde(default)]
    pub reach_margin_m: Option<f64>,
    /// Key twists the search tried besides the layout's own (`null` when
    /// the search was off or the layout's twists passed).
    #[serde(default)]
    pub twists_tried: Option<usize>,
    /// The ids, with their twists, of the one-mate twist changes that pass
    /// (empty when none, or when not searched).
    #[serde(default)]
    pub twists_that_work: Vec<String>,
    /// Total mass of the modules, kg.
    #[serde(default)]
    pub mass_kg: f64,
    /// Module instances (joints, tubes, flanges).
    #[serde(default)]
    pub modules: usize,
    /// Workspace volume by voxel occupancy of the sampled tool positions, m^3
    /// (a lower bound that grows with the samples).
    pub workspace_volume: f64,
    /// Voxel edge, m.
    pub voxel: f64,
    /// Fraction of samples without contact, with the floor or between
    /// parts; `null` when collision was not checked (`--no-collision`).
    pub collision_free_fraction: Option<f64>,
    /// Fraction of samples with a part below the floor; `null` when not
    /// checked.
    #[serde(default)]
    pub floor_contact_fraction: Option<f64>,
    /// Fraction of samples with a part meeting one of the task's
    /// obstacles; `null` when collision is not checked or the task has no
    /// obstacles.
    #[serde(default)]
    pub obstacle_contact_fraction: Option<f64>,
    /// Fraction of samples where two parts meet; `null` when not checked.
    #[serde(default)]
    pub self_collision_fraction: Option<f64>,
    /// Whether the home pose collides (with the floor or itself); `null`
    /// when collision was not checked.
    pub home_collides: Option<bool>,
    /// At home, the part deepest below the floor and how deep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_floor: Option<FloorContact>,
    /// At home, the first part that meets an obstacle, and the obstacle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_obstacle: Option<ObstacleContact>,
    /// At home, the first two parts that meet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_parts: Option<[String; 2]>,
    /// Per-joint ranges; `null` when not computed (a coarse record).
    pub joint_ranges: Option<Vec<JointRange>>,
    /// Task reachability; `null` when not computed (a coarse record).
    pub task: Option<TaskResult>,
    /// Static torque feasibility; `null` when not computed (a coarse
    /// record).
    #[serde(default)]
    pub torque: Option<TorqueResult>,
    /// Standard DH table: `[a, alpha, d, theta_offset]` per joint.
    pub dh: Vec<[f64; 4]>,
    /// DH base and tool, row-major 3 x 4 each.
    pub dh_base: [f64; 12],
    /// See `dh_base`.
    pub dh_tool: [f64; 12],
    /// `accept`, `duplicate` or `reject` (empty until [`crate::classify`]).
    pub verdict: Verdict,
    /// Why.
    pub reasons: Vec<String>,
    /// What the verdict does not turn on but a user should know (a joint
    /// over its rated torque in part of the workspace).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Per-sample data, for plots (empty unless `keep_samples`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub samples: Vec<SamplePoint>,
}

impl AssemblyResult {
    /// The reasons, then each warning marked `warning: `, joined by `; `:
    /// one line for a table cell.
    pub fn reasons_and_warnings(&self) -> String {
        self.reasons
            .iter()
            .cloned()
            .chain(self.warnings.iter().map(|w| format!("warning: {w}")))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// The total mass of a model's parts, kg.
fn total_mass(model: &Model) -> f64 {
    model
        .parts
        .iter()
        .filter_map(|p| p.inertial.as_ref().map(|m| m.mass))
        .sum()
}

/// A DH table's rows as `[a, alpha, d, theta_offset]`.
fn dh_rows(dh: &DhTable) -> Vec<[f64; 4]> {
    dh.rows
        .iter()
        .map(|r| [r.a, r.alpha, r.d, r.theta_offset])
        .collect()
}

fn rows34(p: &mrr_kinematics::Pose) -> [f64; 12] {
    let m = p.to_rows();
    let mut o = [0.0; 12];
    for i in 0..3 {
        for j in 0..4 {
            o[i * 4 + j] = m[i][j];
        }
    }
    o
}

/// The family of `model`'s inverse kinematics (its decomposition, built
/// once from the axes at home).
fn ik_family(model: &Model) -> String {
    let solver = mrr_kinematics::IkSolver::new(
        model,
        &mrr_kinematics::PoseIkOptions::default(),
        mrr_kinematics::GEO_TOL,
    );
    solver.decomposition().family.as_str().to_owned()
}

/// What a joint-space sweep (coarse or full) found.
pub(crate) struct SweepFigures {
    pub generic_rank: usize,
    pub task_rank: usize,
    pub manipulability: Manipulability,
    pub reach: f64,
    /// Voxels the tool visited, of edge `voxel`.
    pub voxels: usize,
    pub voxel: f64,
}

impl AssemblyResult {
    /// A record of what every stage knows: the assembly, its DH table, mass
    /// and module count, and its sweep's figures; none of a check not yet
    /// made (every other `Option` is `None`, the verdict pending).
    pub(crate) fn pending(
        asm: &Assembly<'_>,
        index: u64,
        model: &Model,
        (stage, samples_used): (Stage, usize),
        task: Task,
        sweep: SweepFigures,
    ) -> AssemblyResult {
        let dh = DhTable::standard(model);
        AssemblyResult {
            id: asm.id.clone(),
            index,
            stage,
            samples_used,
            base: None,
            joint_kinds: asm.joint_kinds(),
            task_rows: task,
            generic_rank: sweep.generic_rank,
            task_rank: sweep.task_rank,
            structurally_singular: sweep.task_rank < task.rows().min(model.dof()),
            ik_family: ik_family(model),
            equivalence_class: String::new(),
            manipulability: sweep.manipulability,
            reach: sweep.reach,
            reach_margin_m: None,
            twists_tried: None,
            twists_that_work: Vec::new(),
            mass_kg: total_mass(model),
            modules: asm.len(),
            workspace_volume: sweep.voxels as f64 * sweep.voxel.powi(3),
            voxel: sweep.voxel,
            collision_free_fraction: None,
            floor_contact_fraction: None,
            obstacle_contact_fraction: None,
            self_collision_fraction: None,
            home_collides: None,
            home_floor: None,
            home_obstacle: None,
            home_parts: None,
            joint_ranges: None,
            task: None,
            torque: None,
            dh: dh_rows(&dh),
            dh_base: rows34(&dh.base),
            dh_tool: rows34(&dh.tool),
            verdict: Verdict::Pending,
            reasons: Vec::new(),
            warnings: Vec::new(),
            samples: Vec::new(),
        }
    }
}
