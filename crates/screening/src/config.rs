//! Screening settings: what to sample, check and how finely.

use crate::{DEFAULT_MARGIN, Error, Task};
use nalgebra::Vector3;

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

/// A task point's tool axis (root frame) and tolerance.
pub type PointGoal = (Option<Vector3<f64>>, mrr_catalog::Tolerance);
