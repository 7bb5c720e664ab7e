//! `mrr ros2`: a ROS 2 description package for an assembly.

use crate::Failure;
use crate::cli::Global;
use crate::input::{AssemblyArg, read_bounds};
use anyhow::{Context, anyhow};
use mrr_catalog::Catalog;
use mrr_screening::PairReason;
use mrr_urdf::ros2::{Bus, Drive, Package, PackageHardware};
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
    /// Directory to write the package into (created; files in it are
    /// replaced).
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// What the ros2_control system drives.
    #[arg(long, value_enum, default_value_t = HardwareArg::Mock)]
    pub hardware: HardwareArg,
    /// Bounds file from `mrr bounds` (needed for --hardware canopen): the
    /// loop rate (SYNC period), the heartbeat timeout, the trajectory
    /// controller's PID gains and the joints' acceleration limits.
    #[arg(long, value_name = "FILE")]
    pub bounds: Option<PathBuf>,
    /// Joint-space samples for the SRDF's never-colliding pairs.
    #[arg(long, default_value_t = 10_000)]
    pub samples: usize,
    /// Seed of those samples.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// SocketCAN interface of the bus.
    #[arg(long, default_value = "can0")]
    pub can_interface: String,
    /// Node ids of the joints' drives, in chain order (default 1..n).
    #[arg(long, value_delimiter = ',', value_name = "ID,...")]
    pub nodes: Option<Vec<u8>>,
    /// The CANopen master's node id.
    #[arg(long, default_value_t = 127)]
    pub master_node: u8,
    /// package.xml's maintainer: `"Name <e-mail>"`.
    #[arg(long, default_value = "mrr user <user@example.com>")]
    pub maintainer: String,
}

/// Samples above which the collision search is refused (10^7 samples of a
/// 6-joint arm take minutes).
const MAX_SAMPLES: usize = 10_000_000;

fn maintainer(s: &str) -> Result<(String, String), String> {
    let bad = || format!("--maintainer `{s}`: expected \"Name <e-mail>\"");
    let (name, rest) = s.split_once('<').ok_or_else(bad)?;
    let mail = rest.strip_suffix('>').ok_or_else(bad)?.trim();
    let name = name.trim();
    if name.is_empty() || !mail.contains('@') {
        return Err(bad());
    }
    Ok((name.to_owned(), mail.to_owned()))
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    crate::output::only_native(g.format, "ros2", "a package directory")?;
    let (asm, model) = a.assembly.model(cat)?;
    let mut problems = Vec::new();
    if a.samples == 0 || a.samples > MAX_SAMPLES {
        problems.push(format!(
            "--samples {}: must be 1 to {MAX_SAMPLES}",
            a.samples
        ));
    }
    let maint = maintainer(&a.maintainer);
    if let Err(e) = &maint {
        problems.push(e.clone());
    }
    let n = model.dof();
    let nodes: Vec<u8> = a
        .nodes
        .clone()
        .unwrap_or_else(|| (1..=n).map(|i| i as u8).collect());
    if let Some(ids) = &a.nodes
        && ids.len() != n
    {
        problems.push(format!(
            "--nodes: {} ids given, the assembly has {n} joints",
            ids.len()
        ));
    }
    if a.hardware == HardwareArg::Canopen && a.bounds.is_none() {
        problems.push(
            "--hardware canopen needs --bounds FILE (from `mrr bounds`): the SYNC period, the heartbeat timeout and the trajectory controller's gains come from it".into(),
        );
    }
    // An unreadable bounds file is one more problem, reported with the rest.
    let file = match a.bounds.as_ref().map(|p| (p, read_bounds(p))) {
        Some((
            _,
            Err(
                Failure::Input(e)
                | Failure::Internal(e)
                | Failure::Reaction(e)
                | Failure::NotStarted(e)
                | Failure::NotFound(e),
            ),
        )) => {
            problems.push(e.to_string());
            None
        }
        Some((p, Ok(f))) => {
            let mut bad = f.problems();
            if f.assembly != asm.id {
                bad.push(format!("it is for `{}`, not `{}`", f.assembly, asm.id));
            }
            if f.joints.len() != n || f.controller.pid.len() != n {
                bad.push(format!("{} joints, the assembly has {n}", f.joints.len()));
            }
            if !bad.is_empty() {
                problems.push(format!("--bounds `{}`: {}", p.display(), bad.join("; ")));
            }
            Some(f)
        }
        None => None,
    };
    if !problems.is_empty() {
        return Err(anyhow!(problems.join("\n")).into());
    }
    let hardware = match (&a.hardware, &file) {
        (HardwareArg::Canopen, Some(f)) => {
            let cpr = mrr_nodes::MOTOR_COUNTS_PER_REV;
            let mut drives = Vec::with_capacity(n);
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
            PackageHardware::Canopen(Bus {
                can_interface: a.can_interface.clone(),
                master_node: a.master_node,
                rate_hz: f.controller.rate_hz,
                heartbeat_ms: mrr_nodes::HEARTBEAT_MS,
                heartbeat_timeout_s: f.controller.supervision.heartbeat_timeout_s,
                drives,
                eds,
            })
        }
        _ => PackageHardware::Mock,
    };
    let m = mrr_screening::collision_matrix(&model, a.samples, a.seed, SRDF_PADDING_M);
    let disabled: Vec<DisabledPair> = m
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
    let note = format!(
        "Disabled collision pairs by mrr: of {} pairs of links with geometry, {} adjacent, {} in collision at home, {} in collision at none of {} samples (seed {}, shapes padded {} mm); the other {} stay checked.",
        m.total,
        count(PairReason::Adjacent),
        count(PairReason::Default),
        count(PairReason::Never),
        m.samples,
        m.seed,
        m.padding * 1000.0,
        m.total - m.pairs.len()
    );
    // A named assembly keeps its name (`puma`), as `mrr urdf` does.
    let id = asm.name.clone().unwrap_or_else(|| asm.id.clone());
    let pkg = Package {
        model: &model,
        id: &id,
        hardware,
        disabled: &disabled,
        collision_note: note.clone(),
        acceleration: file.as_ref().map(|f| vec![f.motion.acceleration; n]),
        maintainer: maint.map_err(|e| anyhow!(e))?,
        version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    let files = pkg.files().map_err(|e| anyhow!("{e}"))?;
    for f in &files {
        let path = a.output.join(&f.path);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create `{}`", dir.display()))?;
        }
        std::fs::write(&path, &f.text)
            .with_context(|| format!("cannot write `{}`", path.display()))?;
    }
    println!(
        "wrote ROS 2 package `{}` ({} files) to {}\n{note}",
        pkg.name(),
        files.len(),
        a.output.display()
    );
    Ok(())
}
