//! Command-line arguments.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Modular and reconfigurable robots: module catalog, port assemblies,
/// kinematic models, DH tables and URDF.
#[derive(Debug, Parser)]
#[command(name = "mrr", version, about, long_about = None)]
pub struct Cli {
    #[command(flatten)]
    pub global: Global,
    #[command(subcommand)]
    pub command: Command,
}

/// Options every command takes.
#[derive(Debug, Args)]
pub struct Global {
    /// Output format.
    #[arg(long, global = true, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// A catalog folder (or file) to use instead of the embedded one.
    #[arg(long, global = true, value_name = "DIR")]
    pub catalog: Option<PathBuf>,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    Table,
    /// JSON, field names as documented in the README.
    Json,
    /// The same structure as JSON, in YAML.
    Yaml,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check or list the module catalog.
    Catalog {
        #[command(subcommand)]
        action: CatalogAction,
    },
    /// List every port assembly of a layout.
    Enumerate {
        /// Layout name.
        #[arg(long, default_value = "thesis")]
        layout: String,
    },
    /// The DH table of an assembly.
    Dh {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Modified (Craig) DH instead of standard DH.
        #[arg(long)]
        modified: bool,
    },
    /// Forward kinematics: the pose of every link and of the tool.
    Fk {
        #[command(flatten)]
        assembly: AssemblyArg,
        #[command(flatten)]
        q: JointArgs,
    },
    /// The 6 x n geometric Jacobian at the tool (root frame, linear rows first).
    Jacobian {
        #[command(flatten)]
        assembly: AssemblyArg,
        #[command(flatten)]
        q: JointArgs,
    },
    /// Write an assembly's URDF.
    Urdf {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Output file; standard output without it.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

#[derive(Debug, Subcommand)]
pub enum CatalogAction {
    /// Validate every file, layout and named assembly; report every problem.
    Validate,
    /// List modules, layouts, named assemblies and tasks.
    List,
}

#[derive(Debug, Args)]
pub struct AssemblyArg {
    /// A named assembly (puma), an id (thesis:AA-RR-RR) or LAYOUT#INDEX.
    #[arg(long, short = 'a', value_name = "ID")]
    pub assembly: String,
}

#[derive(Debug, Args)]
pub struct JointArgs {
    /// Joint values, comma separated, in radians (degrees with --deg).
    /// A negative first value needs `=`: --q=-0.5,1,0
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    pub q: String,
    /// Read --q in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Accept joint values outside the joint ranges.
    #[arg(long)]
    pub ignore_limits: bool,
}
