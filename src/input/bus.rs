//! The bus a node runs on (`--bus`), and the real-time settings of a
//! wall-clock node (`--rt`, `--rt-priority`, `--cpu`).

use crate::failure::Failure;
use clap::Args;
use std::str::FromStr;

/// `--bus`: `HOST:PORT` of a socketcand server (`mrr bus serve`), or
/// `socketcan:IFNAME` with the `socketcan` feature on Linux.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BusSpec {
    /// A socketcand server.
    Socketcand(std::net::SocketAddr),
    /// A SocketCAN interface.
    #[cfg(all(feature = "socketcan", target_os = "linux"))]
    SocketCan(String),
}

/// The help text of every `--bus`.
pub const BUS_HELP: &str = "HOST:PORT of a socketcand server (mrr bus serve), or socketcan:IFNAME";

impl FromStr for BusSpec {
    type Err = String;
    fn from_str(spec: &str) -> Result<Self, String> {
        if let Some(ifname) = spec.strip_prefix("socketcan:") {
            #[cfg(all(feature = "socketcan", target_os = "linux"))]
            return Ok(BusSpec::SocketCan(ifname.to_string()));
            #[cfg(not(all(feature = "socketcan", target_os = "linux")))]
            return Err(format!(
                "--bus `{spec}`: SocketCAN (interface `{ifname}`) needs mrr built with --features socketcan, on Linux"
            ));
        }
        spec.parse::<std::net::SocketAddr>()
            .map(BusSpec::Socketcand)
            .map_err(|e| format!("--bus `{spec}`: not HOST:PORT or socketcan:IFNAME ({e})"))
    }
}

/// What runs on a bus, whichever transport it is.
pub trait OnBus {
    /// What the run returns.
    type Out;
    /// Run on `bus`.
    fn run<B: mrr_canopen::transport::CanBus>(
        self,
        bus: &mut B,
    ) -> Result<Self::Out, mrr_nodes::Error>;
}

/// How long a node waits for the bus server to start listening.
pub const CONNECT_WAIT_S: u64 = 5;

/// Connect to a socketcand server, retrying for up to
/// [`CONNECT_WAIT_S`] while it starts; a bus that never answers stops the
/// start (exit 4), its address named.
fn connect(addr: std::net::SocketAddr) -> Result<mrr_transport::socketcand::Client, Failure> {
    use std::time::{Duration, Instant};
    let until = Instant::now() + Duration::from_secs(CONNECT_WAIT_S);
    loop {
        match mrr_transport::socketcand::Client::connect(addr, "can0") {
            Ok(c) => return Ok(c),
            Err(e) if Instant::now() >= until => {
                return Err(Failure::NotStarted(anyhow::Error::new(e).context(format!(
                    "--bus {addr}: no bus answers there after {CONNECT_WAIT_S} s (is `mrr bus serve --listen {addr}` running?)"
                ))));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// Open the bus `spec` names, call `ready` once it is open, and run `v`
/// on it. A bus that cannot be opened stops the start (exit 4).
pub fn on_bus<V: OnBus>(spec: &BusSpec, ready: impl FnOnce(), v: V) -> Result<V::Out, Failure> {
    match spec {
        BusSpec::Socketcand(addr) => {
            let mut bus = connect(*addr)?;
            ready();
            Ok(v.run(&mut bus)?)
        }
        #[cfg(all(feature = "socketcan", target_os = "linux"))]
        BusSpec::SocketCan(ifname) => {
            let mut bus = mrr_transport::socketcan::SocketCan::open(ifname).map_err(|e| {
                Failure::NotStarted(
                    anyhow::Error::new(e).context(format!("--bus socketcan:{ifname}: cannot open")),
                )
            })?;
            ready();
            Ok(v.run(&mut bus)?)
        }
    }
}

/// `--rt`, `--rt-priority`, `--cpu`: real-time settings of a wall-clock node.
#[derive(Debug, Clone, Args)]
pub struct RtArgs {
    /// Run in real time: memory locked, SCHED_FIFO at --rt-priority,
    /// timer slack 1 ns. A setting the process has no right to is warned
    /// about and skipped.
    #[arg(long)]
    pub rt: bool,
    /// SCHED_FIFO priority with --rt, 1 to 99.
    #[arg(long, default_value_t = mrr_transport::rt::DEFAULT_PRIORITY, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: u8,
    /// Pin the node to this CPU (with or without --rt), 0 to 4095.
    #[arg(long, value_name = "N", value_parser = crate::args::count(0, 4095))]
    pub cpu: Option<usize>,
}

impl RtArgs {
    /// Apply what was asked for; warnings go to standard error.
    pub fn apply(&self) {
        if let Err(w) = mrr_transport::rt::precise_timers() {
            eprintln!("warning: {w}");
        }
        if !self.rt && self.cpu.is_none() {
            return;
        }
        let opts = mrr_transport::rt::RtConfig {
            priority: self.rt_priority,
            cpu: self.cpu,
        };
        let r = if self.rt {
            mrr_transport::rt::apply(&opts)
        } else {
            mrr_transport::rt::pin(self.cpu)
        };
        for w in &r.warnings {
            eprintln!("warning: {w}");
        }
    }
}
