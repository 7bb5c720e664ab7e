//! The Science2019 space: its settings, the module classes and the
//! combinations it is made of.

use super::cursor::Cursor;
use super::setup::{
    Classes, augmented_bases, augmented_eefs, between, check_settings, combos, follows,
    joint_combinations, link_combinations,
};
use crate::error::Error;
use mrr_catalog::timor::{Module, ModuleDb};

/// The settings of Timor's `Science2019` iterator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpaceSettings {
    /// Fewest degrees of freedom.
    pub min_dof: usize,
    /// Most degrees of freedom.
    pub max_dof: usize,
    /// Fewest links between two joint modules.
    pub min_links_between: usize,
    /// Most links between two joint modules.
    pub max_links_between: usize,
    /// Most links between the base and the first joint module.
    pub max_links_before: usize,
    /// Most links between the last joint module and the end-effector.
    pub max_links_after: usize,
}

impl Default for SpaceSettings {
    /// Timor's defaults: up to 6 DoF, up to 3 links between joints.
    fn default() -> Self {
        SpaceSettings {
            min_dof: 0,
            max_dof: 6,
            min_links_between: 0,
            max_links_between: 3,
            max_links_before: 0,
            max_links_after: 0,
        }
    }
}

/// What a module is in the Science2019 space (Timor's
/// `module_classification`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModuleClass {
    /// Has a `base` connector.
    Base,
    /// Has no joint.
    Link,
    /// Has joints.
    Joint,
    /// Has an `eef` connector.
    EndEffector,
}

/// Classify a module as Timor does, refusing the ambiguous ones.
pub fn classify(m: &Module) -> Result<ModuleClass, String> {
    let n_conn = m.connectors().count();
    let has = |k: &str| m.connectors().any(|(_, c)| c.kind == k);
    let (class, unique) = if has("base") {
        (
            ModuleClass::Base,
            m.bodies.len() == 1
                && m.joints.is_empty()
                && n_conn == 2
                && !m.connectors().all(|(_, c)| c.kind == "base"),
        )
    } else if has("eef") {
        (
            ModuleClass::EndEffector,
            m.bodies.len() == 1 && m.joints.is_empty() && n_conn == 2,
        )
    } else if !m.joints.is_empty() {
        // A serial module: bodies in a line of joints, one connector at
        // each end (Timor's degree test on the module graph).
        let mut degree = vec![0usize; m.bodies.len()];
        for j in &m.joints {
            degree[j.parent] += 1;
            degree[j.child] += 1;
        }
        for (b, body) in m.bodies.iter().enumerate() {
            degree[b] += body.connectors.len();
        }
        (
            ModuleClass::Joint,
            m.bodies.len() == m.joints.len() + 1 && degree.iter().all(|&d| d == 2),
        )
    } else {
        (ModuleClass::Link, m.bodies.len() == 1)
    };
    if unique {
        Ok(class)
    } else {
        Err(format!(
            "module `{}` ({}) is not clearly a base, link, joint or end-effector module",
            m.id, m.name
        ))
    }
}

/// Timor's Science2019 space of a database: every serial chain of a base
/// (and up to `max_links_before` links), joint modules with up to
/// `max_links_between` links between each two, and (up to
/// `max_links_after` links and) an end-effector, with a total DoF in
/// `min_dof..=max_dof`. The same assemblies, counted and ordered as Timor's
/// iterator: links fastest, then joint combinations, end-effectors, bases.
#[derive(Debug, Clone)]
pub struct Science2019<'c> {
    pub(super) db: &'c ModuleDb,
    pub(super) settings: SpaceSettings,
    /// `follows[a][b]`: a male connector of module a mates a female one of b.
    pub(super) follows: Vec<Vec<bool>>,
    pub(super) link_combinations: Vec<Vec<usize>>,
    /// Per (parent joint, child joint) module indices: the link
    /// combinations (indices into `link_combinations`) between them.
    pub(super) between: Vec<Vec<u32>>,
    pub(super) joint_combinations: Vec<Vec<usize>>,
    pub(super) augmented_bases: Vec<Vec<usize>>,
    pub(super) augmented_eefs: Vec<Vec<usize>>,
    /// Per (augmented base, augmented eef): valid joint combinations.
    pub(super) combos: Vec<Vec<u32>>,
    /// Number of joint modules.
    pub(super) nj: usize,
    /// The joint modules (database indices), sorted by id.
    pub(super) joints: Vec<usize>,
}

impl<'c> Science2019<'c> {
    /// Set up the space: classify the modules, find which follows which,
    /// and the link and joint combinations.
    pub fn new(db: &'c ModuleDb, settings: SpaceSettings) -> Result<Self, Error> {
        let space = |reason: String| Error::Space {
            database: db.name.clone(),
            reason,
        };
        check_settings(&settings).map_err(space)?;
        let classes = Classes::of(db).map_err(space)?;
        let follows = follows(db).map_err(space)?;
        let link_combinations =
            link_combinations(&classes.links, &settings, &follows).map_err(space)?;
        let joints = &classes.joints;
        let nj = joints.len();
        let between = between(joints, &link_combinations, &follows);
        let joint_combinations =
            joint_combinations(db, &settings, &classes, &between).map_err(space)?;
        let augmented_bases =
            augmented_bases(&classes.bases, &link_combinations, &settings, &follows);
        let augmented_eefs = augmented_eefs(&classes.eefs, &link_combinations, &settings, &follows);
        let combos = combos(
            &augmented_bases,
            &augmented_eefs,
            &joint_combinations,
            &follows,
        );
        let joint_pos = |m: usize| joints.iter().position(|&j| j == m).unwrap_or(0);
        let joint_combinations = joint_combinations
            .into_iter()
            .map(|c| c.into_iter().map(joint_pos).collect())
            .collect();
        Ok(Science2019 {
            db,
            settings,
            follows,
            link_combinations,
            between,
            joint_combinations,
            augmented_bases,
            augmented_eefs,
            combos,
            nj,
            joints: classes.joints,
        })
    }

    /// The settings.
    pub fn settings(&self) -> SpaceSettings {
        self.settings
    }

    /// The database.
    pub fn db(&self) -> &'c ModuleDb {
        self.db
    }

    /// Whether module `a`'s male connector mates module `b`'s female one.
    pub fn follows(&self, a: usize, b: usize) -> bool {
        self.follows[a][b]
    }

    /// Number of assemblies (Timor's `len()`), without walking them.
    pub fn count(&self) -> u128 {
        let mut total = 0u128;
        for jcs in &self.combos {
            for &jc in jcs {
                let c = &self.joint_combinations[jc as usize];
                total += c
                    .windows(2)
                    .map(|w| self.between[w[0] * self.nj + w[1]].len() as u128)
                    .product::<u128>();
            }
        }
        total
    }

    /// A cursor over the assemblies, in Timor's order.
    pub fn cursor(&self) -> Cursor<'_, 'c> {
        Cursor {
            space: self,
            pair: 0,
            jc: 0,
            links: Vec::with_capacity(self.settings.max_dof),
            started: false,
            buf: Vec::with_capacity(16),
        }
    }
}
