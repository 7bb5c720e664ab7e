//! Assemblies of modular robots: which module instance carries which, through
//! which ports, with which key twist.
//!
//! An [`Assembly`] is a petgraph tree: module instances are nodes, port mates
//! (parent output port to child input port, with the key twist) are edges,
//! rooted at the base flange. Building one validates it and reports every
//! problem at once: unknown ports, ports used twice, interfaces that do not
//! match, twists no keyway allows, cycles, instances not joined to the base.
//!
//! A layout's port assemblies are enumerated by [`Enumeration`], a bijection
//! between a mixed-radix index and the port choices (4^n for the thesis's
//! joints), with a stable readable id for each (`thesis:AA-RR-RR`).
//! This crate computes no kinematics.
//!
//! ```
//! let catalog = mrr_catalog::embedded().unwrap();
//! let all = mrr_assembly::Enumeration::new(&catalog, "thesis").unwrap();
//! assert_eq!(all.len(), 64); // 4^3, thesis equation 2.1
//! let puma = mrr_assembly::resolve(&catalog, "puma").unwrap();
//! assert_eq!(puma.id, "thesis:AA-RR-RR");
//! let kinds: Vec<_> = puma.joint_kinds().iter().map(|k| k.as_str()).collect();
//! assert_eq!(kinds, ["rotational", "pivotal", "pivotal"]);
//! ```

mod enumerate;
mod error;
mod graph;
mod id;
pub mod timor_space;

pub use enumerate::Enumeration;
pub use error::{Diagnostic, Error, Problem};
pub use graph::{Assembly, JointKind, Mate, Node, Visit, twist_allowed};
pub use id::{from_def, parse_ports, resolve, validate_catalog};
pub use timor_space::{Science2019, SpaceSettings, TimorChain};
