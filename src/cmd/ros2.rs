//! `mrr ros2`: a ROS 2 description package for an assembly.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, read_bounds};
use crate::output::folder::Folder;
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_kinematics::Model;
use mrr_screening::PairReason;
use mrr_urdf::ros2::request::MAX_SAMPLES;
use mrr_urdf::ros2::{BoundsFit, Bus, Drive, Package, PackageHardware, Request};
use mrr_urdf::srdf::{DisabledPair, Reason};
use std::path::PathBuf;

/// Padding of every collision shape when the SRDF's pairs are found, m: a
/// pair called never-colliding kept at least 2 mm apart in every sample.
pub const SRDF_PADDING_M: f64 = 0.001;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HardwareArg {
    /// mock_components/GenericSystem: commands mirrored to states.
    Mock,
    /// ros2_canopen's RobotSystem: each joint a CiA 402 drive in cyclic
    /// synchronous torque, with bus.yml and the drives' EDS files.
    Canopen,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// The workspace's `src` folder: the robot package goes to DIR/NAME,
    /// its MoveIt configuration to DIR/NAME_moveit_config. Created when
    /// missing; one with files mrr did not write, or edited since, is
    /// refused (docs/cli.md, "Folders mrr writes").
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// Write into --output even where it holds files mrr did not write or
    /// that were edited since (files mrr did not write are still kept).
    #[arg(long)]
    pub force: bool,
    /// What the ros2_control system drives.
    #[arg(long, value_enum, default_value_t = HardwareArg::Mock)]
    pub hardware: HardwareArg,
    /// Bounds file from `mrr bounds` (needed for --hardware canopen): the
    /// loop rate (SYNC period), the heartbeat timeout, the trajectory
    /// controller's PID gains and the joints' acceleration limits.
    #[arg(long, value_name = "FILE")]
    pub bounds: Option<PathBuf>,
    /// Joint-space samples for the SRDF's never-colliding pairs, 1 to 10^7.
    #[arg(long, default_value_t = 10_000, value_parser = crate::args::count(1, MAX_SAMPLES as u64))]
    pub samples: usize,
    /// Seed of those samples.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// SocketCAN interface of the bus.
    #[arg(long, default_value = "can0")]
    pub can_interface: String,
    /// Node ids of the joints' drives, in chain order (default 1..n).
    #[arg(long, value_delimiter = ',', value_name = "ID,...")]
    pub nodes: Option<Vec<u8>>,
    /// The CANopen master's node id, 1 to 127.
    #[arg(long, default_value_t = 127, value_parser = clap::value_parser!(u8).range(1..=127))]
    pub master_node: u8,
    /// package.xml's maintainer, `"Name <e-mail>"`: whoever answers for
    /// the package (no default: mrr does not guess it, and refuses the
    /// example domains).
    #[arg(long, value_name = "\"NAME <E-MAIL>\"")]
    pub maintainer: String,
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    crate::output::only_native(g.format, "ros2", "a package directory")?;
    let (asm, model) = a.assembly.model(cat)?;
    let n = model.dof();
    // An unreadable bounds file is one more problem, reported with the rest.
    let (file, unreadable) = match a.bounds.as_deref().map(read_bounds) {
        Some(Ok(f)) => (Some(f), None),
        Some(Err(e)) => (None, Some(format!("{:#}", e.error()))),
        None => (None, None),
    };
    let path = a.bounds.as_ref().map(|p| p.display().to_string());
    let request = Request {
        assembly: &asm.id,
        dof: n,
        maintainer: &a.maintainer,
        nodes: a.nodes.as_deref(),
        canopen: a.hardware == HardwareArg::Canopen,
        has_bounds: a.bounds.is_some(),
        samples: a.samples,
    };
    let fit = file.as_ref().map(|f| BoundsFit {
        path: path.as_deref().unwrap_or_default(),
        assembly: &f.assembly,
        joints: f.joints.len(),
        gains: f.controller.pid.len(),
        problems: f.problems(),
    });
    let (mut problems, maintainer, nodes) = request.check(fit);
    problems.extend(unreadable);
    let Some(maintainer) = maintainer.filter(|_| problems.is_empty()) else {
        return Err(anyhow!(problems.join("\n")).into());
    };
    // The folder is checked before the collision search.
    let mut out = Folder::prepare(&a.output, "--output", a.force)?;
    let hardware = match (&a.hardware, &file) {
        (HardwareArg::Canopen, Some(f)) => {
            PackageHardware::Canopen(bus(cat, &model, f, &nodes, a)?)
        }
        _ => PackageHardware::Mock,
    };
    let (disabled, note) = disabled_pairs(&model, a.samples, a.seed);
    // A named assembly keeps its name (`puma`), as `mrr urdf` does.
    let id = asm.name.clone().unwrap_or_else(|| asm.id.clone());
    let pkg = Package {
        model: &model,
        id: &id,
        hardware,
        disabled: &disabled,
        collision_note: note.clone(),
        acceleration: file.as_ref().map(|f| vec![f.motion.acceleration; n]),
        maintainer,
        version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    let files = pkg.files()?;
    for f in &files {
        out.write(&f.path, &f.text)?;
    }
    crate::output::stdout(&format!(
        "wrote ROS 2 packages `{}` and `{}` ({} files) to {}\n{note}\n",
        pkg.name(),
        pkg.moveit_name(),
        files.len(),
        a.output.display()
    ))
}

/// The CANopen bus of the package: one drive per joint, each with its
/// catalog module's EDS.
fn bus(
    cat: &Catalog,
    model: &Model,
    f: &mrr_control::BoundsFile,
    nodes: &[u8],
    a: &Args,
) -> Result<Bus, Failure> {
    let cpr = mrr_nodes::MOTOR_COUNTS_PER_REV;
    let mut drives = Vec::with_capacity(model.dof());
    let mut eds: Vec<(String, String)> = Vec::new();
    for (i, j) in model.joints.iter().enumerate() {
        let spec = cat
            .module(&j.module)
            .and_then(|m| m.joint.as_ref())
            .ok_or_else(|| anyhow!("`{}` is not a joint module", j.module))?;
        let eds_file = format!("{}.eds", j.module);
        if !eds.iter().any(|(f, _)| *f == eds_file) {
            eds.push((
                eds_file.clone(),
                mrr_nodes::drive_eds(*nodes.get(i).unwrap_or(&1), &j.module, spec),
            ));
        }
        let p = &f.controller.pid[i];
        drives.push(Drive {
            node: nodes.get(i).copied().unwrap_or(0),
            eds_file,
            counts_per_rev: cpr,
            ratio: spec.drive.ratio,
            rated_motor_torque: spec.motor.rated_torque,
            gains: [p.kp, p.ki, p.kd],
        });
    }
    Ok(Bus {
        can_interface: a.can_interface.clone(),
        master_node: a.master_node,
        rate_hz: f.controller.rate_hz,
        heartbeat_ms: mrr_nodes::HEARTBEAT_MS,
        heartbeat_timeout_s: f.controller.supervision.heartbeat_timeout_s,
        drives,
        eds,
    })
}

/// The SRDF's disabled pairs, found on `samples` seeded samples, and the
/// note on how.
fn disabled_pairs(model: &Model, samples: usize, seed: u64) -> (Vec<DisabledPair>, String) {
    let m = mrr_screening::collision_matrix(model, samples, seed, SRDF_PADDING_M);
    let disabled = m
        .pairs
        .iter()
        .map(|&(x, y, r)| DisabledPair {
            link1: model.parts[x].name.clone(),
            link2: model.parts[y].name.clone(),
            reason: match r {
                PairReason::Adjacent => Reason::Adjacent,
                PairReason::Default => Reason::Default,
                PairReason::Never => Reason::Never,
            },
        })
        .collect();
    let count = |r| m.pairs.iter().filter(|p| p.2 == r).count();
    let counts = (
        count(PairReason::Adjacent),
        count(PairReason::Default),
        count(PairReason::Never),
    );
    let note = mrr_urdf::ros2::collision_note(m.total, counts, m.samples, m.seed, m.padding);
    (disabled, note)
}
