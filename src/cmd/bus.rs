//! `mrr bus serve`: a virtual CAN bus for several processes.

use crate::args::Global;
use crate::failure::Failure;
use crate::output::stdout;
use anyhow::anyhow;
use clap::Subcommand;
use mrr_transport::socketcand;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, Subcommand)]
pub enum Action {
    /// Serve socketcand's protocol on a loopback address: relay frames
    /// between clients, each taking its bit time. Prints the bound address.
    Serve {
        /// Address to listen on (port 0: any free port).
        #[arg(long, default_value = "127.0.0.1:29536")]
        listen: std::net::SocketAddr,
        /// Bit rate of the modelled bus, bit/s.
        #[arg(long, default_value_t = 1e6)]
        bitrate: f64,
        /// Allow a non-loopback address.
        #[arg(long)]
        allow_remote: bool,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        duration: Option<f64>,
        #[command(flatten)]
        rt: crate::input::RtArgs,
    },
}

pub fn run(_g: &Global, a: &Args) -> Result<(), Failure> {
    let Action::Serve {
        listen,
        bitrate,
        allow_remote,
        duration,
        ref rt,
    } = a.action;
    if !(bitrate.is_finite() && bitrate > 0.0) {
        return Err(anyhow!("--bitrate {bitrate}: must be > 0").into());
    }
    if let Some(d) = duration.filter(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(anyhow!("--duration {d}: must be > 0").into());
    }
    let listener = socketcand::bind(listen, allow_remote).map_err(|e| match e {
        e @ socketcand::Error::NotLoopback { .. } => Failure::Input(e.into()),
        // The address taken, or not ours to bind: the bus cannot start.
        e => Failure::NotStarted(
            anyhow::Error::new(e).context(format!("--listen {listen}: cannot listen there")),
        ),
    })?;
    // Before the relay and client threads start: they inherit it.
    rt.apply();
    let addr = listener.local_addr().map_err(Failure::internal)?;
    stdout(&format!("listening on {addr}\n"))?;
    let stop = Arc::new(AtomicBool::new(false));
    if let Some(d) = duration {
        let s = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(d));
            s.store(true, Ordering::Relaxed);
        });
    }
    let opts = socketcand::ServeConfig {
        bitrate,
        allow_remote,
    };
    socketcand::serve(listener, opts, stop).map_err(Failure::internal)
}
