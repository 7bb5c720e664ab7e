//! A CAN bus simulated in virtual time.
//!
//! Nodes queue frames; whenever the bus is idle, the lowest identifier among
//! the frames ready to send wins arbitration (as on a real bus, where the
//! dominant bit of the lower id wins), occupies the bus for its exact
//! bit count at the bit rate, and is then delivered to every other node.
//! Statistics: bus load (busy time over elapsed time) and each frame's
//! latency from queueing to delivery. Faults are injected by rule: drop,
//! delay, corrupt (the receivers flag an error frame and the sender
//! retransmits, as CAN does), a silent node, a node gone bus-off.

use crate::frame::CanFrame;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A node on the bus.
pub type NodeId = usize;

/// Bits of an active error frame and its delimiter, plus the interframe space.
pub const ERROR_FRAME_BITS: u32 = 6 + 8 + 3;

/// A delivered frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delivery {
    /// Who sent it.
    pub from: NodeId,
    /// The frame.
    pub frame: CanFrame,
    /// When it was queued, s.
    pub queued: f64,
    /// When its last bit left the bus, s.
    pub delivered: f64,
}

/// A fault rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// Lose frames with this COB-ID with probability `p` (seeded).
    Drop {
        /// COB-ID, or `None` for every frame.
        cob_id: Option<u32>,
        /// Probability in [0, 1].
        p: f64,
    },
    /// Hold frames with this COB-ID back by `by` seconds before arbitration.
    Delay {
        /// COB-ID.
        cob_id: Option<u32>,
        /// Delay, s.
        by: f64,
    },
    /// Corrupt frames with probability `p`: an error frame, then the
    /// sender's automatic retransmission.
    Corrupt {
        /// COB-ID.
        cob_id: Option<u32>,
        /// Probability.
        p: f64,
    },
    /// From time `at`, the node sends nothing.
    Silent {
        /// Node.
        node: NodeId,
        /// From, s.
        at: f64,
    },
    /// From time `at` until `until`, the node is bus-off: it sends nothing and
    /// its queue is lost. At `until` it has recovered (ISO 11898-1: after 128
    /// x 11 recessive bits, or when its host restarts the controller) and
    /// takes part again; `f64::INFINITY` for never.
    BusOff {
        /// Node.
        node: NodeId,
        /// From, s.
        at: f64,
        /// Recovered at, s.
        until: f64,
    },
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    from: NodeId,
    frame: CanFrame,
    queued: f64,
    ready: f64,
    seq: u64,
}

/// Bus statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Frames delivered.
    pub delivered: u64,
    /// Frames lost to `Drop` or a silent or bus-off node.
    pub lost: u64,
    /// Error frames (each followed by a retransmission).
    pub errors: u64,
    /// Time the bus was busy, s.
    pub busy: f64,
    /// Largest queue-to-delivery latency, s.
    pub max_latency: f64,
    /// Sum of latencies, s (for the mean).
    pub latency_sum: f64,
}

impl Stats {
    /// Mean latency, s.
    pub fn mean_latency(&self) -> f64 {
        if self.delivered == 0 {
            0.0
        } else {
            self.latency_sum / self.delivered as f64
        }
    }
}

/// The simulated bus.
#[derive(Debug, Clone)]
pub struct SimBus {
    bitrate: f64,
    now: f64,
    pending: Vec<Pending>,
    faults: Vec<Fault>,
    rng: ChaCha8Rng,
    seq: u64,
    stats: Stats,
    start: f64,
    /// The frame on the wire: its sequence number, end time, and
    /// whether it will be corrupted.
    inflight: Option<(u64, f64, bool)>,
}

impl SimBus {
    /// A bus at `bitrate` bit/s (1 Mbit/s is CANopen's usual), with a seed for
    /// probabilistic faults.
    ///
    /// # Panics
    /// If the bit rate is not positive.
    pub fn new(bitrate: f64, seed: u64) -> Self {
        assert!(bitrate > 0.0 && bitrate.is_finite(), "a positive bit rate");
        SimBus {
            bitrate,
            now: 0.0,
            pending: Vec::new(),
            faults: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            seq: 0,
            stats: Stats::default(),
            start: 0.0,
            inflight: None,
        }
    }

    /// Add a fault rule.
    pub fn inject(&mut self, f: Fault) {
        self.faults.push(f);
    }

    /// The virtual time, s.
    pub fn now(&self) -> f64 {
        self.now
    }

    /// Statistics so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Bus load since the start: busy time over elapsed time.
    pub fn load(&self) -> f64 {
        let t = self.now - self.start;
        if t > 0.0 { self.stats.busy / t } else { 0.0 }
    }

    fn matches(cob: Option<u32>, f: &CanFrame) -> bool {
        cob.is_none_or(|c| c == f.raw_id())
    }

    fn node_muted(&self, node: NodeId, t: f64) -> bool {
        self.faults.iter().any(|f| match *f {
            Fault::Silent { node: n, at } => n == node && t >= at,
            Fault::BusOff { node: n, at, until } => n == node && t >= at && t < until,
            _ => false,
        })
    }

    /// The bit rate, bit/s.
    pub fn bitrate(&self) -> f64 {
        self.bitrate
    }

    /// Queue a frame from `from` at the current time.
    pub fn send(&mut self, from: NodeId, frame: CanFrame) {
        let delay: f64 = self
            .faults
            .iter()
            .filter_map(|f| match *f {
                Fault::Delay { cob_id, by } if SimBus::matches(cob_id, &frame) => Some(by),
                _ => None,
            })
            .sum();
        self.seq += 1;
        self.pending.push(Pending {
            from,
            frame,
            queued: self.now,
            ready: self.now + delay,
            seq: self.seq,
        });
    }

    /// Run the bus until virtual time `until`, calling `deliver` for every
    /// frame whose last bit leaves the bus by then. Frames still on the bus
    /// at `until` finish in a later call.
    pub fn run_until(&mut self, until: f64, mut deliver: impl FnMut(&Delivery)) {
        loop {
            // Finish the frame on the wire first: once started, a frame runs
            // to its end whatever the horizon of this call.
            if let Some((seq, end, corrupted)) = self.inflight {
                if end > until {
                    self.now = self.now.max(until);
                    return;
                }
                self.inflight = None;
                self.now = end;
                if let Some(d) = self.finish(seq, corrupted) {
                    deliver(&d);
                }
                continue;
            }
            self.drop_muted();
            // Arbitration among frames ready now: lowest id, then oldest.
            let ready = self
                .pending
                .iter()
                .filter(|p| p.ready <= self.now)
                .min_by_key(|p| (p.frame.raw_id(), p.seq))
                .copied();
            let Some(p) = ready else {
                // Idle until the next frame becomes ready, or the horizon.
                let next = self
                    .pending
                    .iter()
                    .map(|p| p.ready)
                    .fold(f64::INFINITY, f64::min);
                if next > until {
                    self.now = self.now.max(until);
                    return;
                }
                self.now = next;
                continue;
            };
            let t_frame = p.frame.duration(self.bitrate);
            let corrupt_p = self.probability(&p.frame, |f| match *f {
                Fault::Corrupt { cob_id, p } => Some((cob_id, p)),
                _ => None,
            });
            let corrupted = corrupt_p > 0.0 && self.rng.random::<f64>() < corrupt_p;
            self.stats.busy += t_frame;
            self.inflight = Some((p.seq, self.now + t_frame, corrupted));
        }
    }

    /// The frame `seq` on the wire has ended now: an error frame if
    /// `corrupted` (it stays queued and retransmits), lost if a drop rule
    /// takes it, else delivered.
    fn finish(&mut self, seq: u64, corrupted: bool) -> Option<Delivery> {
        let i = self.pending.iter().position(|p| p.seq == seq)?;
        if corrupted {
            let t_err = f64::from(ERROR_FRAME_BITS) / self.bitrate;
            self.now += t_err;
            self.stats.busy += t_err;
            self.stats.errors += 1;
            return None;
        }
        let p = self.pending.remove(i);
        let drop_p = self.probability(&p.frame, |f| match *f {
            Fault::Drop { cob_id, p } => Some((cob_id, p)),
            _ => None,
        });
        if drop_p > 0.0 && self.rng.random::<f64>() < drop_p {
            self.stats.lost += 1;
            return None;
        }
        let d = Delivery {
            from: p.from,
            frame: p.frame,
            queued: p.queued,
            delivered: self.now,
        };
        let latency = d.delivered - d.queued;
        self.stats.delivered += 1;
        self.stats.latency_sum += latency;
        self.stats.max_latency = self.stats.max_latency.max(latency);
        Some(d)
    }

    /// Drop what muted nodes still hold.
    fn drop_muted(&mut self) {
        let before = self.pending.len();
        let now = self.now;
        let muted: Vec<NodeId> = self
            .pending
            .iter()
            .map(|p| p.from)
            .filter(|&n| self.node_muted(n, now))
            .collect();
        self.pending.retain(|p| !muted.contains(&p.from));
        self.stats.lost += (before - self.pending.len()) as u64;
    }

    /// The largest probability of the fault rules `pick` selects that match `frame`.
    fn probability(
        &self,
        frame: &CanFrame,
        pick: impl Fn(&Fault) -> Option<(Option<u32>, f64)>,
    ) -> f64 {
        self.faults
            .iter()
            .filter_map(pick)
            .filter(|(cob, _)| SimBus::matches(*cob, frame))
            .map(|(_, p)| p)
            .fold(0.0, f64::max)
    }

    /// Frames waiting for the bus.
    pub fn queued(&self) -> usize {
        self.pending.len()
    }
}
