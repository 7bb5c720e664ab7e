//! `mrr urdf`: an assembly's URDF.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::AssemblyArg;
use crate::output::{only_native, to_file_or_stdout};
use mrr_catalog::Catalog;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Output file; standard output without it.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    only_native(g.format, "urdf", "URDF XML")?;
    let (id, name, model) = a.assembly.id_and_model(cat)?;
    // The robot name is a valid ROS name: a named assembly keeps its name
    // (`puma`), an id is made one (`thesis:AA-RR-RR` ->
    // `thesis_aa_rr_rr_1643980d`), as `mrr ros2` names its package.
    let name = mrr_urdf::ros_name(name.as_deref().unwrap_or(&id));
    let xml = mrr_urdf::to_string(&model, &name).map_err(Failure::internal)?;
    to_file_or_stdout(a.output.as_deref(), &xml)
}
