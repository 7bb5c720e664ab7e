//! Kinematic model of a modular robot assembly.
//!
//! [`Model::new`] turns a serial [`mrr_assembly::Assembly`] into joint
//! frames, body mass properties and parts (the URDF links); the model gives
//! forward kinematics of every body and of the tool, the 6 x n geometric
//! Jacobian (root frame, linear rows first), position IK, and its DH table
//! extracted from the axis lines ([`DhTable::standard`]). The hot paths
//! (`tool_pose`, `body_frames`, `jacobian`) do not allocate.
//!
//! ```
//! use mrr_kinematics::{DhTable, Model};
//! let catalog = mrr_catalog::embedded().unwrap();
//! let asm = mrr_assembly::resolve(&catalog, "puma").unwrap();
//! let model = Model::new(&asm).unwrap();
//! let q = [0.3, -0.4, 0.5];
//! let dh = DhTable::standard(&model);
//! assert!(dh.fk(&q).max_diff(&model.tool_pose(&q)) < 1e-12);
//! ```

mod dh;
mod error;
mod fk;
mod ik;
mod model;
mod pose;
pub mod sample;
mod timor;
mod trig;
mod wrist;

pub use dh::{Convention, DhRow, DhTable, modified_link, standard_link};
pub use error::Error;
pub use ik::{
    Decomposition, Family, GEO_TOL, IkMethod, IkOptions, IkOutcome, IkReport, IkSolution, IkSolver,
    IkStop, IkTarget, PoseIkOptions, SolutionInfo, axis_turn, pose_errors, rotation_vector,
};
pub use model::{Geometry, Joint, MassProps, Model, Part, PartJoint, mate_transform};
pub use mrr_catalog::Shape;
pub use pose::{JointOrigin, Pose};
pub use timor::{SpaceFk, pose_of, sample_within, space_fk};
pub use trig::sin_cos;
pub use wrist::SphericalWrist;
