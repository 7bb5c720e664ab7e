//! Drives in the same process as their master, on the simulated bus: a
//! [`CanBus`] for the master whose waits run the bus forward and let the
//! drives answer, in virtual time. What [`crate::discover`] runs on in
//! tests and benchmarks.

use crate::drive::DriveNode;
use mrr_canopen::CanFrame;
use mrr_canopen::bus::SimBus;
use mrr_canopen::transport::sim::{SimNetwork, SimPort};
use mrr_canopen::transport::{CanBus, Received};
use std::time::Duration;

/// The master's side of a simulated bus that carries `drives`.
#[derive(Debug)]
pub struct DriveBus {
    net: SimNetwork,
    master: SimPort,
    port: SimPort,
    /// The drives on the bus.
    pub drives: Vec<DriveNode>,
    out: Vec<CanFrame>,
    /// (drive, virtual time) at which it goes silent.
    silences: Vec<(usize, f64)>,
}

/// The step in which drives answer and their timers run, s.
const STEP_S: f64 = 100e-6;

impl DriveBus {
    /// `drives` on a fresh simulated bus at `bitrate`.
    pub fn new(drives: Vec<DriveNode>, bitrate: f64, seed: u64) -> DriveBus {
        let net = SimNetwork::new(SimBus::new(bitrate, seed));
        let master = net.port(0);
        let port = net.port(1);
        DriveBus {
            net,
            master,
            port,
            drives,
            out: Vec::new(),
            silences: Vec::new(),
        }
    }

    /// Drive `k` goes silent (unplugged) at virtual time `t` s.
    pub fn silence_at(&mut self, k: usize, t: f64) {
        self.silences.push((k, t));
    }

    /// Virtual time, s.
    pub fn now(&self) -> f64 {
        self.net.bus().now()
    }

    /// Let the drives answer what reached them by `until` (virtual s).
    fn run_drives(&mut self, until: f64) {
        let now = self.now();
        for &(k, t) in &self.silences {
            if let Some(d) = self.drives.get_mut(k).filter(|_| now >= t) {
                d.go_silent();
            }
        }
        // Whole nanoseconds, rounded up, so the bus reaches `until`.
        let left = |now: f64| Duration::from_nanos(((until - now).max(0.0) * 1e9).ceil() as u64);
        while let Some((f, t)) = self.port.recv_timed(left(self.now())) {
            for d in &mut self.drives {
                d.receive(&f, t, (0.0, 0.0), &mut self.out);
            }
            self.flush(t);
            if self.now() >= until {
                break;
            }
        }
        let now = self.now();
        for d in &mut self.drives {
            d.tick(now, &mut self.out);
        }
        self.flush(now);
    }

    fn flush(&mut self, _t: f64) {
        crate::realtime::merge_lss_answers(&mut self.out);
        for f in self.out.drain(..) {
            let _ = self.port.send(&f);
        }
    }
}

impl CanBus for DriveBus {
    type Error = std::convert::Infallible;
    fn send(&mut self, frame: &CanFrame) -> Result<(), Self::Error> {
        self.master.send(frame)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Received, Self::Error> {
        let until = self.now() + timeout.as_secs_f64();
        loop {
            if let Received::Frame(f) = self.master.recv(Duration::ZERO)? {
                return Ok(Received::Frame(f));
            }
            let now = self.now();
            // Within a nanosecond: the bus's durations are whole ones.
            if now >= until - 1e-9 {
                return Ok(Received::Timeout);
            }
            self.run_drives((now + STEP_S).min(until));
        }
    }
}
