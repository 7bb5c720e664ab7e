//! `mrr demo`: the closed loop over the simulated CAN bus.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::LawArg;
use crate::output::{Table, emit};
use anyhow::{Context as _, anyhow};
use mrr_catalog::Catalog;
use mrr_control::DeltaF;
use mrr_nodes::{DemoConfig, DemoFault, DemoResult};
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Assembly.
    #[arg(long, short = 'a', default_value = "puma", value_name = "ID")]
    pub assembly: String,
    /// Run the controller a bounds file configures (`mrr bounds`): its
    /// assembly, rate, trajectory, law, gains and supervision.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["assembly", "rate", "law", "delta_f", "watchdog", "fault_reset"])]
    pub bounds: Option<std::path::PathBuf>,
    /// SYNC (control) rate, Hz.
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// Simulated time, s.
    #[arg(long, default_value_t = 2.0)]
    pub duration: f64,
    /// Bus bit rate, bit/s.
    #[arg(long, default_value_t = 1e6)]
    pub bitrate: f64,
    /// Seed of sensor noise and bus faults.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// Cycles without feedback (controller) or command (drive) before a
    /// quick stop. Raise it on a lossy bus.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub watchdog: u32,
    /// After a reaction, try a fault reset and enable again this many
    /// seconds later, once every drive answers. Default: stay stopped.
    #[arg(long, value_name = "SECONDS")]
    pub fault_reset: Option<f64>,
    /// Faults, repeatable: `drop:COB[:P]`, `delay:COB:S`, `corrupt:COB|all:P`,
    /// `silent:NODE@T`, `bus-off:NODE@T[..U]`, `lost:NODE@T`, `drive-fault:NODE@T`,
    /// `inject:COB:HEX@T` (a foreign frame, e.g. a wrong-length PDO),
    /// `push:NODE@T..U:NM` (an external torque on a joint's link, N m).
    #[arg(long, value_name = "SPEC")]
    pub fault: Vec<DemoFault>,
    #[command(flatten)]
    pub limits: crate::input::ErrorLimits,
    /// Joint law: the PID baseline, or the robust law of eqs. 4.21 and
    /// 4.43 on bounds of the assembly (the drives then also report
    /// their link encoder).
    #[arg(long, value_enum, default_value_t = LawArg::Pid)]
    pub law: LawArg,
    /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
    /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
    /// sign of the link velocity error, the reading that makes 4.20 hold).
    #[arg(long, default_value = "printed")]
    pub delta_f: DeltaF,
}

impl Table for DemoResult {
    fn table(&self) -> String {
        let mut s = format!(
            "{} cycles at {} Hz after a {:.1} ms boot; {} deadline misses; bus load {:.1} %; latency mean {:.0} us, max {:.0} us\n",
            self.cycles,
            self.rate_hz,
            self.boot_s * 1e3,
            self.deadline_misses,
            100.0 * self.bus_load,
            self.latency_us.mean,
            self.latency_us.max
        );
        for j in &self.joints {
            let _ = writeln!(
                s,
                "  {:<4} mse {:>9} deg^2, peak torque {:>5.1} % of the limit{}",
                j.joint,
                mrr_report::experiment::cell(j.mse_deg2, 4).replace("diverged", "none"),
                100.0 * j.peak_torque_ratio,
                j.tube_ratio
                    .map_or_else(String::new, |r| format!(", tube ratio {r:.2}"))
            );
        }
        let _ = writeln!(
            s,
            "frames delivered {}, lost {}, corrupted {}; bad frames ignored {}",
            self.frames.0, self.frames.1, self.frames.2, self.bad_frames
        );
        if self.reactions.is_empty() {
            s.push_str("reaction: none\n");
        }
        for (k, r) in self.reactions.iter().enumerate() {
            let _ = writeln!(
                s,
                "reaction: quick stop of every drive at {:.4} s, {:?} of node {}",
                r.at, r.kind, r.node
            );
            if let Some(t) = self.recovered_at.get(k) {
                let _ = writeln!(s, "fault reset at {t:.4} s: enabling again");
            }
        }
        let _ = writeln!(
            s,
            "drive states at the end: {}",
            self.final_states.join(", ")
        );
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    if a.fault_reset.is_some_and(|d| !(d.is_finite() && d >= 0.0)) {
        return Err(anyhow!("--fault-reset must be a time >= 0 in seconds").into());
    }
    crate::input::positive(&a.limits.given())?;
    let mut cfg = match &a.bounds {
        Some(path) => {
            let file = crate::input::read_bounds(path)?;
            DemoConfig {
                duration: a.duration,
                bitrate: a.bitrate,
                seed: a.seed,
                faults: a.fault.clone(),
                ..DemoConfig::from_file(&file).with_context(|| format!("`{}`", path.display()))?
            }
        }
        None => {
            let cfg = DemoConfig {
                rate_hz: a.rate,
                duration: a.duration,
                bitrate: a.bitrate,
                seed: a.seed,
                faults: a.fault.clone(),
                watchdog_cycles: a.watchdog,
                fault_reset: a.fault_reset,
                delta_f: a.delta_f,
                ..DemoConfig::new(&a.assembly)
            };
            match a.law {
                LawArg::Pid => cfg,
                LawArg::Robust => DemoConfig {
                    robust: Some(mrr_nodes::robust_for(cat, &cfg)?),
                    ..cfg
                },
            }
        }
    };
    a.limits.apply_demo(&mut cfg);
    let r = mrr_nodes::demo(cat, &cfg)?;
    emit(g.format, &r)?;
    crate::output::outcome(r.reactions.first(), r.cycles)
}
