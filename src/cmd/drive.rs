//! `mrr drive emulate|eds`: the emulated CiA 402 drives.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{BUS_HELP, BusSpec, OnBus, on_bus};
use crate::output::{Table, emit, to_file_or_stdout};
use anyhow::anyhow;
use clap::Subcommand;
use mrr_catalog::Catalog;
use mrr_nodes::realtime::{EmulateConfig, EmulateReport};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, Subcommand)]
pub enum Action {
    /// Emulate one CiA 402 drive per joint of an assembly, around its
    /// flexible-joint plant in real time, on a bus. Prints what it saw when done.
    Emulate(EmulateArgs),
    /// Write the drive's object dictionary as an EDS file (CiA 306).
    Eds {
        /// Node id, 1 to 127.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=127))]
        node: u8,
        #[arg(long, default_value = "small", help = joint_help())]
        joint: String,
        /// Output file; standard output without it.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

/// The help of `--joint`, naming the object it fills.
fn joint_help() -> String {
    let o = mrr_canopen::od::entries::MOTOR_RATED_TORQUE;
    format!(
        "Catalog joint module whose motor rated torque fills 0x{:04X}",
        o.index
    )
}

#[derive(Debug, clap::Args)]
pub struct EmulateArgs {
    #[arg(long, value_name = "ADDR", help = BUS_HELP)]
    pub bus: BusSpec,
    /// Assembly.
    #[arg(long, short = 'a', value_name = "ID")]
    pub assembly: String,
    /// Node ids of the joints' drives, in chain order (default 1..n).
    #[arg(long, value_delimiter = ',', value_name = "ID,...")]
    pub nodes: Option<Vec<u8>>,
    /// Stop after this many seconds (default: run until killed).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed of the plant's sensor noise.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// SYNCs without a fresh command before a drive quick-stops itself
    /// (50: 100 ms at 500 Hz, 50 ms at 1 kHz, over the stalls of up to
    /// about 15 ms measured here; docs/benchmarks.md).
    #[arg(long, default_value_t = mrr_nodes::DRIVE_WATCHDOG_CYCLES, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub watchdog: u32,
    /// Boot the drives without node ids (0xFF): they answer CiA 305 LSS
    /// only until a master (`mrr discover`, say) configures them.
    #[arg(long, conflicts_with = "nodes")]
    pub unconfigured: bool,
    /// Serial numbers of the joints' drives, in chain order (default 1..n).
    #[arg(long, value_delimiter = ',', value_name = "SERIAL,...")]
    pub serials: Option<Vec<u32>>,
    /// End once every drive has been sent an NMT reset node, as `mrr
    /// control run` does when it finishes: the emulation lasts one
    /// controller's run. (It always ends when the bus closes.)
    #[arg(long)]
    pub exit_on_reset: bool,
    #[command(flatten)]
    pub rt: crate::input::RtArgs,
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    match &a.action {
        Action::Emulate(e) => emulate(g, cat, e),
        Action::Eds {
            node,
            joint,
            output,
        } => {
            crate::output::only_native(g.format, "drive eds", "an EDS file (CiA 306)")?;
            eds(cat, *node, joint, output.as_deref())
        }
    }
}

struct Emulate<'a> {
    cat: &'a Catalog,
    cfg: &'a EmulateConfig,
}

impl OnBus for Emulate<'_> {
    type Out = EmulateReport;
    fn run<B: mrr_canopen::transport::CanBus>(
        self,
        bus: &mut B,
    ) -> Result<EmulateReport, mrr_nodes::Error> {
        mrr_nodes::realtime::emulate(self.cat, bus, self.cfg, &AtomicBool::new(false))
    }
}

fn emulate(g: &Global, cat: &Catalog, a: &EmulateArgs) -> Result<(), Failure> {
    if a.duration.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        return Err(anyhow!("--duration must be a positive number of seconds").into());
    }
    let cfg = EmulateConfig {
        assembly: a.assembly.clone(),
        nodes: a.nodes.clone(),
        duration: a.duration,
        seed: a.seed,
        watchdog_cycles: a.watchdog,
        unconfigured: a.unconfigured,
        serials: a.serials.clone(),
        exit_on_reset: a.exit_on_reset,
    };
    cfg.check(cat)?;
    a.rt.apply();
    // The checked assembly resolves; its joints number the default ids.
    let dof = mrr_assembly::resolve(cat, &a.assembly)
        .ok()
        .and_then(|asm| mrr_kinematics::Model::new(&asm).ok())
        .map_or(0, |m| m.dof());
    let nodes: Vec<u8> = cfg
        .nodes
        .clone()
        .unwrap_or_else(|| (1..=dof).filter_map(|i| u8::try_from(i).ok()).collect());
    let ready = || {
        // The line a script or a controller waits for, on standard error
        // so that standard output stays the report.
        let ids = nodes
            .iter()
            .map(u8::to_string)
            .collect::<Vec<_>>()
            .join(",");
        eprintln!(
            "ready: drives {ids} of `{}` on the bus {}",
            cfg.assembly,
            bus_name(&a.bus)
        );
    };
    let r = on_bus(&a.bus, ready, Emulate { cat, cfg: &cfg })?;
    emit(g.format, &r)
}

/// The bus as the user gave it.
fn bus_name(b: &BusSpec) -> String {
    match b {
        BusSpec::Socketcand(addr) => addr.to_string(),
        #[cfg(all(feature = "socketcan", target_os = "linux"))]
        BusSpec::SocketCan(i) => format!("socketcan:{i}"),
    }
}

fn eds(
    cat: &Catalog,
    node: u8,
    joint: &str,
    output: Option<&std::path::Path>,
) -> Result<(), Failure> {
    let m = cat
        .module(joint)
        .ok_or_else(|| anyhow!("--joint: no module `{joint}` in the catalog"))?;
    let spec = m
        .joint
        .as_ref()
        .ok_or_else(|| anyhow!("--joint: `{joint}` is not a joint module"))?;
    let eds = mrr_nodes::drive_eds(node, joint, spec);
    to_file_or_stdout(output, &eds)
}

impl Table for EmulateReport {
    fn table(&self) -> String {
        let mut s = format!(
            "{}: drives {:?} for {:.3} s, {} plant steps (largest lag {:.3} ms)\n",
            self.assembly, self.nodes, self.seconds, self.plant_steps, self.max_lag_ms
        );
        let _ = writeln!(
            s,
            "frames in/out {}/{}, bad {}, stale commands refused {}",
            self.frames.0, self.frames.1, self.bad_frames, self.stale_refused
        );
        let _ = writeln!(s, "final states: {}", self.final_states.join(", "));
        let why = match self.ended {
            mrr_nodes::realtime::Ended::Duration => "its --duration passed",
            mrr_nodes::realtime::Ended::Stopped => "it was stopped",
            mrr_nodes::realtime::Ended::BusClosed => "the bus closed",
            mrr_nodes::realtime::Ended::NmtReset => "every drive was reset by NMT",
        };
        let _ = writeln!(s, "ended: {why}");
        s
    }
}
