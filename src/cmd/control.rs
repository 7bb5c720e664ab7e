//! `mrr control run`: the CANopen controller node on a bus.

use crate::Failure;
use crate::cli::Global;
use crate::input::{BUS_HELP, BusSpec, LawArg, OnBus, on_bus, positive, read_bounds};
use crate::output::{Table, emit};
use anyhow::Context;
use clap::Subcommand;
use mrr_control::{DeltaF, SineSpec};
use mrr_nodes::ControllerConfig;
use mrr_nodes::realtime::ControlReport;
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
    /// Boot the drives on a bus (SDO, NMT, CiA 402 enable), then SYNC at
    /// the rate and run one PID per joint from a bounds file (`mrr bounds`),
    /// with the watchdog. Prints what it measured when done.
    Run(RunArgs),
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[arg(long, value_name = "ADDR", help = BUS_HELP)]
    pub bus: BusSpec,
    /// Bounds file (YAML or JSON) from `mrr bounds`.
    #[arg(long, value_name = "FILE")]
    pub bounds: PathBuf,
    /// SYNC (control) rate, Hz.
    #[arg(long, default_value_t = 500.0)]
    pub rate: f64,
    /// Seconds to run.
    #[arg(long, default_value_t = 10.0)]
    pub duration: f64,
    /// Bit rate of the bus, bit/s: a rate whose frames it cannot carry is refused.
    #[arg(long, default_value_t = 1e6)]
    pub bitrate: f64,
    /// Desired motion of every joint about its start: sine:AMPLITUDE_DEG,PERIOD_S
    /// (default: the bounds file's; never faster than it).
    #[arg(long)]
    pub trajectory: Option<SineSpec>,
    /// Cycles without feedback before a quick stop. Default: 50 ms of
    /// cycles (25 at 500 Hz, at least 3): a quiet 2-core machine here stalls
    /// a process for up to about 15 ms (docs/benchmarks.md).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub watchdog: Option<u32>,
    /// Heartbeat consumer timeout, s (the drives beat every 0.1 s).
    #[arg(long, default_value_t = mrr_nodes::HEARTBEAT_TIMEOUT_S)]
    pub heartbeat_timeout: f64,
    /// After a reaction, try a fault reset this many seconds later.
    #[arg(long, value_name = "SECONDS")]
    pub fault_reset: Option<f64>,
    /// How long to wait for each SDO answer at boot before asking again, s.
    #[arg(long, default_value_t = 0.05)]
    pub sdo_timeout: f64,
    /// Joint law: PID, or the robust law on the file's bounds (the drives
    /// must offer a link encoder in 0x60E4:1).
    #[arg(long, value_enum, default_value_t = LawArg::Pid)]
    pub law: LawArg,
    /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
    /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
    /// sign of the link velocity error, the reading that makes 4.20 hold).
    #[arg(long, default_value = "printed")]
    pub delta_f: DeltaF,
    #[command(flatten)]
    pub rt: crate::input::RtArgs,
}

pub fn run(g: &Global, a: &Args) -> Result<(), Failure> {
    let Action::Run(a) = &a.action;
    let file = read_bounds(&a.bounds)?;
    positive(&[
        ("--duration", a.duration),
        ("--bitrate", a.bitrate),
        ("--heartbeat-timeout", a.heartbeat_timeout),
        ("--sdo-timeout", a.sdo_timeout),
    ])?;
    let (cfg, sine) = ControllerConfig::from_file(
        &file,
        (a.rate, a.bitrate),
        a.trajectory,
        a.law.choice(a.delta_f),
    )
    .with_context(|| format!("`{}` at --rate {}", a.bounds.display(), a.rate))?;
    let cfg = ControllerConfig {
        watchdog_cycles: a.watchdog.unwrap_or(cfg.watchdog_cycles),
        heartbeat_timeout: a.heartbeat_timeout,
        fault_reset: a.fault_reset,
        sdo_timeout: a.sdo_timeout,
        ..cfg
    };
    let run = Control {
        cfg: &cfg,
        traj: vec![sine.sinusoid(0.0); file.joints.len()],
        duration: a.duration,
    };
    a.rt.apply();
    let r = on_bus(&a.bus, run)?;
    emit(g.format, &r)?;
    crate::output::outcome(r.reaction.as_ref(), r.cycles)
}

struct Control<'a> {
    cfg: &'a ControllerConfig,
    traj: Vec<mrr_control::Sinusoid>,
    duration: f64,
}

impl OnBus for Control<'_> {
    type Out = ControlReport;
    fn run<B: mrr_canopen::transport::CanBus>(
        self,
        bus: &mut B,
    ) -> Result<ControlReport, mrr_nodes::Error> {
        let stop = AtomicBool::new(false);
        mrr_nodes::realtime::control(bus, self.cfg, &self.traj, self.duration, &stop)
    }
}

impl Table for ControlReport {
    fn table(&self) -> String {
        let j = &self.cycle_time_us;
        let mut s = format!(
            "{} Hz for {:.3} s: boot {}, {} cycles, {} deadline misses, {} bad frames\n",
            self.rate_hz,
            self.seconds,
            self.boot_s
                .map_or_else(|| "never finished".into(), |b| format!("{b:.4} s")),
            self.cycles,
            self.deadline_misses,
            self.bad_frames
        );
        let _ = writeln!(
            s,
            "cycle time: mean {:.1} us, std {:.1} us, min {:.1} us, max {:.1} us, 99 % within {:.1} us of {:.0} us",
            j.mean, j.std, j.min, j.max, j.p99_abs_dev, j.period
        );
        match self.reaction {
            Some(r) => {
                let _ = writeln!(
                    s,
                    "reaction: {:?} from node {} at {:.4} s",
                    r.kind, r.node, r.at
                );
            }
            None => s.push_str("reaction: none\n"),
        }
        for c in &self.joints {
            let _ = writeln!(
                s,
                "node {}: rated {:.3} N m, {} counts/rev, MSE {} deg^2, max |error| {} deg",
                c.node,
                c.rated_torque_nm,
                c.counts_per_rev,
                c.mse_deg2
                    .map_or_else(|| "none".into(), |v| format!("{v:.4}")),
                c.max_error_deg
                    .map_or_else(|| "none".into(), |v| format!("{v:.3}"))
            );
        }
        s
    }
}
