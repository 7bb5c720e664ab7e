//! `mrr drive emulate` and `mrr control run`: the loop over a real bus.

use crate::Failure;
use crate::args::Global;
use crate::output::{Table, emit};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_control::{BoundsFile, MotionBounds, Sinusoid};
use mrr_rig::ControllerConfig;
use mrr_rig::realtime::{ControlReport, EmulateConfig, EmulateReport};
use std::fmt::Write as _;
use std::net::SocketAddr;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// A bus address from `--bus`.
enum BusSpec {
    Socketcand(SocketAddr),
    #[cfg(all(feature = "socketcan", target_os = "linux"))]
    SocketCan(String),
}

fn parse_bus(spec: &str) -> Result<BusSpec, Failure> {
    if let Some(ifname) = spec.strip_prefix("socketcan:") {
        #[cfg(all(feature = "socketcan", target_os = "linux"))]
        return Ok(BusSpec::SocketCan(ifname.to_string()));
        #[cfg(not(all(feature = "socketcan", target_os = "linux")))]
        return Err(anyhow!(
            "--bus `{spec}`: SocketCAN (interface `{ifname}`) needs mrr built with --features socketcan, on Linux"
        )
        .into());
    }
    spec.parse::<SocketAddr>()
        .map(BusSpec::Socketcand)
        .map_err(|e| anyhow!("--bus `{spec}`: not HOST:PORT or socketcan:IFNAME ({e})").into())
}

/// Connect to a socketcand server, retrying for up to 5 s while it starts.
fn connect(addr: SocketAddr) -> Result<mrr_canopen::socketcand::Client, Failure> {
    let until = Instant::now() + Duration::from_secs(5);
    loop {
        match mrr_canopen::socketcand::Client::connect(addr, "can0") {
            Ok(c) => return Ok(c),
            Err(e) if Instant::now() >= until => {
                return Err(anyhow::Error::new(e)
                    .context(format!("--bus {addr}: cannot connect"))
                    .into());
            }
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// A transport that failed mid-run is internal (exit 1); anything else the
/// rig refuses is the user's input (exit 2).
fn classify(e: mrr_rig::Error) -> Failure {
    match e {
        e @ mrr_rig::Error::Transport(_) => Failure::Internal(anyhow::Error::new(e)),
        e => Failure::Input(anyhow::Error::new(e)),
    }
}

/// Open the bus `$spec` names and evaluate `$run` with `$bus` bound to it.
macro_rules! on_bus {
    ($spec:expr, |$bus:ident| $run:expr) => {
        match parse_bus($spec)? {
            BusSpec::Socketcand(addr) => {
                let $bus = &mut connect(addr)?;
                $run.map_err(classify)
            }
            #[cfg(all(feature = "socketcan", target_os = "linux"))]
            BusSpec::SocketCan(ifname) => {
                use anyhow::Context as _;
                let $bus = &mut mrr_canopen::transport::socketcan_bus::SocketCan::open(&ifname)
                    .with_context(|| format!("--bus socketcan:{ifname}: cannot open"))?;
                $run.map_err(classify)
            }
        }
    };
}

pub fn emulate(g: &Global, cat: &Catalog, bus: &str, cfg: EmulateConfig) -> Result<(), Failure> {
    if cfg.duration.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        return Err(anyhow!("--duration must be a positive number of seconds").into());
    }
    cfg.check(cat).map_err(classify)?;
    let stop = AtomicBool::new(false);
    let r = on_bus!(bus, |b| mrr_rig::realtime::emulate(cat, b, &cfg, &stop))?;
    emit(g.format, &r)
}

/// `mrr control run`'s options besides the bus and the bounds file.
pub struct ControlOpts {
    pub rate: f64,
    pub duration: f64,
    pub trajectory: Option<String>,
    pub watchdog: u32,
    pub heartbeat_timeout: f64,
    pub fault_reset: Option<f64>,
    pub sdo_timeout: f64,
    pub law: crate::args::LawArg,
    pub delta_f: mrr_control::DeltaF,
}

/// `sine:A_DEG,T_S` as (amplitude rad, period s).
fn parse_sine(flag: &str, spec: &str) -> Result<(f64, f64), Failure> {
    let bad = || anyhow!("{flag}: `{spec}` is not sine:AMPLITUDE_DEG,PERIOD_S with both positive");
    let body = spec.strip_prefix("sine:").ok_or_else(bad)?;
    let v: Vec<f64> = body
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    match v[..] {
        [a, t] if a.is_finite() && t.is_finite() && a > 0.0 && t > 0.0 => Ok((a.to_radians(), t)),
        _ => Err(bad().into()),
    }
}

/// Read and check a bounds file: YAML or JSON (JSON is YAML); a syntax or
/// type error names the line and column, and every out-of-range value is
/// listed.
pub fn read_bounds(path: &Path) -> Result<BoundsFile, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow!("cannot read `{}`: {e}", path.display()))?;
    let b: BoundsFile = serde_yaml::from_str(&text).map_err(|e| {
        let at = e
            .location()
            .map_or_else(String::new, |l| format!(":{}:{}", l.line(), l.column()));
        anyhow!("{}{at}: {e}", path.display())
    })?;
    let problems = b.problems();
    if !problems.is_empty() {
        return Err(anyhow!("{}: {}", path.display(), problems.join("; ")).into());
    }
    Ok(b)
}

pub fn control(g: &Global, bus: &str, bounds: &Path, o: ControlOpts) -> Result<(), Failure> {
    let file = read_bounds(bounds)?;
    for (flag, v) in [
        ("--rate", o.rate),
        ("--duration", o.duration),
        ("--heartbeat-timeout", o.heartbeat_timeout),
        ("--sdo-timeout", o.sdo_timeout),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(anyhow!("{flag} must be a positive number").into());
        }
    }
    if o.rate > 5000.0 {
        return Err(anyhow!("--rate {}: at most 5000 Hz", o.rate).into());
    }
    let (amplitude, period) = match &o.trajectory {
        Some(t) => parse_sine("--trajectory", t)?,
        None => parse_sine(
            &format!("{}: trajectory", bounds.display()),
            &file.trajectory,
        )?,
    };
    // The bounds hold only for motions no faster than theirs.
    let want = MotionBounds::sinusoid(amplitude, period);
    let have = file.motion;
    let tol = 1.0 + 1e-9;
    if want.velocity > have.velocity * tol
        || want.acceleration > have.acceleration * tol
        || want.jerk > have.jerk * tol
    {
        return Err(anyhow!(
            "--trajectory is faster than the bounds in `{}` were computed for ({}): recompute them with mrr bounds --trajectory",
            bounds.display(),
            file.trajectory
        )
        .into());
    }
    let mut cfg = ControllerConfig {
        watchdog_cycles: o.watchdog,
        heartbeat_timeout: o.heartbeat_timeout,
        fault_reset: o.fault_reset,
        sdo_timeout: o.sdo_timeout,
        ..ControllerConfig::from_bounds(&file.joints, o.rate)
    };
    if o.law == crate::args::LawArg::Robust {
        let params = mrr_rig::experiment::initial_robust(file.joints.len());
        for ((j, b), p) in cfg.joints.iter_mut().zip(&file.joints).zip(params) {
            let p = mrr_control::RobustParams {
                delta_f: o.delta_f,
                ..p
            };
            j.robust = Some(Box::new((b.clone(), p)));
        }
    }
    let traj = vec![
        Sinusoid {
            amplitude,
            period,
            offset: 0.0,
        };
        file.joints.len()
    ];
    let stop = AtomicBool::new(false);
    let r = on_bus!(bus, |b| mrr_rig::realtime::control(
        b, &cfg, &traj, o.duration, &stop
    ))?;
    emit(g.format, &r)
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
        s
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
                "node {}: rated {:.3} N m, {} counts/rev, MSE {:.4} deg^2, max |error| {:.3} deg",
                c.node, c.rated_torque_nm, c.counts_per_rev, c.mse_deg2, c.max_error_deg
            );
        }
        s
    }
}
