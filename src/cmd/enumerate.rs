//! `mrr enumerate`: every port assembly of a layout.

use crate::args::Global;
use crate::failure::Failure;
use crate::output::{Table, emit};
use mrr_assembly::{Assembly, Enumeration, JointKind};
use mrr_catalog::Catalog;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Layout name.
    #[arg(long, default_value = "thesis")]
    pub layout: String,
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
