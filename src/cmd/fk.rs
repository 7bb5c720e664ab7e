//! `mrr fk`: the pose of every link and of the tool.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::AtJoints;
use crate::output::{Matrix4, Table, emit, matrix, rows};
use mrr_catalog::Catalog;
use mrr_kinematics::Pose;
use mrr_report::Rounded;
use serde::Serialize;
use serde::ser::SerializeMap as _;
use std::fmt::Write as _;

/// `--assembly` and `--q`.
pub type Args = AtJoints;

#[derive(Debug, Serialize)]
pub struct FkDoc {
    pub assembly: String,
    pub q: Vec<f64>,
    pub tool: Matrix4,
    pub tool_link: String,
    /// Each link's pose, in chain order (base to tool).
    pub links: Links,
    /// Whether `--q` was given in degrees: the table shows q so.
    #[serde(skip)]
    pub deg: bool,
}

/// Link poses in chain order; JSON and YAML keep them as an object keyed
/// by link name, in that order.
#[derive(Debug)]
pub struct Links(pub Vec<(String, Matrix4)>);

impl Serialize for Links {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl Table for FkDoc {
    fn table(&self) -> String {
        let mut s = if self.deg {
            let q: Vec<String> = self
                .q
                .iter()
                .map(|x| format!("{:.4}", Rounded(x.to_degrees())))
                .collect();
            format!("{} at q = [{}] deg\n", self.assembly, q.join(", "))
        } else {
            format!("{} at q = {:?} rad\n", self.assembly, self.q)
        };
        matrix(&mut s, &format!("tool ({})", self.tool_link), &self.tool);
        for (name, m) in &self.links.0 {
            let _ = writeln!(
                s,
                "{:<14} position [{:>9.5} {:>9.5} {:>9.5}] m",
                name,
                Rounded(m[0][3]),
                Rounded(m[1][3]),
                Rounded(m[2][3])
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
            links: Links(links),
            deg: a.q.deg,
        },
    )
}
