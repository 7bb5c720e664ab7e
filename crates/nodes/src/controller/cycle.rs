//! Operation: the SYNC grid, the enable sequence, the control cycle, the
//! watchdog's quick stop and the fault reset.

use super::boot::ENABLE_TIMEOUT;
use super::{BootFailure, Controller, Phase, ReactionKind};
use mrr_canopen::cia402::{State, controlword as cw};
use mrr_canopen::{CanFrame, Message, NmtCommand};
use mrr_control::Sinusoid;

fn nmt_start() -> CanFrame {
    Message::Nmt {
        command: NmtCommand::Start,
        node: 0,
    }
    .encode()
}

impl Controller {
    /// Operation at `now`: heartbeats, SYNC, and the compute of the cycle.
    pub(super) fn run_tick(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        if self.phase != Phase::Stopped {
            for i in 0..self.drives.len() {
                if self.drives[i].heartbeat_lost(now) {
                    self.react(ReactionKind::HeartbeatLost, i as u8 + 1, now);
                }
            }
        }
        // SYNC goes on after a reaction, so the drives finish their
        // quick stop and keep reporting.
        if now + 1e-12 >= self.next_sync {
            self.sync(now, out);
        }
        if let Some(at) = self.compute_at
            && now + 1e-12 >= at
        {
            self.compute_at = None;
            if self.phase == Phase::Stopped && self.may_reset(now) {
                self.fault_reset(now, out);
                self.compute(now, traj, out);
            } else if self.phase == Phase::Stopped {
                // Every cycle, so a lost frame cannot leave a drive enabled.
                self.quick_stop(out);
            } else {
                self.compute(now, traj, out);
            }
        }
    }

    /// The SYNC due at `now` (or before), and the next one on the grid.
    fn sync(&mut self, now: f64, out: &mut Vec<CanFrame>) {
        // Overrun (this process was not scheduled for more than
        // half a period): drop the cycles that passed and start
        // the grid again now. A burst of back-to-back SYNCs
        // would leave the drives no time to answer any of them.
        let late = now - self.next_sync;
        // A stall between a SYNC and its compute: that cycle
        // ran no law and sent no command; it is dropped too.
        if self.compute_at.is_some() && self.phase == Phase::Running {
            self.skipped_cycles += 1;
        }
        if late > 0.5 * self.period {
            self.skipped_cycles += (late / self.period).round() as u64;
            self.next_sync = now;
        }
        self.cycle_start = self.next_sync;
        self.next_sync += self.period;
        self.compute_at = Some(self.cycle_start + crate::load::COMPUTE_AT * self.period);
        for d in &mut self.drives {
            d.fresh = None;
            d.fresh_link = None;
        }
        out.push(Message::Sync.encode());
    }

    /// A fault reset is tried once the configured time has passed since the
    /// reaction, every drive answered this cycle's SYNC and every heartbeat
    /// is fresh: the cause (a node off the bus, a fault) has gone.
    fn may_reset(&self, now: f64) -> bool {
        self.fault_reset.is_some_and(|d| now - self.stopped_at >= d)
            && self.drives.iter().all(|d| d.fresh.is_some())
            && self.drives.iter().all(|d| !d.heartbeat_lost(now))
            && self.boot_done_at.is_some()
    }

    /// Back to the enable sequence: watchdog counters and controllers start
    /// afresh (no integral carried over from before the stop); a drive in
    /// fault gets the fault-reset edge from the enable sequence.
    fn fault_reset(&mut self, now: f64, out: &mut Vec<CanFrame>) {
        self.recovered_at.push(now);
        self.phase = Phase::Enable;
        self.enable_since = now;
        self.enable_word = cw::SHUTDOWN;
        self.drives.iter_mut().for_each(|d| d.restart(now));
        out.push(nmt_start());
    }

    pub(super) fn quick_stop(&mut self, out: &mut Vec<CanFrame>) {
        for i in 0..self.drives.len() {
            out.push(self.rpdo(i, cw::QUICK_STOP, 0));
        }
    }

    /// The cycle's compute: the enable sequence, or each joint's law.
    pub(super) fn compute(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        let complete = self.drives.iter().all(|d| d.feedback().is_some());
        if !complete {
            self.deadline_misses += 1;
        }
        if self.phase == Phase::Enable {
            self.enable_step(now, complete, out);
            return;
        }
        self.cycles += 1;
        let t = self.cycle_start;
        for i in 0..self.drives.len() {
            let d = &mut self.drives[i];
            match d.feedback() {
                Some(fb) => match d.command(fb, now, (t, &traj[i]), self.period) {
                    Ok(per_mille) => out.push(self.rpdo(i, cw::ENABLE_OPERATION, per_mille)),
                    Err(kind) => {
                        self.react(kind, i as u8 + 1, now);
                        break;
                    }
                },
                // No fresh feedback: send nothing computed from old data;
                // the drive applies zero torque this cycle.
                None => {
                    d.missed();
                    if d.starved(now) {
                        self.react(ReactionKind::MissingFeedback, i as u8 + 1, now);
                    }
                }
            }
        }
        if self.phase == Phase::Stopped {
            self.quick_stop(out);
        }
    }

    /// The enable sequence, one step a cycle once the drives confirm.
    fn enable_step(&mut self, now: f64, complete: bool, out: &mut Vec<CanFrame>) {
        let state = |i: usize| {
            self.drives[i]
                .fresh
                .and_then(|(sw, _)| State::from_statusword(sw))
        };
        let n = self.drives.len();
        let all = |s: State| (0..n).all(|i| state(i) == Some(s));
        if now - self.enable_since > ENABLE_TIMEOUT {
            let node = (0..n)
                .position(|i| state(i) != Some(State::OperationEnabled))
                .unwrap_or(0);
            let step = Some(BootFailure::Enable);
            self.react_at(ReactionKind::BootFailed, node as u8 + 1, now, step);
            return;
        }
        if !complete {
            // A drive did not answer this SYNC: perhaps it missed the
            // NMT start. Say it again (a no-op for a started node) and
            // hold the last control word rather than step back.
            out.push(nmt_start());
        }
        let fault = (0..n).any(|i| state(i) == Some(State::Fault));
        let word = if !complete {
            self.enable_word
        } else if all(State::OperationEnabled) {
            self.phase = Phase::Running;
            for d in &mut self.drives {
                d.fed_at = now;
                d.mark_origin();
            }
            self.boot_done_at.get_or_insert(now);
            cw::ENABLE_OPERATION
        } else if fault {
            // The rising edge of bit 7 clears the fault (the drive goes to
            // switch on disabled); the others ignore it.
            cw::FAULT_RESET
        } else if all(State::SwitchedOn) {
            cw::ENABLE_OPERATION
        } else if all(State::ReadyToSwitchOn) {
            cw::SWITCH_ON
        } else {
            cw::SHUTDOWN
        };
        self.enable_word = word;
        self.enable_cycles += 1;
        for i in 0..n {
            out.push(self.rpdo(i, self.enable_word, 0));
        }
    }
}
