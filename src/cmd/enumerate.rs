//! `mrr enumerate`: every port assembly of a layout, or the Science2019
//! space of a Timor module database.

use crate::args::Global;
use crate::failure::Failure;
use crate::output::{Table, emit};
use anyhow::anyhow;
use mrr_assembly::{Assembly, Enumeration, JointKind};
use mrr_assembly::{Science2019, SpaceSettings};
use mrr_catalog::Catalog;
use mrr_catalog::timor::ModuleDb;
use serde::ser::SerializeSeq as _;
use serde::{Serialize, Serializer};
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Layout name.
    #[arg(long, default_value = "thesis")]
    pub layout: String,
    /// Timor database: the fewest degrees of freedom.
    #[arg(long, value_name = "N")]
    pub min_dof: Option<usize>,
    /// Timor database: the most degrees of freedom [default: 6].
    #[arg(long, value_name = "N")]
    pub max_dof: Option<usize>,
    /// Timor database: the fewest links between two joint modules [default: 0].
    #[arg(long, value_name = "K")]
    pub min_links_between: Option<usize>,
    /// Timor database: the most links between two joint modules [default: 3].
    #[arg(long, value_name = "K")]
    pub max_links_between: Option<usize>,
    /// Timor database: the most links between the base and the first joint [default: 0].
    #[arg(long, value_name = "K")]
    pub max_links_before: Option<usize>,
    /// Timor database: the most links between the last joint and the end-effector [default: 0].
    #[arg(long, value_name = "K")]
    pub max_links_after: Option<usize>,
    /// Timor database: list every assembly's module ids, not just the count.
    #[arg(long)]
    pub list: bool,
    /// Timor database: also build every assembly's model and compute its
    /// tool pose at N Halton samples within the joint limits (the work of
    /// a design search per candidate; scripts/timor-anchors.py times it).
    #[arg(long, value_name = "N")]
    pub fk_poses: Option<usize>,
}

impl Args {
    fn timor_flags(&self) -> bool {
        self.min_dof.is_some()
            || self.max_dof.is_some()
            || self.min_links_between.is_some()
            || self.max_links_between.is_some()
            || self.max_links_before.is_some()
            || self.max_links_after.is_some()
            || self.list
            || self.fk_poses.is_some()
    }

    fn settings(&self) -> SpaceSettings {
        let d = SpaceSettings::default();
        SpaceSettings {
            min_dof: self.min_dof.unwrap_or(d.min_dof),
            max_dof: self.max_dof.unwrap_or(d.max_dof),
            min_links_between: self.min_links_between.unwrap_or(d.min_links_between),
            max_links_between: self.max_links_between.unwrap_or(d.max_links_between),
            max_links_before: self.max_links_before.unwrap_or(d.max_links_before),
            max_links_after: self.max_links_after.unwrap_or(d.max_links_after),
        }
    }
}

/// The settings, as the JSON names them.
#[derive(Debug, Serialize)]
pub struct SpaceDoc {
    pub min_dof: usize,
    pub max_dof: usize,
    pub min_links_between: usize,
    pub max_links_between: usize,
    pub max_links_before: usize,
    pub max_links_after: usize,
}

/// A Timor database's Science2019 space: the count and, with `--list`,
/// the module ids of each assembly in Timor's order, written as the
/// space is walked.
#[derive(Debug, Serialize)]
pub struct TimorEnumerateDoc<'s> {
    pub database: String,
    pub settings: SpaceDoc,
    pub count: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fk: Option<FkDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub assemblies: Option<Listing<'s>>,
}

/// What `--fk-poses` did.
#[derive(Debug, Serialize)]
pub struct FkDoc {
    /// Assemblies walked.
    pub assemblies: u64,
    /// Assemblies modelled (the others have a prismatic joint).
    pub built: u64,
    /// Tool poses computed.
    pub poses: u64,
    /// The sum of all tool positions' coordinates, m.
    pub checksum: f64,
}

#[derive(Debug)]
pub struct Listing<'s>(&'s Science2019<'s>);

impl Serialize for Listing<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let db = self.0.db();
        let mut seq = s.serialize_seq(usize::try_from(self.0.count()).ok())?;
        let mut cursor = self.0.cursor();
        let mut ids: Vec<&str> = Vec::new();
        while let Some(modules) = cursor.next() {
            ids.clear();
            ids.extend(modules.iter().map(|&i| db.modules[i].id.as_str()));
            seq.serialize_element(&ids)?;
        }
        seq.end()
    }
}

impl Table for TimorEnumerateDoc<'_> {
    fn table(&self) -> String {
        let mut s = format!(
            "database {}: {} assemblies (Science2019, {}..={} DoF, <= {} links between joints)\n",
            self.database,
            self.count,
            self.settings.min_dof,
            self.settings.max_dof,
            self.settings.max_links_between
        );
        if let Some(f) = &self.fk {
            let _ = writeln!(
                s,
                "{} assemblies walked, {} modelled, {} tool poses, checksum {:.12}",
                f.assemblies, f.built, f.poses, f.checksum
            );
        }
        if let Some(l) = &self.assemblies {
            let db = l.0.db();
            let mut cursor = l.0.cursor();
            while let Some(modules) = cursor.next() {
                let ids: Vec<&str> = modules.iter().map(|&i| db.modules[i].id.as_str()).collect();
                s.push_str(&ids.join(","));
                s.push('\n');
            }
        }
        s
    }
}

fn run_timor(g: &Global, db: &ModuleDb, a: &Args) -> Result<(), Failure> {
    let st = a.settings();
    let space = Science2019::new(db, st)?;
    let fk = a.fk_poses.map(|n| {
        let r = mrr_kinematics::space_fk(&space, n);
        FkDoc {
            assemblies: r.assemblies,
            built: r.built,
            poses: r.poses,
            checksum: r.checksum,
        }
    });
    emit(
        g.format,
        &TimorEnumerateDoc {
            database: db.name.clone(),
            settings: SpaceDoc {
                min_dof: st.min_dof,
                max_dof: st.max_dof,
                min_links_between: st.min_links_between,
                max_links_between: st.max_links_between,
                max_links_before: st.max_links_before,
                max_links_after: st.max_links_after,
            },
            count: u64::try_from(space.count()).unwrap_or(u64::MAX),
            fk,
            assemblies: a.list.then_some(Listing(&space)),
        },
    )
}

#[derive(Debug, Serialize)]
pub struct JointPorts {
    pub joint: String,
    pub module: String,
    pub input: String,
    pub output: String,
}

#[derive(Debug, Serialize)]
pub struct EnumeratedAssembly {
    pub id: String,
    pub index: u64,
    pub ports: Vec<JointPorts>,
    pub joint_kinds: Vec<JointKind>,
}

#[derive(Debug, Serialize)]
pub struct EnumerateDoc {
    pub layout: String,
    pub count: u64,
    pub assemblies: Vec<EnumeratedAssembly>,
}

impl Table for EnumerateDoc {
    fn table(&self) -> String {
        let mut s = format!("layout {}: {} port assemblies\n", self.layout, self.count);
        let _ = writeln!(s, "{:>5}  {:<28}  joint kinds", "index", "id");
        for a in &self.assemblies {
            let kinds: Vec<&str> = a.joint_kinds.iter().map(|k| k.as_str()).collect();
            let _ = writeln!(s, "{:>5}  {:<28}  {}", a.index, a.id, kinds.join(" "));
        }
        s
    }
}

fn joint_ports(asm: &Assembly<'_>) -> Vec<JointPorts> {
    asm.joints()
        .into_iter()
        .zip(asm.joint_ports())
        .map(|((node, _), (input, output))| JointPorts {
            joint: node.name.clone(),
            module: node.module.name.clone(),
            input,
            output: output.unwrap_or_default(),
        })
        .collect()
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    if let Some(db) = &cat.timor {
        return run_timor(g, db, a);
    }
    if a.timor_flags() {
        return Err(anyhow!(
            "--min-dof, --max-dof, --*-links-* and --list walk a Timor module database's space; pass --catalog PATH/modules.json"
        )
        .into());
    }
    let e = Enumeration::new(cat, &a.layout).map_err(|e| crate::input::named(cat, e))?;
    let mut assemblies = Vec::with_capacity(e.len() as usize);
    for (index, asm) in (0..e.len()).zip(e.iter()) {
        let asm = asm?;
        assemblies.push(EnumeratedAssembly {
            id: asm.id.clone(),
            index,
            ports: joint_ports(&asm),
            joint_kinds: asm.joint_kinds(),
        });
    }
    emit(
        g.format,
        &EnumerateDoc {
            layout: a.layout.clone(),
            count: e.len(),
            assemblies,
        },
    )
}
