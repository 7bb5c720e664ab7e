//! `mrr fk`: the pose of every link and of the tool.

use crate::Failure;
use crate::cli::Global;
use crate::input::AtJoints;
use crate::output::{Matrix4, Table, emit, matrix, rows};
use mrr_catalog::Catalog;
use mrr_kinematics::Pose;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// `--assembly` and `--q`.
pub type Args = AtJoints;

#[derive(Debug, Serialize)]
pub struct FkDoc {
    pub assembly: String,
    pub q: Vec<f64>,
    pub tool: Matrix4,
    pub tool_link: String,
    pub links: BTreeMap<String, Matrix4>,
}

impl Table for FkDoc {
    fn table(&self) -> String {
        let mut s = format!("{} at q = {:?} rad\n", self.assembly, self.q);
        matrix(&mut s, &format!("tool ({})", self.tool_link), &self.tool);
        for (name, m) in &self.links {
            let _ = writeln!(
                s,
                "{:<14} position [{:>9.5} {:>9.5} {:>9.5}] m",
                name, m[0][3], m[1][3], m[2][3]
            );
        }
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (id, _, model) = a.assembly.id_and_model(cat)?;
    let q = a.q.values(&model)?;
    let mut frames = vec![Pose::IDENTITY; model.dof()];
    let mut poses = vec![Pose::IDENTITY; model.parts.len()];
    model.part_poses(&q, &mut frames, &mut poses);
    let links = model
        .parts
        .iter()
        .zip(&poses)
        .map(|(p, t)| (p.name.clone(), rows(t)))
        .collect();
    let tool = model.tool_pose(&q);
    emit(
        g.format,
        &FkDoc {
            assembly: id,
            q,
            tool: rows(&tool),
            tool_link: "tcp".into(),
            links,
        },
    )
}
