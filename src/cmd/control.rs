//! `mrr control run`: the CANopen controller node on a bus.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{BUS_HELP, BusSpec, OnBus, on_bus, positive, read_bounds};
use crate::output::{Table, emit};
use anyhow::Context;
use clap::Subcommand;
use mrr_catalog::Catalog;
use mrr_control::SineSpec;
use mrr_nodes::ControllerConfig;
use mrr_nodes::discover::{DiscoverConfig, Discovery};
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
    /// the rate and run the controller a bounds file configures (`mrr
    /// bounds`: its law, gains and supervision) on every joint. Prints what
    /// it measured when done.
    Run(RunArgs),
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[arg(long, value_name = "ADDR", help = BUS_HELP)]
    pub bus: BusSpec,
    /// Bounds file (YAML or JSON) from `mrr bounds`: the whole controller
    /// (law, gains, rate, supervision). The options below override it.
    /// Needed unless --discover.
    #[arg(long, value_name = "FILE", required_unless_present = "discover")]
    pub bounds: Option<PathBuf>,
    /// First find the drives on the bus (CiA 305 LSS, as `mrr discover`:
    /// drives started unconfigured), number them 1..n in chain order and
    /// name the assembly they form; then control it. With --bounds, the
    /// file must be for that assembly (otherwise exit 2: a wrong file would
    /// drive this robot with another's bounds); without, the bounds are
    /// `mrr bounds`' defaults for it, at --rate and for --trajectory.
    #[arg(long)]
    pub discover: bool,
    /// SYNC (control) rate, Hz (default: the file's `controller.rate_hz`;
    /// its parameters are for that rate).
    #[arg(long)]
    pub rate: Option<f64>,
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
    /// Seconds without feedback before a quick stop (default: the file's
    /// `supervision.watchdog_s`, 50 ms as `mrr bounds` writes it: a quiet
    /// 2-core machine here stalls a process for up to about 15 ms,
    /// docs/benchmarks.md).
    #[arg(long, value_name = "SECONDS")]
    pub watchdog: Option<f64>,
    /// Heartbeat consumer timeout, s (default: the file's; the drives beat
    /// every 0.1 s).
    #[arg(long, value_name = "SECONDS")]
    pub heartbeat_timeout: Option<f64>,
    /// After a reaction, try a fault reset this many seconds later
    /// (default: the file's, none as `mrr bounds` writes it).
    #[arg(long, value_name = "SECONDS")]
    pub fault_reset: Option<f64>,
    /// How long to wait for each SDO answer at boot before asking again, s
    /// (default: the file's).
    #[arg(long, value_name = "SECONDS")]
    pub sdo_timeout: Option<f64>,
    /// The share of control cycles that may miss their deadline or be
    /// skipped, percent, 0 to 100: a run over it exits 3 and says to use
    /// `--rt` (default 1 %: `--rt` on a loaded 2-core machine misses
    /// 0.40 %, docs/benchmarks.md).
    #[arg(long, value_name = "PERCENT", default_value_t = MISS_BUDGET_PCT, value_parser = crate::args::real(0.0, 100.0, false))]
    pub miss_budget: f64,
    #[command(flatten)]
    pub limits: crate::input::ErrorLimits,
    #[command(flatten)]
    pub rt: crate::input::RtArgs,
}

/// The default `--miss-budget`, percent of the control cycles.
pub const MISS_BUDGET_PCT: f64 = 1.0;

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let Action::Run(a) = &a.action;
    check_overrides(a)?;
    let file = a.bounds.as_deref().map(read_bounds).transpose()?;
    if !a.discover {
        let mut file = file.expect("clap requires --bounds without --discover");
        let (cfg, sine) = configure(&mut file, a)?;
        let run = Control {
            cfg: &cfg,
            traj: vec![sine.sinusoid(0.0); file.joints.len()],
            duration: a.duration,
        };
        a.rt.apply();
        let r = on_bus(&a.bus, || {}, run)?;
        emit(g.format, &r)?;
        return finish(&r, a);
    }
    a.rt.apply();
    let r = on_bus(&a.bus, || {}, DiscoverAndControl { cat, file, a })??;
    emit(g.format, &r)?;
    finish(&r.report, a)
}

/// The run's exit: a reaction or no cycle at all, or a miss budget passed.
fn finish(r: &ControlReport, a: &RunArgs) -> Result<(), Failure> {
    crate::output::outcome(r.reaction.as_ref(), r.cycles)?;
    over_budget(
        (r.cycles, r.deadline_misses, r.skipped_cycles),
        a.miss_budget,
        a.rt.rt,
    )
}

/// Every override given is positive (refused before the bus is touched).
fn check_overrides(a: &RunArgs) -> Result<(), Failure> {
    let given: Vec<(&str, f64)> = [
        ("--rate", a.rate),
        ("--watchdog", a.watchdog),
        ("--heartbeat-timeout", a.heartbeat_timeout),
        ("--fault-reset", a.fault_reset),
        ("--sdo-timeout", a.sdo_timeout),
    ]
    .into_iter()
    .filter_map(|(name, v)| v.map(|v| (name, v)))
    .chain(a.limits.given())
    .chain([("--duration", a.duration), ("--bitrate", a.bitrate)])
    .collect();
    positive(&given)
}

/// The controller `file` configures with the command line's overrides,
/// each a visible flag; the library then sees one typed configuration and
/// checks it whole.
fn configure(
    file: &mut mrr_control::BoundsFile,
    a: &RunArgs,
) -> Result<(ControllerConfig, SineSpec), Failure> {
    let c = &mut file.controller;
    let s = &mut c.supervision;
    c.rate_hz = a.rate.unwrap_or(c.rate_hz);
    s.watchdog_s = a.watchdog.unwrap_or(s.watchdog_s);
    s.heartbeat_timeout_s = a.heartbeat_timeout.unwrap_or(s.heartbeat_timeout_s);
    s.fault_reset_s = a.fault_reset.or(s.fault_reset_s);
    s.sdo_timeout_s = a.sdo_timeout.unwrap_or(s.sdo_timeout_s);
    a.limits.apply(s);
    let rate = c.rate_hz;
    let source = a.bounds.as_ref().map_or_else(
        || format!("the bounds of {}", file.assembly),
        |p| format!("`{}`", p.display()),
    );
    Ok(ControllerConfig::from_file(file, a.bitrate, a.trajectory)
        .with_context(|| format!("{source} at {rate} Hz"))?)
}

/// `--discover`: find and name the drives, then control them on the same
/// bus, with the bounds file given (if it is for what was found) or with
/// `mrr bounds`' defaults for it.
struct DiscoverAndControl<'a> {
    cat: &'a Catalog,
    file: Option<mrr_control::BoundsFile>,
    a: &'a RunArgs,
}

/// What `control run --discover` prints: the drives found, then the run.
#[derive(Debug, serde::Serialize)]
struct DiscoveredRun {
    discovered: Discovery,
    #[serde(flatten)]
    report: ControlReport,
}

impl Table for DiscoveredRun {
    fn table(&self) -> String {
        format!("{}{}", self.discovered.table(), self.report.table())
    }
}

impl OnBus for DiscoverAndControl<'_> {
    type Out = Result<DiscoveredRun, Failure>;
    fn run<B: mrr_canopen::transport::CanBus>(
        self,
        bus: &mut B,
    ) -> Result<Self::Out, mrr_nodes::Error> {
        let cfg = DiscoverConfig {
            base_id: 1,
            timeout: std::time::Duration::from_secs_f64(super::discover::TIMEOUT_S),
        };
        let found = match mrr_nodes::discover::discover(bus, self.cat, &cfg) {
            Ok(d) => d,
            Err(e) => return Ok(Err(super::discover::classify(e))),
        };
        let (cfg, sine, n) = match prepare(self.cat, self.file, &found.assembly, self.a) {
            Ok(p) => p,
            Err(e) => return Ok(Err(e)),
        };
        let run = Control {
            cfg: &cfg,
            traj: vec![sine.sinusoid(0.0); n],
            duration: self.a.duration,
        };
        Ok(Ok(DiscoveredRun {
            discovered: found,
            report: run.run(bus)?,
        }))
    }
}

/// The controller for the robot `found`: `file` if it is for that robot,
/// else `mrr bounds`' defaults for it; with its joint count.
fn prepare(
    cat: &Catalog,
    file: Option<mrr_control::BoundsFile>,
    found: &str,
    a: &RunArgs,
) -> Result<(ControllerConfig, SineSpec, usize), Failure> {
    let mut file = match file {
        Some(f) => {
            same_robot(cat, &f.assembly, found)?;
            f
        }
        None => discovered_bounds(cat, found, a)?,
    };
    let (cfg, sine) = configure(&mut file, a)?;
    Ok((cfg, sine, file.joints.len()))
}

/// A bounds file for assembly `named` may drive the robot `found` only if
/// they are one robot: the same URDF (kinematics, inertia, geometry).
fn same_robot(cat: &Catalog, named: &str, found: &str) -> Result<(), Failure> {
    let urdf = |id: &str| -> Result<String, Failure> {
        let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(cat, id)?)?;
        mrr_urdf::to_string(&model, "robot").map_err(Failure::internal)
    };
    if urdf(named)? == urdf(found)? {
        return Ok(());
    }
    Err(Failure::Input(anyhow::anyhow!(
        "--bounds is for `{named}`, but the drives on the bus form `{found}`: compute its bounds (mrr bounds --assembly {found}) or leave --bounds out"
    )))
}

/// `mrr bounds`' defaults for the assembly found, at `--rate` and for
/// `--trajectory` where given.
fn discovered_bounds(
    cat: &Catalog,
    id: &str,
    a: &RunArgs,
) -> Result<mrr_control::BoundsFile, Failure> {
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(cat, id)?)?;
    let d = mrr_nodes::BoundsRequest::default();
    let request = mrr_nodes::BoundsRequest {
        rate_hz: a.rate.unwrap_or(d.rate_hz),
        trajectory: a.trajectory.unwrap_or(d.trajectory),
        ..d
    };
    Ok(mrr_nodes::bounds_file(id, &model, cat, &request)?)
}

/// A run whose missed and skipped cycles passed `--miss-budget` did not
/// control at the rate asked: exit 3, with the remedy.
fn over_budget(
    (cycles, misses, skipped): (u64, u64, u64),
    budget_pct: f64,
    rt: bool,
) -> Result<(), Failure> {
    let late = misses + skipped;
    let total = cycles + skipped;
    let pct = if total == 0 {
        0.0
    } else {
        100.0 * late as f64 / total as f64
    };
    if pct <= budget_pct {
        return Ok(());
    }
    let remedy = if rt {
        "a quieter machine, --cpu N, or a lower --rate"
    } else {
        "--rt (and --cpu N), or a lower --rate"
    };
    Err(Failure::Reaction(anyhow::anyhow!(
        "{late} of {total} cycles ({pct:.2} %) missed their deadline or were skipped, over the --miss-budget of {budget_pct} %: use {remedy}",
    )))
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
            "{} Hz for {:.3} s: boot {}, {} cycles, {} deadline misses, {} skipped, {} bad frames\n",
            self.rate_hz,
            self.seconds,
            self.boot_s
                .map_or_else(|| "never finished".into(), |b| format!("{b:.4} s")),
            self.cycles,
            self.deadline_misses,
            self.skipped_cycles,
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
            if self.boot_s.is_none() && c.counts_per_rev == 0.0 {
                // Nothing was read from this drive: no figure to show.
                let _ = writeln!(s, "node {}: never answered", c.node);
                continue;
            }
            let _ = writeln!(
                s,
                "node {}: rated {:.3} N m, {} counts/rev, MSE {} deg^2, max |error| {} deg{}",
                c.node,
                c.rated_torque_nm,
                c.counts_per_rev,
                c.mse_deg2
                    .map_or_else(|| "none".into(), |v| format!("{v:.4}")),
                c.max_error_deg
                    .map_or_else(|| "none".into(), |v| format!("{v:.3}")),
                c.tube_ratio
                    .map_or_else(String::new, |r| format!(", tube ratio {r:.2}"))
            );
            if let Some(q) = c.start_rad {
                let _ = writeln!(s, "  started at {:.3} deg", q.to_degrees());
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_past_its_miss_budget_ends_3_and_names_the_remedy() {
        // 8646 cycles, 2102 misses and 1320 skipped: 32 % of 9966 slots.
        let f = over_budget((8646, 2102, 1320), MISS_BUDGET_PCT, false).unwrap_err();
        let (code, e) = f.into_parts();
        assert_eq!(code, 3);
        let text = e.to_string();
        assert!(
            text.contains("3422 of 9966 cycles (34.34 %)") && text.contains("--rt"),
            "{text}"
        );
        // 1 % of the slots is within the default budget; none at all too.
        assert!(over_budget((990, 0, 10), MISS_BUDGET_PCT, false).is_ok());
        assert!(over_budget((0, 0, 0), MISS_BUDGET_PCT, false).is_ok());
        // Already with --rt, the advice is another.
        let (_, e) = over_budget((100, 50, 0), 1.0, true)
            .unwrap_err()
            .into_parts();
        assert!(!e.to_string().contains("use --rt"), "{e}");
    }
}
