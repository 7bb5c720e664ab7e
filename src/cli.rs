//! The top-level command line: global options and one enum arm per
//! subcommand. A new subcommand is one file in `cmd/` and one arm here.
//! The options every command shares live in `args.rs`, below both this
//! file and `cmd/`, so that no import points back up.

use crate::args::Global;
use crate::cmd;
use crate::failure::Failure;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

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

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check or list the module catalog.
    Catalog(cmd::catalog::Args),
    /// Screen every port assembly of a layout: singularity, manipulability,
    /// reach, workspace, self-collision, task reachability, equivalence.
    #[command(args_conflicts_with_subcommands = true)]
    Screen(cmd::screen::Args),
    /// List every port assembly of a layout.
    Enumerate(cmd::enumerate::Args),
    /// The DH table of an assembly.
    Dh(cmd::dh::Args),
    /// Forward kinematics: the pose of every link and of the tool.
    Fk(cmd::fk::Args),
    /// The 6 x n geometric Jacobian at the tool (root frame, linear rows first).
    Jacobian(cmd::jacobian::Args),
    /// Rigid-body dynamics at one state: mass matrix, inverse-dynamics torques, gravity.
    Dynamics(cmd::dynamics::Args),
    /// Joint bounds and control-law constants of the decentralized robust
    /// controller (thesis eqs. 4.8-4.11, 4.15-4.39), for the controller to load.
    Bounds(cmd::bounds::Args),
    /// Simulate the robot with flexible joints under constant or sinusoidal motor torques.
    Simulate(cmd::simulate::Args),
    /// Fit stiffness or friction from measurements, or make synthetic ones.
    Calibrate(cmd::calibrate::Args),
    /// The closed loop over a simulated CAN bus: a CANopen controller node,
    /// one emulated CiA 402 drive per joint, the flexible-joint plant.
    Demo(cmd::demo::Args),
    /// Reproduce the thesis's experiments in simulation.
    Experiment(cmd::experiment::Args),
    /// A virtual CAN bus for several processes.
    Bus(cmd::bus::Args),
    /// The emulated CiA 402 drive.
    Drive(cmd::drive::Args),
    /// Find the unconfigured drives on a bus (CiA 305 LSS), number them in
    /// chain order and name the assembly they form.
    Discover(cmd::discover::Args),
    /// The CANopen controller node.
    Control(cmd::control::Args),
    /// Every distinct joint solution for a tool pose or position, within
    /// the limits and free of collision (exit 5 when there is none).
    Ik(cmd::ik::Args),
    /// Write an assembly's URDF.
    Urdf(cmd::urdf::Args),
    /// Write a ROS 2 description package for an assembly: URDF with
    /// ros2_control, SRDF, controllers, joint limits, launch file, and for
    /// CANopen hardware the bus description and the drives' EDS files.
    Ros2(cmd::ros2::Args),
}

/// Every option that takes a value takes a negative number too, in every
/// subcommand: `--samples -5` then reaches the option's range check and
/// hears its limits, where clap alone would call `-5` an unknown argument.
fn negatives(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negatives)
}

/// The command line of this process; clap's own errors exit 2.
pub fn parse() -> Cli {
    let matches = negatives(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

impl Cli {
    /// Load the catalog and run the command.
    pub fn run(self) -> Result<(), Failure> {
        let catalog = crate::input::load_catalog(&self.global)?;
        let (g, cat) = (&self.global, &catalog);
        match &self.command {
            Command::Catalog(a) => cmd::catalog::run(g, cat, a),
            Command::Screen(a) => cmd::screen::run(g, cat, a),
            Command::Enumerate(a) => cmd::enumerate::run(g, cat, a),
            Command::Dh(a) => cmd::dh::run(g, cat, a),
            Command::Fk(a) => cmd::fk::run(g, cat, a),
            Command::Jacobian(a) => cmd::jacobian::run(g, cat, a),
            Command::Dynamics(a) => cmd::dynamics::run(g, cat, a),
            Command::Bounds(a) => cmd::bounds::run(g, cat, a),
            Command::Simulate(a) => cmd::simulate::run(g, cat, a),
            Command::Calibrate(a) => cmd::calibrate::run(g, cat, a),
            Command::Demo(a) => cmd::demo::run(g, cat, a),
            Command::Experiment(a) => cmd::experiment::run(g, cat, a),
            Command::Bus(a) => cmd::bus::run(g, a),
            Command::Drive(a) => cmd::drive::run(g, cat, a),
            Command::Discover(a) => cmd::discover::run(g, cat, a),
            Command::Control(a) => cmd::control::run(g, cat, a),
            Command::Ik(a) => cmd::ik::run(g, cat, a),
            Command::Urdf(a) => cmd::urdf::run(g, cat, a),
            Command::Ros2(a) => cmd::ros2::run(g, cat, a),
        }
    }
}
