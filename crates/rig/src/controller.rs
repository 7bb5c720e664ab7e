//! The CANopen controller node: boot, SYNC producer, PDO exchange, the
//! decentralized controllers, and the watchdog.

use crate::DemoConfig;
use embedded_can::Frame;
use mrr_canopen::cia402::{State, controlword as cw};
use mrr_canopen::od::{SdoResponse, sdo_decode_response, sdo_download_request};
use mrr_canopen::{CanFrame, Message, NmtCommand, cob};
use mrr_control::{Pid, Sinusoid, Trajectory};
use mrr_dynamics::FlexJoint;
use serde::Serialize;

/// What made the watchdog act.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReactionKind {
    /// Feedback missing for the configured number of cycles.
    MissingFeedback,
    /// A heartbeat was not seen within the timeout.
    HeartbeatLost,
    /// An EMCY arrived.
    Emergency,
    /// A drive reported fault.
    DriveFault,
    /// A drive left operation enabled by itself (its own watchdog, or a
    /// quick stop the controller did not ask for).
    DriveStopped,
    /// An SDO of the boot was aborted or unanswered.
    BootFailed,
}

/// The watchdog's reaction: quick stop of every drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reaction {
    /// Why.
    pub kind: ReactionKind,
    /// The node that caused it.
    pub node: u8,
    /// When, s.
    pub at: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Boot,
    Enable,
    Running,
    Stopped,
}

/// How long the controller waits for an SDO response before asking again, s.
const SDO_TIMEOUT: f64 = 0.01;
/// Requests per SDO before the boot fails.
const SDO_TRIES: u8 = 5;
/// How long the drives may take from NMT start to operation enabled, s.
const ENABLE_TIMEOUT: f64 = 0.5;

/// Boot steps: `BOOT`, then 0x1006.
const BOOT_STEPS: usize = BOOT.len() + 1;

/// The boot configuration of each drive: CST mode and the PDO mappings.
const BOOT: [(u16, u8, u32, usize); 11] = [
    (0x6060, 0, 10, 1),
    (0x1600, 0, 0, 1),
    (0x1600, 1, 0x6040_0010, 4),
    (0x1600, 2, 0x6071_0010, 4),
    (0x1600, 0, 2, 1),
    (0x1A00, 0, 0, 1),
    (0x1A00, 1, 0x6041_0010, 4),
    (0x1A00, 2, 0x6064_0020, 4),
    (0x1A00, 3, 0x6077_0010, 4),
    (0x1A00, 0, 3, 1),
    (0x1017, 0, 100, 2),
];

#[derive(Debug, Clone)]
pub(crate) struct Controller {
    n: usize,
    period: f64,
    phase: Phase,
    next_sync: f64,
    compute_at: Option<f64>,
    cycle_start: f64,
    boot_step: Vec<usize>,
    boot_sent: Vec<bool>,
    boot_done_at: Option<f64>,
    sdo_deadline: Vec<f64>,
    sdo_tries: Vec<u8>,
    enable_since: f64,
    fresh: Vec<Option<(u16, i32)>>,
    missed: Vec<u32>,
    last_heartbeat: Vec<f64>,
    pids: Vec<Pid>,
    ratio: Vec<f64>,
    rated: Vec<f64>,
    counts_per_rad: f64,
    theta0: Vec<f64>,
    watchdog_cycles: u32,
    heartbeat_timeout: f64,
    cycles: u64,
    deadline_misses: u64,
    reaction: Option<Reaction>,
    reactions: Vec<Reaction>,
    bad_frames: u64,
    stopped_at: f64,
    fault_reset: Option<f64>,
    recovered_at: Vec<f64>,
    pids0: Vec<Pid>,
    enable_word: u16,
    enable_cycles: u32,
}

impl Controller {
    pub(crate) fn new(
        joints: &[FlexJoint],
        rated: &[f64],
        cfg: &DemoConfig,
        counts_per_rev: u32,
        theta0: &[f64],
    ) -> Self {
        let n = joints.len();
        let period = 1.0 / cfg.rate_hz;
        let pids: Vec<Pid> = joints
            .iter()
            .map(|j| Pid::new(cfg.pid, j.ratio, j.peak_torque, period))
            .collect();
        Controller {
            n,
            period,
            phase: Phase::Boot,
            next_sync: 0.0,
            compute_at: None,
            cycle_start: 0.0,
            boot_step: vec![0; n],
            boot_sent: vec![false; n],
            boot_done_at: None,
            sdo_deadline: vec![0.0; n],
            sdo_tries: vec![0; n],
            enable_since: 0.0,
            fresh: vec![None; n],
            missed: vec![0; n],
            last_heartbeat: vec![0.0; n],
            pids: pids.clone(),
            ratio: joints.iter().map(|j| j.ratio).collect(),
            rated: rated.to_vec(),
            counts_per_rad: f64::from(counts_per_rev) / std::f64::consts::TAU,
            theta0: theta0.to_vec(),
            watchdog_cycles: cfg.watchdog_cycles,
            heartbeat_timeout: cfg.heartbeat_timeout,
            cycles: 0,
            deadline_misses: 0,
            reaction: None,
            reactions: Vec::new(),
            bad_frames: 0,
            stopped_at: 0.0,
            fault_reset: cfg.fault_reset,
            recovered_at: Vec::new(),
            pids0: pids,
            enable_word: cw::SHUTDOWN,
            enable_cycles: 0,
        }
    }

    pub(crate) fn running(&self) -> bool {
        self.phase == Phase::Running
    }
    pub(crate) fn cycles(&self) -> u64 {
        self.cycles
    }
    pub(crate) fn deadline_misses(&self) -> u64 {
        self.deadline_misses
    }
    pub(crate) fn reaction(&self) -> Option<Reaction> {
        self.reaction
    }
    /// Frames received and not used: undecodable, of an unknown COB-ID, a
    /// PDO of the wrong length, a malformed or unexpected SDO response.
    pub(crate) fn bad_frames(&self) -> u64 {
        self.bad_frames
    }
    pub(crate) fn reactions(&self) -> &[Reaction] {
        &self.reactions
    }
    pub(crate) fn recovered_at(&self) -> &[f64] {
        &self.recovered_at
    }
    pub(crate) fn boot_time(&self) -> Option<f64> {
        self.boot_done_at
    }

    fn react(&mut self, kind: ReactionKind, node: u8, at: f64) {
        if self.phase != Phase::Stopped {
            let r = Reaction { kind, node, at };
            self.reaction.get_or_insert(r);
            self.reactions.push(r);
            self.phase = Phase::Stopped;
            self.stopped_at = at;
        }
    }

    fn rpdo(&self, i: usize, word: u16, per_mille: i16) -> CanFrame {
        let c = word.to_le_bytes();
        let t = per_mille.to_le_bytes();
        CanFrame::standard(
            (cob::RPDO[0] + i as u32 + 1) as u16,
            &[c[0], c[1], t[0], t[1]],
        )
        .expect("valid PDO")
    }

    pub(crate) fn tick(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        match self.phase {
            Phase::Boot => {
                for i in 0..self.n {
                    if !self.boot_sent[i] && self.boot_step[i] < BOOT_STEPS {
                        let (index, sub, v, size) = self.boot_entry(self.boot_step[i]);
                        let req = sdo_download_request(index, sub, v, size)
                            .expect("boot sizes are 1, 2 or 4");
                        out.push(
                            CanFrame::standard((cob::SDO_RX + i as u32 + 1) as u16, &req)
                                .expect("valid SDO"),
                        );
                        self.boot_sent[i] = true;
                        self.sdo_tries[i] += 1;
                        self.sdo_deadline[i] = now + SDO_TIMEOUT;
                    }
                }
                // An unanswered request is sent again (an expedited download
                // is idempotent), up to SDO_TRIES times in all.
                for i in 0..self.n {
                    if self.boot_sent[i] && now > self.sdo_deadline[i] {
                        if self.sdo_tries[i] < SDO_TRIES {
                            self.boot_sent[i] = false;
                        } else {
                            self.react(ReactionKind::BootFailed, i as u8 + 1, now);
                        }
                    }
                }
                if self.boot_step.iter().all(|&s| s == BOOT_STEPS) {
                    out.push(
                        Message::Nmt {
                            command: NmtCommand::Start,
                            node: 0,
                        }
                        .encode(),
                    );
                    self.phase = Phase::Enable;
                    self.enable_since = now;
                    self.next_sync = now + self.period;
                    self.last_heartbeat.iter_mut().for_each(|h| *h = now);
                }
            }
            Phase::Enable | Phase::Running | Phase::Stopped => {
                if self.phase != Phase::Stopped {
                    for i in 0..self.n {
                        if now - self.last_heartbeat[i] > self.heartbeat_timeout {
                            self.react(ReactionKind::HeartbeatLost, i as u8 + 1, now);
                        }
                    }
                }
                // SYNC goes on after a reaction, so the drives finish their
                // quick stop and keep reporting.
                if now + 1e-12 >= self.next_sync {
                    self.cycle_start = self.next_sync;
                    self.next_sync += self.period;
                    self.compute_at = Some(self.cycle_start + 0.7 * self.period);
                    self.fresh.iter_mut().for_each(|f| *f = None);
                    out.push(Message::Sync.encode());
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
        }
    }

    /// A fault reset is tried once the configured time has passed since the
    /// reaction, every drive answered this cycle's SYNC and every heartbeat
    /// is fresh: the cause (a node off the bus, a fault) has gone.
    fn may_reset(&self, now: f64) -> bool {
        self.fault_reset.is_some_and(|d| now - self.stopped_at >= d)
            && self.fresh.iter().all(Option::is_some)
            && self
                .last_heartbeat
                .iter()
                .all(|h| now - h <= self.heartbeat_timeout)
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
        self.missed.iter_mut().for_each(|m| *m = 0);
        self.pids.clone_from(&self.pids0);
        out.push(
            Message::Nmt {
                command: NmtCommand::Start,
                node: 0,
            }
            .encode(),
        );
    }

    /// Boot step `k`: the fixed configuration, then the cycle period (0x1006,
    /// us), so each drive can refuse a command that missed its SYNC.
    fn boot_entry(&self, k: usize) -> (u16, u8, u32, usize) {
        BOOT.get(k)
            .copied()
            .unwrap_or((0x1006, 0, (self.period * 1e6).round() as u32, 4))
    }

    fn quick_stop(&mut self, out: &mut Vec<CanFrame>) {
        for i in 0..self.n {
            out.push(self.rpdo(i, cw::QUICK_STOP, 0));
        }
    }

    fn compute(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        let complete = self.fresh.iter().all(Option::is_some);
        if !complete {
            self.deadline_misses += 1;
        }
        if self.phase == Phase::Enable {
            // The enable sequence, one step a cycle once the drives confirm.
            let states: Vec<Option<State>> = self
                .fresh
                .iter()
                .map(|f| f.and_then(|(sw, _)| State::from_statusword(sw)))
                .collect();
            let all = |s: State| states.iter().all(|x| *x == Some(s));
            if now - self.enable_since > ENABLE_TIMEOUT {
                let node = states
                    .iter()
                    .position(|s| *s != Some(State::OperationEnabled))
                    .unwrap_or(0);
                self.react(ReactionKind::BootFailed, node as u8 + 1, now);
                return;
            }
            if !complete {
                // A drive did not answer this SYNC: perhaps it missed the
                // NMT start. Say it again (a no-op for a started node) and
                // hold the last control word rather than step back.
                out.push(
                    Message::Nmt {
                        command: NmtCommand::Start,
                        node: 0,
                    }
                    .encode(),
                );
            }
            self.enable_word = if !complete {
                self.enable_word
            } else if all(State::OperationEnabled) {
                self.phase = Phase::Running;
                self.boot_done_at.get_or_insert(now);
                cw::ENABLE_OPERATION
            } else if states.contains(&Some(State::Fault)) {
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
            self.enable_cycles += 1;
            for i in 0..self.n {
                out.push(self.rpdo(i, self.enable_word, 0));
            }
            return;
        }
        self.cycles += 1;
        let t = self.cycle_start;
        for i in 0..self.n {
            match self.fresh[i] {
                Some((sw, counts)) => {
                    self.missed[i] = 0;
                    match State::from_statusword(sw) {
                        Some(State::OperationEnabled) => {}
                        Some(State::Fault) => {
                            self.react(ReactionKind::DriveFault, i as u8 + 1, now);
                            break;
                        }
                        _ => {
                            // Torque off on one joint: stop the others too.
                            self.react(ReactionKind::DriveStopped, i as u8 + 1, now);
                            break;
                        }
                    }
                    // Link angle from the motor encoder, relative to the start.
                    let theta = f64::from(counts) / self.counts_per_rad;
                    let q = traj[i].offset + (theta - self.theta0[i]) / self.ratio[i];
                    let tau = self.pids[i].step(traj[i].sample(t)[0], q);
                    let pm = (tau / self.rated[i] * 1000.0)
                        .round()
                        .clamp(-32768.0, 32767.0) as i16;
                    out.push(self.rpdo(i, cw::ENABLE_OPERATION, pm));
                }
                None => {
                    // No fresh feedback: send nothing computed from old data;
                    // the drive applies zero torque this cycle.
                    self.missed[i] += 1;
                    if self.missed[i] >= self.watchdog_cycles {
                        self.react(ReactionKind::MissingFeedback, i as u8 + 1, now);
                    }
                }
            }
        }
        if self.phase == Phase::Stopped {
            self.quick_stop(out);
        }
    }

    pub(crate) fn receive(&mut self, f: &CanFrame, now: f64) {
        let id = f.raw_id();
        let ours = |node: u8| (1..=self.n).contains(&usize::from(node));
        match Message::decode(f) {
            Ok(Some(Message::Heartbeat { node, .. })) if ours(node) => {
                self.last_heartbeat[usize::from(node) - 1] = now;
                return;
            }
            Ok(Some(Message::Emcy { node, .. })) if ours(node) => {
                self.react(ReactionKind::Emergency, node, now);
                return;
            }
            Ok(Some(_)) => {
                // Another node's heartbeat or EMCY, or NMT/SYNC from another
                // master: not ours to act on.
                self.bad_frames += 1;
                return;
            }
            Err(_) => {
                self.bad_frames += 1;
                return;
            }
            Ok(None) => {}
        }
        let node = (id & 0x7F) as usize;
        if f.is_extended() || node == 0 || node > self.n {
            self.bad_frames += 1;
            return;
        }
        let i = node - 1;
        if id & 0x780 == cob::SDO_TX && self.phase == Phase::Boot {
            if !self.boot_sent[i] {
                // A late answer to a request already repeated: ignored.
                return;
            }
            let (index, sub, _, _) = self.boot_entry(self.boot_step[i].min(BOOT_STEPS - 1));
            match sdo_decode_response(id, f.data(), index, sub) {
                Ok(SdoResponse::Downloaded) => {
                    self.boot_step[i] += 1;
                    self.boot_sent[i] = false;
                    self.sdo_tries[i] = 0;
                }
                // The drive refused: configuration cannot go on.
                Ok(_) => self.react(ReactionKind::BootFailed, node as u8, now),
                // Not an answer to the outstanding request (a stale or
                // garbled frame): ignored; the timeout asks again.
                Err(_) => self.bad_frames += 1,
            }
        } else if id & 0x780 == cob::SDO_TX {
            // An SDO answer outside the boot: nothing was asked.
            self.bad_frames += 1;
        } else if id & 0x780 == cob::TPDO[0] {
            if f.data().len() != 8 {
                self.bad_frames += 1;
            } else if now - self.cycle_start < self.period {
                let d = f.data();
                let sw = u16::from_le_bytes([d[0], d[1]]);
                let counts = i32::from_le_bytes([d[2], d[3], d[4], d[5]]);
                self.fresh[i] = Some((sw, counts));
            }
        } else {
            // RPDOs from another master, TPDO2-4, SDO requests: unknown here.
            self.bad_frames += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRAJ: [Sinusoid; 3] = [Sinusoid {
        amplitude: 0.1,
        period: 1.0,
        offset: 0.0,
    }; 3];

    fn puma_controller() -> Controller {
        let cat = mrr_catalog::embedded().unwrap();
        let model =
            mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
        let joints = mrr_dynamics::flex_joints(&model, &cat).unwrap();
        let cfg = DemoConfig::new("puma");
        Controller::new(&joints, &[0.81, 1.96, 4.08], &cfg, 1 << 20, &[0.0; 3])
    }

    /// The last control word sent to each of the three drives is quick stop.
    fn assert_ends_with_quick_stops(out: &[CanFrame]) {
        let words: Vec<u16> = out
            .iter()
            .filter(|f| f.raw_id() >= 0x201)
            .map(|f| u16::from_le_bytes([f.data()[0], f.data()[1]]))
            .collect();
        assert!(words.ends_with(&[cw::QUICK_STOP; 3]), "{words:?}");
    }

    #[test]
    fn a_drive_without_fresh_feedback_gets_no_command_computed_from_old_data() {
        let mut c = puma_controller();
        c.phase = Phase::Running;
        let traj = TRAJ;
        // Feedback from drives 1 and 3 only; drive 2's is stale (last cycle's).
        c.fresh = vec![Some((0x27, 0)), None, Some((0x27, 0))];
        let mut out = Vec::new();
        c.compute(0.0, &traj, &mut out);
        let ids: Vec<u32> = out.iter().map(CanFrame::raw_id).collect();
        assert_eq!(ids, [0x201, 0x203], "no RPDO for drive 2");
        assert_eq!(c.deadline_misses, 1);
        // Two more cycles without drive 2: the watchdog quick-stops everyone.
        for _ in 0..2 {
            c.fresh = vec![Some((0x27, 0)), None, Some((0x27, 0))];
            out.clear();
            c.compute(0.0, &traj, &mut out);
        }
        assert_eq!(
            c.reaction.map(|r| (r.kind, r.node)),
            Some((ReactionKind::MissingFeedback, 2))
        );
        assert_ends_with_quick_stops(&out);
    }

    #[test]
    fn a_drive_that_stops_by_itself_stops_the_others() {
        let mut c = puma_controller();
        c.phase = Phase::Running;
        let traj = TRAJ;
        let on = State::OperationEnabled.statusword();
        let stopped = State::QuickStopActive.statusword();
        c.fresh = vec![Some((on, 0)), Some((on, 0)), Some((stopped, 0))];
        let mut out = Vec::new();
        c.compute(0.0, &traj, &mut out);
        assert_eq!(
            c.reaction.map(|r| (r.kind, r.node)),
            Some((ReactionKind::DriveStopped, 3))
        );
        assert_ends_with_quick_stops(&out);
    }

    #[test]
    fn an_unanswered_sdo_is_asked_again_then_the_boot_fails() {
        let mut c = puma_controller();
        let traj = TRAJ;
        let mut out = Vec::new();
        let mut t = 0.0;
        let mut sent_to_1 = 0;
        // Nobody answers: each drive is asked SDO_TRIES times, SDO_TIMEOUT apart.
        while c.reaction.is_none() && t < 1.0 {
            out.clear();
            c.tick(t, &traj, &mut out);
            sent_to_1 += out.iter().filter(|f| f.raw_id() == 0x601).count();
            t += 1e-4;
        }
        assert_eq!(sent_to_1, usize::from(SDO_TRIES));
        let r = c.reaction.unwrap();
        assert_eq!(r.kind, ReactionKind::BootFailed);
        let expected = f64::from(SDO_TRIES) * SDO_TIMEOUT;
        assert!((r.at - expected).abs() < 1e-3, "{} vs {expected}", r.at);
    }
}
