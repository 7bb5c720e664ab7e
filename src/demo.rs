//! `mrr demo`: the closed loop over the simulated CAN bus.

use crate::Failure;
use crate::args::Global;
use crate::output::{Table, emit};
use anyhow::{Context, anyhow};
use mrr_canopen::bus::Fault;
use mrr_catalog::Catalog;
use mrr_rig::{DemoConfig, DemoFault, DemoResult};
use std::fmt::Write as _;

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
                "  {:<4} mse {:>9.4} deg^2, peak torque {:>5.1} % of the limit",
                j.joint,
                j.mse_deg2,
                100.0 * j.peak_torque_ratio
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

fn cob(s: &str) -> Result<Option<u32>, Failure> {
    if s == "all" {
        return Ok(None);
    }
    let v = s.strip_prefix("0x").map_or_else(
        || s.parse::<u32>().ok(),
        |h| u32::from_str_radix(h, 16).ok(),
    );
    v.filter(|v| *v <= 0x7FF)
        .map(Some)
        .ok_or_else(|| anyhow!("`{s}` is not an 11-bit COB-ID (0x182, 386 or all)").into())
}

fn node_at(s: &str) -> Result<(u8, f64), Failure> {
    let (n, t) = s
        .split_once('@')
        .ok_or_else(|| anyhow!("`{s}` is not NODE@SECONDS"))?;
    let node: u8 = n
        .parse()
        .with_context(|| format!("`{n}` is not a node id"))?;
    let at: f64 = t.parse().with_context(|| format!("`{t}` is not a time"))?;
    if node == 0 || node > 127 || !at.is_finite() || at < 0.0 {
        return Err(anyhow!("`{s}`: node must be 1..=127 and the time >= 0").into());
    }
    Ok((node, at))
}

fn prob(s: &str) -> Result<f64, Failure> {
    let p: f64 = s
        .parse()
        .with_context(|| format!("`{s}` is not a probability"))?;
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(anyhow!("probability {p} is not in [0, 1]").into())
    }
}

/// Parse one `--fault` spec.
pub fn parse_fault(spec: &str) -> Result<DemoFault, Failure> {
    let (kind, rest) = spec
        .split_once(':')
        .ok_or_else(|| anyhow!("--fault `{spec}`: expected KIND:ARGS"))?;
    let parts: Vec<&str> = rest.split(':').collect();
    let f = match (kind, parts.as_slice()) {
        ("drop", [c]) => DemoFault::Bus(Fault::Drop { cob_id: cob(c)?, p: 1.0 }),
        ("drop", [c, p]) => DemoFault::Bus(Fault::Drop { cob_id: cob(c)?, p: prob(p)? }),
        ("delay", [c, s]) => {
            let by: f64 = s.parse().with_context(|| format!("--fault `{spec}`: `{s}` is not a delay in seconds"))?;
            if !(by.is_finite() && by >= 0.0) {
                return Err(anyhow!("--fault `{spec}`: the delay must be >= 0").into());
            }
            DemoFault::Bus(Fault::Delay { cob_id: cob(c)?, by })
        }
        ("corrupt", [c, p]) => DemoFault::Bus(Fault::Corrupt { cob_id: cob(c)?, p: prob(p)? }),
        ("silent", [na]) => {
            let (node, at) = node_at(na)?;
            DemoFault::Bus(Fault::Silent { node: usize::from(node), at })
        }
        ("bus-off", [na]) => {
            // NODE@T, or NODE@T..U for a node that recovers at U.
            let (na, until) = match na.split_once("..") {
                Some((na, u)) => (na, u.parse::<f64>().with_context(|| format!("--fault `{spec}`: `{u}` is not a time"))?),
                None => (*na, f64::INFINITY),
            };
            let (node, at) = node_at(na)?;
            if until.is_nan() || until <= at {
                return Err(anyhow!("--fault `{spec}`: recovery must come after the bus-off").into());
            }
            DemoFault::Bus(Fault::BusOff { node: usize::from(node), at, until })
        }
        ("inject", [c, hex_at]) => {
            // inject:COB:HEX@T, e.g. inject:0x181:0102@0.5 (a 2-byte TPDO).
            let (hex, at) = hex_at
                .split_once('@')
                .ok_or_else(|| anyhow!("--fault `{spec}`: inject:COB:HEX@SECONDS"))?;
            let at: f64 = at.parse().with_context(|| format!("--fault `{spec}`: `{at}` is not a time"))?;
            if !(at.is_finite() && at >= 0.0) {
                return Err(anyhow!("--fault `{spec}`: the time must be >= 0").into());
            }
            let id = cob(c)?.ok_or_else(|| anyhow!("--fault `{spec}`: inject needs one COB-ID"))?;
            if hex.len() % 2 != 0 || hex.len() > 16 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(anyhow!("--fault `{spec}`: data is up to 8 bytes of two hex digits").into());
            }
            let data: Vec<u8> = (0..hex.len())
                .step_by(2)
                .map(|k| u8::from_str_radix(&hex[k..k + 2], 16).unwrap_or(0))
                .collect();
            let frame = mrr_canopen::CanFrame::standard(id as u16, &data)
                .ok_or_else(|| anyhow!("--fault `{spec}`: not an 11-bit frame"))?;
            DemoFault::Inject { frame, at }
        }
        ("lost", [na]) => {
            let (node, at) = node_at(na)?;
            DemoFault::NodeLost { node, at }
        }
        ("drive-fault", [na]) => {
            let (node, at) = node_at(na)?;
            DemoFault::DriveFault { node, at }
        }
        _ => return Err(anyhow!("--fault `{spec}`: unknown kind or arguments (drop:COB[:P], delay:COB:S, corrupt:COB|all:P, silent:NODE@T, bus-off:NODE@T[..U], lost:NODE@T, drive-fault:NODE@T, inject:COB:HEX@T)").into()),
    };
    Ok(f)
}

#[allow(
    clippy::too_many_arguments,
    reason = "one argument per command-line option"
)]
pub fn run(
    g: &Global,
    cat: &Catalog,
    assembly: &str,
    rate: f64,
    duration: f64,
    bitrate: f64,
    seed: u64,
    (watchdog, fault_reset): (u32, Option<f64>),
    faults: &[String],
    (law, delta_f): (crate::args::LawArg, mrr_control::DeltaF),
) -> Result<(), Failure> {
    if fault_reset.is_some_and(|d| !(d.is_finite() && d >= 0.0)) {
        return Err(anyhow!("--fault-reset must be a time >= 0 in seconds").into());
    }
    let faults = faults
        .iter()
        .map(|s| {
            parse_fault(s).map_err(|e| match e {
                // Every message names the spec it is about.
                Failure::Input(e) if !format!("{e:#}").contains(s.as_str()) => {
                    Failure::Input(e.context(format!("--fault `{s}`")))
                }
                other => other,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let cfg = DemoConfig {
        rate_hz: rate,
        duration,
        bitrate,
        seed,
        faults,
        watchdog_cycles: watchdog,
        fault_reset,
        delta_f,
        ..DemoConfig::new(assembly)
    };
    let cfg = match law {
        crate::args::LawArg::Pid => cfg,
        crate::args::LawArg::Robust => DemoConfig {
            robust: Some(mrr_rig::robust_for(cat, &cfg)?),
            ..cfg
        },
    };
    let r = mrr_rig::demo(cat, &cfg)?;
    emit(g.format, &r)
}
