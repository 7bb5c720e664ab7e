//! The CANopen controller node: boot, SYNC producer, PDO exchange, the
//! decentralized controllers, and the watchdog.
//!
//! The controller holds one [`DriveLink`](drive_link::DriveLink) per drive:
//! that drive's boot progress, feedback, law, limits and supervision. The
//! files: `config` (what configures it), `reaction` (what stops it),
//! `boot` (SDO configuration), `cycle` (SYNC, enable, control),
//! `drive_link` (the per-drive state and law), `supervise` (the per-drive
//! limits and their checks).

mod boot;
mod config;
mod cycle;
mod drive_link;
mod reaction;
mod supervise;
#[cfg(test)]
mod tests;

pub use boot::SDO_TIMEOUT;
pub use config::{
    ControlledJoint, ControllerConfig, MAX_RATE_HZ, SOFT_LIMIT_DEG, WALL_SDO_TIMEOUT_S,
    default_settings,
};
pub use reaction::{BootFailure, Reaction, ReactionKind};

use crate::pdo::{RPDO1, TPDO1, TPDO2};
use drive_link::DriveLink;
use embedded_can::Frame;
use mrr_canopen::cia402::controlword as cw;
use mrr_canopen::{CanFrame, Message, cob};
use mrr_control::Sinusoid;
use supervise::Limits;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Boot,
    Enable,
    Running,
    Stopped,
}

/// The controller node.
#[derive(Debug, Clone)]
pub struct Controller {
    period: f64,
    phase: Phase,
    next_sync: f64,
    compute_at: Option<f64>,
    cycle_start: f64,
    boot_done_at: Option<f64>,
    enable_since: f64,
    /// SYNCs not sent because the controller itself was late by more than
    /// half a period (the grid restarts then instead of bursting).
    skipped_cycles: u64,
    cycles: u64,
    deadline_misses: u64,
    reaction: Option<Reaction>,
    reactions: Vec<Reaction>,
    bad_frames: u64,
    stopped_at: f64,
    fault_reset: Option<f64>,
    recovered_at: Vec<f64>,
    enable_word: u16,
    enable_cycles: u32,
    sdo_timeout: f64,
    /// One per drive, node ids 1..=n in order.
    drives: Vec<DriveLink>,
}

impl Controller {
    /// A controller node for drives 1..=n of `cfg.joints`.
    pub fn new(cfg: &ControllerConfig) -> Self {
        let period = 1.0 / cfg.rate_hz;
        let limits = Limits {
            max_error_deg: cfg.max_error_deg,
            following_error: cfg.following_error,
            watchdog_s: Limits::watchdog_window(cfg.watchdog_cycles, period),
            heartbeat_timeout: cfg.heartbeat_timeout,
        };
        Controller {
            period,
            phase: Phase::Boot,
            next_sync: 0.0,
            compute_at: None,
            cycle_start: 0.0,
            boot_done_at: None,
            enable_since: 0.0,
            skipped_cycles: 0,
            cycles: 0,
            deadline_misses: 0,
            reaction: None,
            reactions: Vec::new(),
            bad_frames: 0,
            stopped_at: 0.0,
            fault_reset: cfg.fault_reset,
            recovered_at: Vec::new(),
            enable_word: cw::SHUTDOWN,
            enable_cycles: 0,
            sdo_timeout: cfg.sdo_timeout,
            drives: (1..)
                .zip(&cfg.joints)
                .map(|(node, j)| DriveLink::new(node, j, period, limits))
                .collect(),
        }
    }

    /// Per joint, the mean squared and the largest tracking error the
    /// controller measured (motor encoder over the ratio), deg^2 and deg.
    /// `None` for a joint without a single control cycle.
    pub fn tracking(&self) -> Vec<(Option<f64>, Option<f64>)> {
        self.drives
            .iter()
            .map(|d| {
                let t = d.tracking;
                let some = t.samples > 0;
                (
                    some.then(|| t.sum_sq / t.samples as f64),
                    some.then_some(t.max),
                )
            })
            .collect()
    }

    /// Per joint, the largest error the controller measured relative to
    /// its tube ([`mrr_control::Tube::ratio`]): at most 1 while the joint
    /// stayed in it. `None` for a joint without a tube.
    pub fn tube_ratio(&self) -> Vec<Option<f64>> {
        self.drives.iter().map(DriveLink::tube_ratio).collect()
    }

    /// Per joint, the largest |error| the controller measured while
    /// running: position (rad), velocity (rad/s), acceleration (rad/s^2),
    /// velocities and accelerations by difference at the control rate.
    pub fn excursion(&self) -> Vec<[f64; 3]> {
        self.drives.iter().map(|d| d.excursion).collect()
    }

    /// Per joint, where it stood when operation began: its link angle (rad)
    /// as its drive's encoders give it, the origin of the trajectory it
    /// then followed. `None` for a joint that never ran.
    pub fn start_angles(&self) -> Vec<Option<f64>> {
        self.drives.iter().map(DriveLink::start_angle).collect()
    }

    /// The next instant (s) at which [`Controller::tick`] has something to do,
    /// so a wall-clock loop can wait for frames until then.
    pub fn next_event(&self) -> f64 {
        match self.phase {
            Phase::Boot => self
                .drives
                .iter()
                .filter(|d| d.boot.sent)
                .map(|d| d.boot.deadline)
                .fold(f64::INFINITY, f64::min),
            _ => self.compute_at.unwrap_or(f64::INFINITY).min(self.next_sync),
        }
    }

    /// The rated torque (N m) and encoder counts per motor revolution read
    /// from each drive at boot (0 until read).
    pub fn drive_data(&self) -> Vec<(f64, f64)> {
        self.drives
            .iter()
            .map(|d| (d.rated, d.counts_per_rad * std::f64::consts::TAU))
            .collect()
    }

    /// In operation: booted, enabled, no reaction.
    pub fn running(&self) -> bool {
        self.phase == Phase::Running
    }
    /// Control cycles run in operation.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }
    /// Cycles whose feedback was incomplete at the compute instant.
    pub fn deadline_misses(&self) -> u64 {
        self.deadline_misses
    }

    /// Cycles dropped because the controller was late for their SYNC by
    /// more than half a period.
    pub fn skipped_cycles(&self) -> u64 {
        self.skipped_cycles
    }

    /// The watchdog's first reaction.
    pub fn reaction(&self) -> Option<Reaction> {
        self.reaction
    }
    /// Frames received and not used: undecodable, of an unknown COB-ID, a
    /// PDO of the wrong length, a malformed or unexpected SDO response.
    pub fn bad_frames(&self) -> u64 {
        self.bad_frames
    }
    /// Every reaction, in order.
    pub fn reactions(&self) -> &[Reaction] {
        &self.reactions
    }
    /// When each fault reset put the drives back into the enable sequence, s.
    pub fn recovered_at(&self) -> &[f64] {
        &self.recovered_at
    }
    /// When operation began (boot, start and enable done), s.
    pub fn boot_time(&self) -> Option<f64> {
        self.boot_done_at
    }

    fn react(&mut self, kind: ReactionKind, node: u8, at: f64) {
        self.react_at(kind, node, at, None);
    }

    fn react_at(&mut self, kind: ReactionKind, node: u8, at: f64, step: Option<BootFailure>) {
        if self.phase != Phase::Stopped {
            let r = Reaction {
                kind,
                node,
                at,
                step,
            };
            self.reaction.get_or_insert(r);
            self.reactions.push(r);
            self.phase = Phase::Stopped;
            self.stopped_at = at;
        }
    }

    /// Drive `i`'s RPDO1: controlword `word`, target torque `per_mille`.
    fn rpdo(&self, i: usize, word: u16, per_mille: i16) -> CanFrame {
        let mut data = [0u8; 8];
        let len = RPDO1.encode(&[word.into(), u32::from(per_mille as u16)], &mut data);
        CanFrame::standard((cob::RPDO[0] + i as u32 + 1) as u16, &data[..len]).expect("valid PDO")
    }

    /// Advance to `now` (s): boot, SYNC, compute; frames to send go to `out`.
    pub fn tick(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        match self.phase {
            Phase::Boot => self.boot_tick(now, out),
            Phase::Enable | Phase::Running | Phase::Stopped => self.run_tick(now, traj, out),
        }
    }

    /// Count something the transport received that was no usable frame.
    pub fn receive_bad(&mut self) {
        self.bad_frames += 1;
    }

    /// Handle a frame received at `now` (s).
    pub fn receive(&mut self, f: &CanFrame, now: f64) {
        let n = self.drives.len();
        let ours = |node: u8| (1..=n).contains(&usize::from(node));
        match Message::decode(f) {
            Ok(Some(Message::Heartbeat { node, .. })) if ours(node) => {
                self.drives[usize::from(node) - 1].last_heartbeat = now;
                return;
            }
            Ok(Some(Message::Emcy { node, code, .. })) if ours(node) => {
                let kind = if code == crate::drive::EMCY_POSITION_LIMIT {
                    ReactionKind::PositionLimit
                } else {
                    ReactionKind::Emergency
                };
                self.react(kind, node, now);
                return;
            }
            // Another node's heartbeat or EMCY, or NMT/SYNC from another
            // master: not ours to act on; or undecodable.
            Ok(Some(_)) | Err(_) => {
                self.bad_frames += 1;
                return;
            }
            Ok(None) => {}
        }
        let id = f.raw_id();
        let node = (id & cob::NODE_MASK) as usize;
        if f.is_extended() || node == 0 || node > n {
            self.bad_frames += 1;
            return;
        }
        let i = node - 1;
        let function = id & cob::FUNCTION_MASK;
        if function == cob::SDO_TX && self.phase == Phase::Boot {
            self.on_sdo(i, f, now);
        } else if function == cob::TPDO[1] && self.drives[i].link {
            self.on_tpdo(i, f, now, 1);
        } else if function == cob::TPDO[0] {
            self.on_tpdo(i, f, now, 0);
        } else {
            // An SDO answer outside the boot (nothing was asked), RPDOs
            // from another master, TPDO3-4, SDO requests: unknown here.
            self.bad_frames += 1;
        }
    }

    /// Drive `i`'s TPDO `k + 1` at `now`: this cycle's feedback if it
    /// arrived within the cycle.
    fn on_tpdo(&mut self, i: usize, f: &CanFrame, now: f64, k: usize) {
        let map = if k == 0 { &TPDO1 } else { &TPDO2 };
        let Ok(v) = map.decode(f.raw_id(), f.data()) else {
            self.bad_frames += 1;
            return;
        };
        if now - self.cycle_start < self.period {
            let d = &mut self.drives[i];
            match k {
                0 => d.fresh = Some((v[0] as u16, v[1] as i32)),
                _ => d.fresh_link = Some(v[0] as i32),
            }
        }
    }
}
