//! Screening of port assemblies: which of a layout's 4^n assemblies are
//! useful robots.
//!
//! For each assembly, over a deterministic Halton sample of its joint space
//! within limits: the generic rank of the task Jacobian (structural
//! singularity), singular-value statistics (manipulability as the product of
//! the singular values, so it stays meaningful for n < 6; the inverse
//! condition number; the near-singular fraction), reach, workspace volume by
//! voxel occupancy, self-collision with parry3d-f64 (collision-free
//! fraction, interference-limited joint ranges about home), reachability of
//! task points by IK within limits and without collision, the static torque
//! each joint needs against gravity and a payload (over the sample and at
//! the task solutions, against its rated and peak torque); across
//! assemblies, kinematic equivalence classes of equal DH tables.
//!
//! ```
//! let catalog = mrr_catalog::embedded().unwrap();
//! let asm = mrr_assembly::resolve(&catalog, "thesis:AA-AA-AA").unwrap();
//! let config = mrr_screening::Config { samples: 64, ..Default::default() };
//! let r = mrr_screening::screen_assembly(&asm, 0, &config).unwrap();
//! assert!(r.structurally_singular && r.generic_rank == 1);
//! ```

mod collide;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod rank;
mod run;
pub mod shard;
mod singular;

pub use collide::{
    Collider, CollisionMatrix, Contacts, DEFAULT_MARGIN, Hit, PairReason, collision_matrix,
};
pub use rank::{Ranking, Weights, rank_accepted};
pub use run::{Screening, screen};
pub use shard::{Settings, Shard};
pub use singular::{Task, rank, singular_values};

use mrr_assembly::{Assembly, Enumeration, JointKind};
use mrr_dynamics::{Payload, Rigid};
use mrr_kinematics::sample::{self, joint_sample};
use mrr_kinematics::{DhTable, IkOptions, Model};
use nalgebra::{Matrix6xX, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashSet};

/// Why screening failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The assembly could not be built.
    #[error(transparent)]
    Assembly(#[from] mrr_assembly::Error),
    /// The kinematic model could not be built.
    #[error(transparent)]
    Model(#[from] mrr_kinematics::Error),
    /// A setting is out of range.
    #[error("screening setting `{name}`: {why}")]
    Config {
        /// Setting.
        name: &'static str,
        /// Why.
        why: String,
    },
}

/// Screening settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Joint-space samples per assembly.
    pub samples: usize,
    /// The task rows; `None`: position for n <= 3, pose otherwise.
    pub task: Option<Task>,
    /// Samples whose inverse condition number is below this are near-singular.
    pub near_singular: f64,
    /// Relative singular-value threshold of the rank.
    pub rank_tolerance: f64,
    /// Voxel edge of the workspace volume, m.
    pub voxel: f64,
    /// Check self-collision.
    pub collision: bool,
    /// Shrink collision shapes by this, m.
    pub margin: f64,
    /// Step of the interference-range sweep, rad.
    pub range_step: f64,
    /// Task points (name, position in the task's frame: the root frame
    /// when there are no bases).
    pub task_points: Vec<(String, Vector3<f64>)>,
    /// Per task point, in the same order: the direction its tool z axis
    /// must point in (a unit vector in the task's frame; `None`: any) and
    /// how near the tool must come. Empty: every point position-only at
    /// [`mrr_catalog::Tolerance::DEFAULT`]. The axis counts only with the
    /// pose task rows: a 3-joint arm positions its tool, and the thesis's
    /// end-point wrist orients it.
    pub task_axes: Vec<PointGoal>,
    /// Search the key twists of a port assembly that the layout's twists
    /// reject (one mate at a time), instead of judging only those.
    pub twist_search: bool,
    /// Candidate base mountings (name, the root frame in the task's frame,
    /// whose z = 0 is the floor), in order of preference; empty: the root
    /// frame is the task's frame.
    pub bases: Vec<(String, mrr_kinematics::Pose)>,
    /// The task's obstacles (name, envelope, frame in the task's frame),
    /// checked with the collision model: a task solution that meets one
    /// does not count, and contact is counted over the sample.
    pub obstacles: Vec<(String, mrr_kinematics::Shape, mrr_kinematics::Pose)>,
    /// Keep per-sample data for plots.
    pub keep_samples: bool,
    /// Point mass at the tool centre point for the torque check, kg.
    pub payload_kg: f64,
    /// Random samples of the coarse stage, which decides the generic task
    /// rank first and gives only assemblies that reach it the full
    /// treatment ([`COARSE_SAMPLES`] is a good choice); 0: every assembly
    /// gets the full treatment.
    pub coarse: usize,
}

/// The coarse stage's default sample count. The task Jacobian's entries
/// are trigonometric polynomials in q, so the configurations where its rank
/// falls below the generic rank r form a proper analytic subset of the
/// joint box, of measure zero: one uniformly random sample has rank r with
/// probability 1. In floating point a sample is misjudged only within
/// the rank tolerance (1e-6 relative) of that subset; if a fraction f of
/// the box is that close, all of `coarse` samples are misjudged with
/// probability f^coarse. Since the rank taken is the largest over the
/// samples, the stage can only call a non-singular assembly singular in
/// that event; 16 samples make it vanish for any f below 0.1 (1e-16).
pub const COARSE_SAMPLES: usize = 16;

impl Default for Config {
    fn default() -> Self {
        Config {
            samples: 2048,
            task: None,
            near_singular: 0.01,
            rank_tolerance: 1e-6,
            voxel: 0.05,
            collision: true,
            margin: DEFAULT_MARGIN,
            range_step: 2f64.to_radians(),
            task_points: Vec::new(),
            task_axes: Vec::new(),
            twist_search: false,
            bases: Vec::new(),
            obstacles: Vec::new(),
            keep_samples: false,
            payload_kg: 0.0,
            coarse: 0,
        }
    }
}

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
    fn of(v: &mut [f64]) -> Stats {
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
    fn unreached(name: &str) -> Self {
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
    /// `accept`, `duplicate` or `reject` (empty until [`classify`]).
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

/// Distance of `p` from the line through `o` along unit `u`.
fn line_distance(p: &Vector3<f64>, o: &Vector3<f64>, u: &Vector3<f64>) -> f64 {
    let d = p - o;
    (d - u * u.dot(&d)).norm()
}

/// The largest payload the torque check takes, kg: ten times the heaviest
/// module arm's rated load is far past any; a larger figure is a typo.
pub const MAX_PAYLOAD_KG: f64 = 1000.0;

/// The most memory the per-sample buffers of one assembly may take, bytes
/// (rayon screens one assembly per core at once).
pub const MAX_SAMPLE_BYTES: u64 = 4 << 30;

impl Config {
    /// The memory one assembly's samples take: manipulability and inverse
    /// condition (8 bytes each), an occupied-voxel entry (up to 40 bytes
    /// with the hash set's overhead), and a kept sample (40 bytes) for a
    /// report.
    pub fn memory_per_assembly(&self) -> u64 {
        let per = 16 + 40 + if self.keep_samples { 40 } else { 0 };
        (self.samples as u64).saturating_mul(per)
    }

    /// Refuse settings that cannot screen: no samples, a zero sweep step
    /// (it would never end), a negative margin (it would grow shapes).
    pub fn check(&self) -> Result<(), Error> {
        let cfg = self;
        if cfg.samples == 0 {
            return Err(Error::Config {
                name: "samples",
                why: "at least one sample".into(),
            });
        }
        let bytes = cfg.memory_per_assembly();
        if bytes > MAX_SAMPLE_BYTES {
            return Err(Error::Config {
                name: "samples",
                why: format!(
                    "{} samples need about {:.1} GiB per assembly in screening, over the {} GiB limit; at most {} samples",
                    cfg.samples,
                    bytes as f64 / f64::from(1u32 << 30),
                    MAX_SAMPLE_BYTES >> 30,
                    MAX_SAMPLE_BYTES / (bytes / cfg.samples as u64).max(1)
                ),
            });
        }
        // A zero sweep step would never end; a negative margin would grow shapes.
        for (name, v) in [
            ("voxel", cfg.voxel),
            ("range_step", cfg.range_step),
            ("rank_tolerance", cfg.rank_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Config {
                    name,
                    why: format!("{v} must be a positive number"),
                });
            }
        }
        if !(cfg.payload_kg.is_finite() && (0.0..=MAX_PAYLOAD_KG).contains(&cfg.payload_kg)) {
            return Err(Error::Config {
                name: "payload",
                why: format!(
                    "{} kg: a payload is a mass from 0 to {MAX_PAYLOAD_KG} kg",
                    cfg.payload_kg
                ),
            });
        }
        if !(cfg.margin.is_finite() && cfg.margin >= 0.0) {
            return Err(Error::Config {
                name: "margin",
                why: format!("{} must be a length >= 0", cfg.margin),
            });
        }
        Ok(())
    }
}

/// Each joint's catalog range and, with collision checks, the range about
/// home free of interference (`None` when home itself collides).
fn joint_ranges(
    model: &Model,
    mut collider: Option<&mut Collider>,
    home_collides: bool,
    step: f64,
) -> Vec<JointRange> {
    model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let interference = match collider.as_deref_mut() {
                None => Some([j.lower, j.upper]),
                Some(_) if home_collides => None,
                Some(c) => Some([
                    sweep(model, c, i, j.lower, step),
                    sweep(model, c, i, j.upper, step),
                ]),
            };
            JointRange {
                joint: j.name.clone(),
                catalog: [j.lower, j.upper],
                interference,
            }
        })
        .collect()
}

/// What the joint-space sample of one assembly gave.
struct SampleSweep {
    manip: Vec<f64>,
    invc: Vec<f64>,
    generic_rank: usize,
    task_rank: usize,
    near: usize,
    free: usize,
    floor: usize,
    obstacle: usize,
    parts: usize,
    reach: f64,
    voxels: HashSet<[i64; 3]>,
    kept: Vec<SamplePoint>,
}

/// Every Halton sample of the joint space: singular values of the task
/// Jacobian (and, over the first 32, of the full one), reach from the first
/// axis, occupied voxels, and self-collision when a collider is given.
fn sample_sweep(
    model: &Model,
    task: Task,
    cfg: &Config,
    mut collider: Option<&mut Collider>,
) -> SampleSweep {
    let n = model.dof();
    let k = task.rows().min(n);
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let mut q = vec![0.0; n];
    let mut jac = Matrix6xX::zeros(n);
    let mut sv = vec![0.0; k];
    let mut sv6 = vec![0.0; n.min(6)];
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&q, &mut axes);
    let (o1, u1) = axes[0];
    let mut sw = SampleSweep {
        manip: Vec::with_capacity(cfg.samples),
        invc: Vec::with_capacity(cfg.samples),
        generic_rank: 0,
        task_rank: 0,
        near: 0,
        free: 0,
        floor: 0,
        obstacle: 0,
        parts: 0,
        reach: 0.0,
        voxels: HashSet::with_capacity(cfg.samples),
        kept: Vec::new(),
    };
    for s in 0..cfg.samples {
        joint_sample(s, &limits, &mut q);
        let tool = model.jacobian(&q, &mut jac);
        singular_values(&jac, task, &mut sv);
        sw.task_rank = sw.task_rank.max(rank(&sv, cfg.rank_tolerance));
        // The chain's mobility is generic after a few samples.
        if s < 32 {
            // For the pose task the task rows are all six: the same values.
            if task != Task::Pose {
                singular_values(&jac, Task::Pose, &mut sv6);
            } else {
                let m = sv6.len();
                sv6.copy_from_slice(&sv[..m]);
            }
            sw.generic_rank = sw.generic_rank.max(rank(&sv6, cfg.rank_tolerance));
        }
        let w: f64 = sv.iter().product();
        let ic = if sv[0] > 0.0 { sv[k - 1] / sv[0] } else { 0.0 };
        if ic < cfg.near_singular {
            sw.near += 1;
        }
        sw.manip.push(w);
        sw.invc.push(ic);
        sw.reach = sw.reach.max(line_distance(&tool.pos, &o1, &u1));
        sw.voxels
            .insert([0, 1, 2].map(|i| (tool.pos[i] / cfg.voxel).floor() as i64));
        let contacts = collider.as_deref_mut().map(|c| c.contacts(model, &q));
        let (floor, parts, obstacle) = contacts.map_or((false, false, false), |c| {
            (c.floor.is_some(), c.parts.is_some(), c.obstacle.is_some())
        });
        sw.floor += usize::from(floor);
        sw.parts += usize::from(parts);
        sw.obstacle += usize::from(obstacle);
        let is_free = !(floor || parts || obstacle);
        sw.free += usize::from(is_free);
        if cfg.keep_samples {
            sw.kept.push(SamplePoint {
                tool: [tool.pos.x, tool.pos.y, tool.pos.z],
                manipulability: w,
                inverse_condition: ic,
                free: is_free,
            });
        }
    }
    sw
}

/// Static torque over the Halton sample (the same samples as
/// [`sample_sweep`]): how often a joint is over its rated or peak torque,
/// and each joint's largest torque, refined by [`ascend`] where it comes
/// within 10 % of the rating.
fn torque_sweep(model: &Model, rigid: &mut Rigid, cfg: &Config) -> TorqueResult {
    let n = model.dof();
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let (mut q, mut tau) = (vec![0.0; n], vec![0.0; n]);
    let (mut over_rated, mut over_peak) = (0usize, 0usize);
    let mut worst = vec![(0.0f64, 0usize); n];
    for s in 0..cfg.samples {
        joint_sample(s, &limits, &mut q);
        rigid.gravity_torques(&q, &mut tau);
        let mut rated = false;
        let mut peak = false;
        for (i, (t, j)) in tau.iter().zip(&model.joints).enumerate() {
            let t = t.abs();
            rated |= t > j.effort;
            peak |= t > j.peak_effort;
            if t > worst[i].0 {
                worst[i] = (t, s);
            }
        }
        over_rated += usize::from(rated);
        over_peak += usize::from(peak);
    }
    let joints = model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            joint_sample(worst[i].1, &limits, &mut q);
            let mut max = worst[i].0;
            if max >= 0.9 * j.effort {
                max = ascend(rigid, &limits, i, &mut q, &mut tau);
            }
            JointTorque {
                joint: j.name.clone(),
                rated_nm: j.effort,
                peak_nm: j.peak_effort,
                max_found_nm: max,
                q: q.clone(),
            }
        })
        .collect();
    let samples = cfg.samples as f64;
    TorqueResult {
        payload_kg: cfg.payload_kg,
        over_rated_fraction: over_rated as f64 / samples,
        over_peak_fraction: over_peak as f64 / samples,
        joints,
    }
}

/// Joint `j`'s static torque `|g_j(q)|` climbed from `q` by a compass
/// search within the limits (each coordinate a step either way, the step
/// halved when neither helps, from 0.05 rad to 1e-7 rad); `q` ends at the
/// best point, and its torque is returned. A torque the joint must hold
/// there, and a lower estimate of the largest.
fn ascend(
    rigid: &mut Rigid,
    limits: &[(f64, f64)],
    j: usize,
    q: &mut [f64],
    tau: &mut [f64],
) -> f64 {
    rigid.gravity_torques(q, tau);
    let mut best = tau[j].abs();
    let mut step = 0.05;
    while step > 1e-7 {
        let mut improved = false;
        for k in 0..q.len() {
            for dir in [-1.0, 1.0] {
                let old = q[k];
                q[k] = (old + dir * step).clamp(limits[k].0, limits[k].1);
                if q[k] == old {
                    continue;
                }
                rigid.gravity_torques(q, tau);
                if tau[j].abs() > best {
                    best = tau[j].abs();
                    improved = true;
                } else {
                    q[k] = old;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    best
}

/// Screen one assembly (its verdict and class are completed by [`classify`]).
pub fn screen_assembly(
    asm: &Assembly<'_>,
    index: u64,
    cfg: &Config,
) -> Result<AssemblyResult, Error> {
    cfg.check()?;
    let model = Model::new(asm)?;
    let n = model.dof();
    if n > sample::PRIMES.len() {
        return Err(Error::Config {
            name: "joints",
            why: format!(
                "{n} joints; the Halton sample covers at most {}",
                sample::PRIMES.len()
            ),
        });
    }
    if cfg.coarse > 0
        && let Some(r) = coarse(asm, index, &model, cfg)
    {
        return Ok(r);
    }
    if cfg.bases.is_empty() {
        return Ok(screen_at(asm, index, &model, cfg, None));
    }
    // The first base under which the assembly is not rejected, else the
    // first base's record.
    let mut first = None;
    for (name, base) in &cfg.bases {
        let r = screen_at(asm, index, &model, cfg, Some((name, base)));
        if !judge(&r).0 {
            return Ok(r);
        }
        first.get_or_insert(r);
    }
    first.ok_or(Error::Config {
        name: "bases",
        why: "no base to screen at".into(),
    })
}

/// The coarse stage ([`COARSE_SAMPLES`]): the task rank over `cfg.coarse`
/// uniformly random samples of the joint box (ChaCha8 seeded by the
/// index), stopping as soon as it reaches min(n, task rows). `None` when
/// it does (the assembly goes on to the full treatment); otherwise the
/// coarse record of a structurally singular assembly.
fn coarse(asm: &Assembly<'_>, index: u64, model: &Model, cfg: &Config) -> Option<AssemblyResult> {
    use rand::{RngExt, SeedableRng};
    let n = model.dof();
    let task = cfg.task.unwrap_or(Task::default_for(n));
    let k = task.rows().min(n);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(index);
    let mut q = vec![0.0; n];
    let mut jac = Matrix6xX::zeros(n);
    let mut sv = vec![0.0; k];
    let mut sv6 = vec![0.0; n.min(6)];
    let (mut task_rank, mut generic_rank) = (0, 0);
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&q, &mut axes);
    let (o1, u1) = axes[0];
    let (mut manip, mut invc) = (Vec::new(), Vec::new());
    let (mut reach, mut near) = (0.0_f64, 0);
    let mut voxels = HashSet::new();
    for _ in 0..cfg.coarse {
        for (qi, j) in q.iter_mut().zip(&model.joints) {
            *qi = rng.random_range(j.lower..=j.upper);
        }
        let tool = model.jacobian(&q, &mut jac);
        singular_values(&jac, task, &mut sv);
        task_rank = task_rank.max(rank(&sv, cfg.rank_tolerance));
        if task_rank >= k {
            return None;
        }
        // For the pose task the task rows are all six: the same values.
        if task != Task::Pose {
            singular_values(&jac, Task::Pose, &mut sv6);
        } else {
            let m = sv6.len();
            sv6.copy_from_slice(&sv[..m]);
        }
        generic_rank = generic_rank.max(rank(&sv6, cfg.rank_tolerance));
        let ic = if sv[0] > 0.0 { sv[k - 1] / sv[0] } else { 0.0 };
        near += usize::from(ic < cfg.near_singular);
        manip.push(sv.iter().product::<f64>());
        invc.push(ic);
        reach = reach.max(line_distance(&tool.pos, &o1, &u1));
        voxels.insert([0, 1, 2].map(|i| (tool.pos[i] / cfg.voxel).floor() as i64));
    }
    let manipulability = Manipulability {
        manipulability: Stats::of(&mut manip),
        inverse_condition: Stats::of(&mut invc),
        near_singular_fraction: near as f64 / cfg.coarse as f64,
        near_singular_threshold: cfg.near_singular,
    };
    let sweep = SweepFigures {
        generic_rank,
        task_rank,
        manipulability,
        reach,
        voxels: voxels.len(),
        voxel: cfg.voxel,
    };
    Some(AssemblyResult::pending(
        asm,
        index,
        model,
        (Stage::Coarse, cfg.coarse),
        task,
        sweep,
    ))
}

/// What a joint-space sweep (coarse or full) found.
struct SweepFigures {
    generic_rank: usize,
    task_rank: usize,
    manipulability: Manipulability,
    reach: f64,
    /// Voxels the tool visited, of edge `voxel`.
    voxels: usize,
    voxel: f64,
}

impl AssemblyResult {
    /// A record of what every stage knows: the assembly, its DH table, mass
    /// and module count, and its sweep's figures; none of a check not yet
    /// made (every other `Option` is `None`, the verdict pending).
    fn pending(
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

/// Screen one assembly with its base flange at `base` (name, its frame in
/// the task's frame, whose z = 0 is the floor) or, without one, standing
/// on the floor at the task frame's origin.
fn screen_at(
    asm: &Assembly<'_>,
    index: u64,
    model: &Model,
    cfg: &Config,
    base: Option<(&String, &mrr_kinematics::Pose)>,
) -> AssemblyResult {
    let n = model.dof();
    let pose = base.map_or(mrr_kinematics::Pose::IDENTITY, |b| *b.1);
    // The task points in the root frame.
    let task_points: Vec<(String, Vector3<f64>)> = cfg
        .task_points
        .iter()
        .map(|(name, p)| (name.clone(), pose.rot.transpose() * (p - pose.pos)))
        .collect();
    let task = cfg.task.unwrap_or(Task::default_for(n));
    // Their axes and tolerances, the axes in the root frame too.
    let goals: Vec<PointGoal> = (0..task_points.len())
        .map(|i| {
            let (axis, tol) = cfg
                .task_axes
                .get(i)
                .copied()
                .unwrap_or((None, mrr_catalog::Tolerance::DEFAULT));
            (axis.map(|a| pose.rot.transpose() * a), tol)
        })
        .collect();
    // The obstacles in the root frame.
    let to_root = pose.inverse();
    let obstacles: Vec<(mrr_kinematics::Shape, mrr_kinematics::Pose)> = cfg
        .obstacles
        .iter()
        .map(|(_, shape, frame)| (*shape, to_root * *frame))
        .collect();
    let mut collider = cfg.collision.then(|| {
        Collider::new(model, cfg.margin)
            .with_base(&pose)
            .with_obstacles(&obstacles)
    });
    let mut sw = sample_sweep(model, task, cfg, collider.as_mut());
    let zero = vec![0.0; n];
    let home = collider.as_mut().map(|c| c.contacts(model, &zero));
    let home_floor = home.and_then(|h| h.floor).map(|(p, depth)| FloorContact {
        part: model.parts[p].name.clone(),
        depth_m: depth,
    });
    let home_parts = home
        .and_then(|h| h.parts)
        .map(|(a, b)| [model.parts[a].name.clone(), model.parts[b].name.clone()]);
    let home_obstacle = home.and_then(|h| h.obstacle).map(|(p, o)| ObstacleContact {
        part: model.parts[p].name.clone(),
        obstacle: cfg.obstacles[o].0.clone(),
    });
    let home_collides = home_floor.is_some() || home_parts.is_some() || home_obstacle.is_some();
    let joint_ranges = joint_ranges(model, collider.as_mut(), home_collides, cfg.range_step);
    let payload = (cfg.payload_kg > 0.0).then(|| Payload::point(cfg.payload_kg));
    let mut rigid = Rigid::new(model, payload.as_ref());
    // Gravity is the task frame's -z, in the root frame.
    let g = rigid.gravity();
    rigid.set_gravity(pose.rot.transpose() * g);
    let torque = torque_sweep(model, &mut rigid, cfg);
    let task_result = reach_task(
        model,
        collider.as_mut(),
        &mut rigid,
        (&task_points, &goals),
        task,
    );
    let samples = cfg.samples as f64;
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&zero, &mut axes);
    let (o1, u1) = axes[0];
    let dist: Vec<f64> = task_points
        .iter()
        .map(|(_, p)| line_distance(p, &o1, &u1))
        .collect();
    // A task point reached is a tool position too: the reach is at least
    // its distance, which the sample may have missed.
    let reach = task_result
        .points
        .iter()
        .zip(&dist)
        .filter(|(p, _)| p.reachable)
        .fold(sw.reach, |r, (_, d)| r.max(*d));
    let reach_margin_m = dist.iter().copied().reduce(f64::max).map(|far| reach - far);
    let manipulability = Manipulability {
        manipulability: Stats::of(&mut sw.manip),
        inverse_condition: Stats::of(&mut sw.invc),
        near_singular_fraction: sw.near as f64 / samples,
        near_singular_threshold: cfg.near_singular,
    };
    AssemblyResult {
        base: base.map(|b| b.0.clone()),
        reach_margin_m,
        // Not checked is not "free": no figure without the check.
        collision_free_fraction: cfg.collision.then(|| sw.free as f64 / samples),
        floor_contact_fraction: cfg.collision.then(|| sw.floor as f64 / samples),
        obstacle_contact_fraction: (cfg.collision && !cfg.obstacles.is_empty())
            .then(|| sw.obstacle as f64 / samples),
        self_collision_fraction: cfg.collision.then(|| sw.parts as f64 / samples),
        home_collides: cfg.collision.then_some(home_collides),
        home_floor,
        home_obstacle,
        home_parts,
        joint_ranges: Some(joint_ranges),
        task: Some(task_result),
        torque: Some(torque),
        samples: std::mem::take(&mut sw.kept),
        ..AssemblyResult::pending(
            asm,
            index,
            model,
            (Stage::Full, cfg.samples),
            task,
            SweepFigures {
                generic_rank: sw.generic_rank,
                task_rank: sw.task_rank,
                manipulability,
                reach,
                voxels: sw.voxels.len(),
                voxel: cfg.voxel,
            },
        )
    }
}

/// From q = 0 toward `end` (one joint moving), the last collision-free
/// angle: steps of `step`, then bisection to 0.05 deg.
fn sweep(model: &Model, c: &mut Collider, joint: usize, end: f64, step: f64) -> f64 {
    let mut q = vec![0.0; model.dof()];
    let dir = end.signum();
    let mut ok = 0.0;
    loop {
        let next = if (end - ok).abs() <= step {
            end
        } else {
            ok + dir * step
        };
        q[joint] = next;
        if c.check(model, &q).is_some() {
            let (mut lo, mut hi) = (ok, next);
            while (hi - lo).abs() > 0.05f64.to_radians() {
                let mid = 0.5 * (lo + hi);
                q[joint] = mid;
                if c.check(model, &q).is_some() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return lo;
        }
        ok = next;
        if next == end {
            return end;
        }
    }
}

/// A task point's tool axis (root frame) and tolerance.
pub type PointGoal = (Option<Vector3<f64>>, mrr_catalog::Tolerance);

/// A task solution: q, manipulability, static torques, whether within the
/// rated torques, and the (position, axis) errors.
type Found = (Vec<f64>, f64, Vec<f64>, bool, (f64, Option<f64>));

fn reach_task(
    model: &Model,
    mut collider: Option<&mut Collider>,
    rigid: &mut Rigid,
    (points, goals): (&[(String, Vector3<f64>)], &[PointGoal]),
    task: Task,
) -> TaskResult {
    let n = model.dof();
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let (mut q, mut seed) = (vec![0.0; n], vec![0.0; n]);
    let mut tau = vec![0.0; n];
    let mut jac = Matrix6xX::zeros(n);
    let k = task.rows().min(n);
    let mut sv = vec![0.0; k];
    let mut out = Vec::with_capacity(points.len());
    // A rigorous reach bound: the chain of joint origins and the tool, by
    // the triangle inequality, from the first joint's origin.
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&vec![0.0; n], &mut axes);
    let tool0 = model.tool_pose(&vec![0.0; n]).pos;
    let bound: f64 = axes
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).norm())
        .sum::<f64>()
        + (tool0 - axes[n - 1].0).norm();
    for ((name, p), (axis, tol)) in points.iter().zip(goals) {
        // The axis counts with the pose rows only.
        let axis = axis.filter(|_| task == Task::Pose);
        let opts = IkOptions {
            tolerance: tol.position.min(1e-5),
            max_iterations: 150,
            damping: 1e-2,
        };
        let axis_opts = mrr_kinematics::PoseIkOptions {
            tolerance: tol.position.min(tol.angle).min(1e-9),
            max_iterations: 150,
            ..mrr_kinematics::PoseIkOptions::default()
        };
        // (q, manipulability, static torques, within rated, errors)
        let mut found: Option<Found> = None;
        if (p - axes[0].0).norm() > bound + tol.position + 1e-9 {
            out.push(PointResult::unreached(name));
            continue;
        }
        // Multi-start from a fixed Halton set of seeds within limits: the
        // first solution whose static torques are within every joint's
        // rating, else the first solution.
        for s in 0..24 {
            joint_sample(s * 7 + 3, &limits, &mut seed);
            let errors = match &axis {
                None => {
                    let r = model.ik_position(p, &seed, &mut q, &mut jac, &opts);
                    let e = r.residual();
                    (e <= tol.position).then_some((e, None))
                }
                Some(a) => {
                    let (pe, ae) = model.ik_axis(p, a, &seed, &mut q, &mut jac, &axis_opts);
                    (pe <= tol.position && ae <= tol.angle).then_some((pe, Some(ae)))
                }
            };
            let Some(errors) = errors else {
                continue;
            };
            if collider
                .as_deref_mut()
                .is_none_or(|c| c.check(model, &q).is_none())
            {
                rigid.gravity_torques(&q, &mut tau);
                let within = tau
                    .iter()
                    .zip(&model.joints)
                    .all(|(t, j)| t.abs() <= j.effort);
                if found.is_none() || within {
                    model.jacobian(&q, &mut jac);
                    singular_values(&jac, task, &mut sv);
                    found = Some((
                        q.clone(),
                        sv.iter().product::<f64>(),
                        tau.clone(),
                        within,
                        errors,
                    ));
                }
                if within {
                    break;
                }
            }
        }
        out.push(match found {
            Some((q, w, t, within, (pe, ae))) => PointResult {
                name: name.clone(),
                reachable: true,
                q: Some(q),
                manipulability: Some(w),
                torque_nm: Some(t),
                within_rated: Some(within),
                position_error_m: Some(pe),
                axis_error_rad: ae,
            },
            None => PointResult::unreached(name),
        });
    }
    let reached = out.iter().filter(|p| p.reachable).count();
    TaskResult {
        reachable_fraction: if out.is_empty() {
            1.0
        } else {
            reached as f64 / out.len() as f64
        },
        points: out,
    }
}

/// The key of a result's kinematics: DH rows, base and tool, rounded to 1e-6.
/// The DH class key of a result as fixed-width text: each entry of its DH
/// table, base and tool transforms in micrometres or microradians (as
/// [`classify`] compares them), as 16 hex digits of its 64-bit two's
/// complement. Equal keys, one class; every result of a layout has the
/// same width, 16 x (4 n + 24) digits for n joints (the base and tool
/// transforms are 3 x 4 each).
pub fn class_key(r: &AssemblyResult) -> String {
    use std::fmt::Write;
    let key = dh_key(r);
    let mut s = String::with_capacity(16 * key.len());
    for k in key {
        let _ = write!(s, "{:016x}", k as u64);
    }
    s
}

/// The verdict of a result on its own, before duplicates (which need
/// every other result): what a shard row carries.
pub fn shard_verdict(r: &AssemblyResult) -> Verdict {
    if judge(r).0 {
        Verdict::Reject
    } else {
        Verdict::Accept
    }
}

fn dh_key(r: &AssemblyResult) -> Vec<i64> {
    let q = |x: f64| (x * 1e6).round() as i64;
    r.dh.iter()
        .flatten()
        .chain(&r.dh_base)
        .chain(&r.dh_tool)
        .map(|x| q(*x))
        .collect()
}

/// Every distinct IK solution of `target` that [`Model::ik_solve`] finds
/// (the spherical wrist in closed form where there is one, else a seeded
/// multi-start search), without those whose parts meet or go below the
/// floor when `collision` is set; how many of the distinct solutions found
/// collide; and how they were found.
pub fn ik_free(
    model: &Model,
    target: &mrr_kinematics::IkTarget,
    opts: &mrr_kinematics::PoseIkOptions,
    tolerance: f64,
    collision: bool,
) -> (
    Vec<mrr_kinematics::IkSolution>,
    usize,
    mrr_kinematics::IkMethod,
) {
    let mut collider = Collider::new(model, DEFAULT_MARGIN);
    let mut colliding = 0;
    let mut free = |q: &[f64]| {
        let ok = !collision || collider.check(model, q).is_none();
        colliding += usize::from(!ok);
        ok
    };
    let (sols, method) = model.ik_solve(target, opts, tolerance, &mut free);
    (sols, colliding, method)
}

/// An equivalence class: assemblies with the same DH table, base and tool.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Class {
    /// The id of its first member (lowest index).
    pub name: String,
    /// Members, by index order.
    pub members: Vec<String>,
}

/// Whether `r` is rejected, why, and its warnings: everything of the
/// verdict but the equivalence class.
fn judge(r: &AssemblyResult) -> (bool, Vec<String>, Vec<String>) {
    let mut reasons = Vec::new();
    let mut reject = false;
    let k = r.task_rows.rows().min(r.dh.len());
    if r.structurally_singular {
        reject = true;
        let stage = if r.stage == Stage::Coarse {
            format!("; coarse stage, {} random samples", r.samples_used)
        } else {
            String::new()
        };
        reasons.push(format!(
            "structurally singular: task rank {} < {k} ({} independent tool motions{stage})",
            r.task_rank, r.generic_rank
        ));
    }
    if let Some(f) = &r.home_floor {
        reject = true;
        reasons.push(format!(
            "hits the floor at the home pose: {} reaches {:.0} mm below it",
            f.part,
            1e3 * f.depth_m
        ));
    }
    if let Some(o) = &r.home_obstacle {
        reject = true;
        reasons.push(format!(
            "meets obstacle {} at the home pose: {}",
            o.obstacle, o.part
        ));
    }
    if let Some([a, b]) = &r.home_parts {
        reject = true;
        reasons.push(format!("self-collision at the home pose: {a} meets {b}"));
    }
    let points = r.task.as_ref().map_or(&[][..], |t| &t.points[..]);
    let missed: Vec<&str> = points
        .iter()
        .filter(|p| !p.reachable)
        .map(|p| p.name.as_str())
        .collect();
    if !missed.is_empty() {
        reject = true;
        reasons.push(format!("task points unreachable: {}", missed.join(", ")));
    }
    let over: Vec<&str> = points
        .iter()
        .filter(|p| p.within_rated == Some(false))
        .map(|p| p.name.as_str())
        .collect();
    if !over.is_empty() {
        reject = true;
        reasons.push(format!(
            "torque: no solution found for {} holds the {} kg payload within every joint's rated torque",
            over.join(", "),
            r.torque.as_ref().map_or(0.0, |t| t.payload_kg)
        ));
    }
    let mut warnings = Vec::new();
    let no_torque = TorqueResult::default();
    let torque = r.torque.as_ref().unwrap_or(&no_torque);
    for j in &torque.joints {
        if j.max_found_nm > j.rated_nm {
            let limit = if j.max_found_nm > j.peak_nm {
                format!("its peak {} N m", j.peak_nm)
            } else {
                format!("its rated {} N m", j.rated_nm)
            };
            let q: Vec<String> = j.q.iter().map(|x| format!("{x:.4}")).collect();
            warnings.push(format!(
                "torque: {} needs up to {:.1} N m to hold the {} kg payload, over {limit}, at q = ({}); some joint is over its rating in {:.1} % of the sampled joint space",
                j.joint,
                j.max_found_nm,
                torque.payload_kg,
                q.join(", "),
                100.0 * torque.over_rated_fraction
            ));
        }
    }
    if let Some(f) = r.floor_contact_fraction.filter(|&f| f > 0.5) {
        reasons.push(format!(
            "hits the floor in {:.0} % of joint space",
            100.0 * f
        ));
    }
    if let Some(f) = r.obstacle_contact_fraction.filter(|&f| f > 0.5) {
        reasons.push(format!(
            "meets an obstacle in {:.0} % of joint space",
            100.0 * f
        ));
    }
    if let Some(f) = r.self_collision_fraction.filter(|&f| f > 0.5) {
        reasons.push(format!(
            "self-collides in {:.0} % of joint space",
            100.0 * f
        ));
    }
    if reject
        && let Some(n) = r.twists_tried
        && r.twists_that_work.is_empty()
    {
        reasons.push(format!(
            "no other key twist at one mate passes either ({n} tried)"
        ));
    }
    (reject, reasons, warnings)
}

/// Complete results: equivalence classes, verdicts and reasons. Results
/// must be in index order; the outcome depends on nothing else, so merged
/// shards classify exactly as one run.
pub fn classify(results: &mut [AssemblyResult]) -> Vec<Class> {
    let mut c = Classifier::default();
    let mut classes: Vec<Class> = Vec::new();
    for r in results.iter_mut() {
        let k = c.assign(r);
        if k == classes.len() {
            classes.push(Class {
                name: r.id.clone(),
                members: Vec::new(),
            });
        }
        classes[k].members.push(r.id.clone());
    }
    classes
}

/// Classification one result at a time, in index order: what [`classify`]
/// does, holding only one key and name per class, so that a merge of
/// shards can stream.
#[derive(Debug, Default)]
pub(crate) struct Classifier {
    by_key: BTreeMap<Vec<i64>, usize>,
    names: Vec<String>,
}

impl Classifier {
    /// Give `r` its class, verdict, reasons and warnings; its class's
    /// number (a new class gets the next one, named after `r`).
    pub(crate) fn assign(&mut self, r: &mut AssemblyResult) -> usize {
        let key = dh_key(r);
        let next = self.names.len();
        let c = *self.by_key.entry(key).or_insert(next);
        if c == next {
            self.names.push(r.id.clone());
        }
        r.equivalence_class = self.names[c].clone();
        let (reject, mut reasons, warnings) = judge(r);
        r.warnings = warnings;
        let duplicate = r.equivalence_class != r.id;
        if duplicate {
            reasons.push(format!("same kinematics as {}", r.equivalence_class));
        }
        r.verdict = if reject {
            Verdict::Reject
        } else if duplicate {
            Verdict::Duplicate
        } else {
            Verdict::Accept
        };
        r.reasons = reasons;
        c
    }

    /// The classes' names, by number.
    pub(crate) fn names(&self) -> &[String] {
        &self.names
    }
}

/// Screen the assemblies `range` of a layout in parallel (rayon), calling
/// `progress` once per assembly done. Results come back in index order,
/// unclassified.
pub fn screen_range(
    e: &Enumeration<'_>,
    range: std::ops::Range<u64>,
    cfg: &Config,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<AssemblyResult>, Error> {
    let end = range.end.min(e.len());
    (range.start.min(end)..end)
        .into_par_iter()
        .map(|i| {
            let asm = e.get(i)?;
            let mut r = screen_assembly(&asm, i, cfg);
            if cfg.twist_search
                && let Ok(got) = &r
                && got.stage == Stage::Full
                && judge(got).0
            {
                r = r.and_then(|got| search_twists(e, i, got, cfg));
            }
            progress();
            r
        })
        .collect()
}

/// The key-twist search of a port assembly that its layout's twists
/// reject: each other quarter turn its ports allow at one mate at a time
/// (up to 3 per mate), each screened in full. The first that passes
/// replaces the record (its id carries the twists); every one that passes
/// is named in `twists_that_work`. Pairs of mates and beyond are not
/// searched: 4^m - 1 combinations (4,095 for the thesis arm's 6 mates).
fn search_twists(
    e: &Enumeration<'_>,
    index: u64,
    mut own: AssemblyResult,
    cfg: &Config,
) -> Result<AssemblyResult, Error> {
    let twists = e.twists(index)?.to_vec();
    let options = e.twist_options(index)?;
    let (mut tried, mut working, mut first) = (0, Vec::new(), None);
    for (k, allowed) in options.iter().enumerate() {
        for &t in allowed {
            if (t - twists[k]).abs() < 1e-9 {
                continue;
            }
            let mut tw = twists.clone();
            tw[k] = t;
            let asm = e.get_with_twists(index, &tw)?;
            let r = screen_assembly(&asm, index, cfg)?;
            tried += 1;
            if !judge(&r).0 {
                working.push(r.id.clone());
                first.get_or_insert(r);
            }
        }
    }
    let mut out = match first {
        Some(r) => r,
        None => {
            own.twists_that_work.clear();
            own
        }
    };
    out.twists_tried = Some(tried);
    out.twists_that_work = working;
    Ok(out)
}

/// The ids of a layout's assemblies that are not structurally singular
/// (their task rank is full somewhere in the workspace), in index order:
/// the set the controller tests run on. Samples 64 poses each, without the
/// collision check.
pub fn regular_ids(e: &Enumeration<'_>) -> Result<Vec<String>, Error> {
    let cfg = Config {
        samples: 64,
        collision: false,
        ..Default::default()
    };
    Ok(screen_range(e, 0..e.len(), &cfg, &|| {})?
        .into_iter()
        .filter(|r| !r.structurally_singular)
        .map(|r| r.id)
        .collect())
}
