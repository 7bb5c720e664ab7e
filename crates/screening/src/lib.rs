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

mod coarse;
mod collide;
mod config;
mod judge;
#[cfg(feature = "parquet")]
pub mod parquet;
mod pipeline;
pub mod rank;
mod run;
pub mod shard;
mod singular;
mod sweep;
mod task;
mod torque;
mod twists;
mod types;

pub use collide::{
    Collider, CollisionMatrix, Contacts, DEFAULT_MARGIN, Hit, PairReason, collision_matrix,
};
pub use config::{COARSE_SAMPLES, Config, MAX_PAYLOAD_KG, MAX_SAMPLE_BYTES, PointGoal};
pub(crate) use judge::Classifier;
pub use judge::{Class, class_key, classify, shard_verdict};
pub use pipeline::{regular_ids, screen_assembly, screen_range};
pub use rank::{Ranking, Weights, rank_accepted};
pub use run::{Screening, ik_families, ik_summary, screen};
pub use shard::{Settings, Shard};
pub use singular::{Task, rank, singular_values};
pub use task::ik_free;
pub(crate) use types::SweepFigures;
pub use types::{
    AssemblyResult, FloorContact, JointRange, JointTorque, Manipulability, ObstacleContact,
    PointResult, SamplePoint, Stage, Stats, TaskResult, TorqueResult, Verdict,
};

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
