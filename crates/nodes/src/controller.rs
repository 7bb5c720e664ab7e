//! The CANopen controller node: boot, SYNC producer, PDO exchange, the
//! decentralized controllers, and the watchdog.

use embedded_can::Frame;
use mrr_canopen::cia402::{State, controlword as cw};
use mrr_canopen::od::{SdoResponse, sdo_decode_response, sdo_download_request, sdo_upload_request};
use mrr_canopen::{CanFrame, Message, NmtCommand, cob};
use mrr_control::{
    JointLaw, JointState, PID_POLE_HZ, Pid, PidGains, Robust, RobustParams, SineSpec, Sinusoid,
    Trajectory,
};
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
    /// A joint's tracking error stayed outside the following-error window
    /// (CiA 402's 0x6065) for longer than its time-out (0x6066). In cyclic
    /// synchronous torque mode the drive has no position demand, so the
    /// controller, which has it, watches the window.
    FollowingError,
    /// A joint's tracking error passed the largest allowed
    /// (`supervision.max_error_deg`).
    TrackingError,
    /// A drive's position left its software position limits (0x607D) and
    /// it quick-stopped (EMCY 0x8612).
    PositionLimit,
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
    /// For a failed boot: the step that failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<BootFailure>,
}

/// The boot step a drive failed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BootFailure {
    /// An SDO read of this object (index, subindex).
    SdoRead(u16, u8),
    /// An SDO write of this object.
    SdoWrite(u16, u8),
    /// The CiA 402 enable sequence did not reach operation enabled in time.
    Enable,
}

impl std::fmt::Display for BootFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BootFailure::SdoRead(i, s) => write!(f, "SDO read of 0x{i:04X}:{s:02X}"),
            BootFailure::SdoWrite(i, s) => write!(f, "SDO write of 0x{i:04X}:{s:02X}"),
            BootFailure::Enable => write!(
                f,
                "the CiA 402 enable sequence (not operation enabled within {ENABLE_TIMEOUT} s)"
            ),
        }
    }
}

impl std::fmt::Display for Reaction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.kind {
            ReactionKind::MissingFeedback => "feedback missing",
            ReactionKind::HeartbeatLost => "heartbeat lost",
            ReactionKind::Emergency => "EMCY received",
            ReactionKind::DriveFault => "drive fault",
            ReactionKind::DriveStopped => "drive left operation enabled",
            ReactionKind::BootFailed => "boot failed",
            ReactionKind::FollowingError => "following error",
            ReactionKind::TrackingError => "tracking error over the limit",
            ReactionKind::PositionLimit => "software position limit reached",
        };
        write!(f, "{kind} at node {} at {:.4} s", self.node, self.at)?;
        if let Some(step) = self.step {
            write!(f, " ({step})")?;
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Boot,
    Enable,
    Running,
    Stopped,
}

/// How long the controller waits for an SDO response before asking again,
/// s, unless configured: the emulated drives answer within a frame time.
pub const SDO_TIMEOUT: f64 = 0.01;
/// Requests per SDO before the boot fails.
const SDO_TRIES: u8 = 5;
/// How long the drives may take from NMT start to operation enabled, s.
const ENABLE_TIMEOUT: f64 = 0.5;

/// What the controller knows of one joint: its gear ratio, torque limit
/// and gains. The rest (rated torque, encoder resolution) it reads from the
/// drive by SDO at boot.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlledJoint {
    /// Reduction ratio N.
    pub ratio: f64,
    /// Motor torque limit, N m.
    pub torque_limit: f64,
    /// PID gains (link side, N m per rad).
    pub pid: PidGains,
    /// Run the robust law (eqs. 4.21, 4.43) with these bounds and
    /// parameters instead of the PID. It needs the link angle: the boot
    /// maps the drive's link encoder (0x60E4:1) into TPDO2.
    pub robust: Option<Box<(mrr_control::JointBounds, RobustParams)>>,
    /// The joint's range `[lower, upper]`, rad (link side): the boot sets
    /// the drive's software position limits (0x607D) [`SOFT_LIMIT_DEG`]
    /// inside it, so the drive quick-stops before the end stop. `None`:
    /// no limits are written.
    pub range: Option<[f64; 2]>,
}

/// How far inside a joint's range the software position limits sit, deg.
pub const SOFT_LIMIT_DEG: f64 = 2.0;

/// Settings of the controller node.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerConfig {
    /// SYNC (control) rate, Hz.
    pub rate_hz: f64,
    /// Cycles without feedback before a quick stop.
    pub watchdog_cycles: u32,
    /// Heartbeat consumer timeout, s.
    pub heartbeat_timeout: f64,
    /// Seconds after a reaction to try a fault reset; `None`: stay stopped.
    pub fault_reset: Option<f64>,
    /// How long to wait for an SDO answer before asking again, s (each
    /// request is sent up to five times).
    pub sdo_timeout: f64,
    /// The largest tracking error, deg.
    pub max_error_deg: f64,
    /// The following-error window (deg) and how long a joint may be
    /// outside it (s).
    pub following_error: (f64, f64),
    /// One per drive, node ids 1..=n in order.
    pub joints: Vec<ControlledJoint>,
}

impl ControllerConfig {
    /// The controller for joints with these bounds at `rate_hz`, running
    /// the PID with [`default_settings`].
    pub fn from_bounds(bounds: &[mrr_control::JointBounds], rate_hz: f64) -> Self {
        let s = default_settings(
            bounds,
            rate_hz,
            mrr_control::LawKind::Pid,
            mrr_control::DeltaF::AsPrinted,
            1.0,
            None,
        );
        ControllerConfig::from_settings(bounds, &s)
    }

    /// The controller `settings` describe for joints with these bounds
    /// (one parameter set per joint; [`ControllerSettings::problems`]
    /// checks that).
    ///
    /// [`ControllerSettings::problems`]: mrr_control::ControllerSettings::problems
    pub fn from_settings(
        bounds: &[mrr_control::JointBounds],
        c: &mrr_control::ControllerSettings,
    ) -> Self {
        let robust = c.law == mrr_control::LawKind::Robust;
        let s = &c.supervision;
        ControllerConfig {
            rate_hz: c.rate_hz,
            watchdog_cycles: s.watchdog_cycles(c.rate_hz),
            heartbeat_timeout: s.heartbeat_timeout_s,
            fault_reset: s.fault_reset_s,
            sdo_timeout: s.sdo_timeout_s,
            max_error_deg: s.max_error_deg,
            following_error: (s.following_error_deg, s.following_error_timeout_s),
            joints: bounds
                .iter()
                .zip(c.pid.iter().zip(&c.robust))
                .map(|(b, (pid, r))| ControlledJoint {
                    ratio: b.ratio,
                    torque_limit: b.torque_limit,
                    pid: *pid,
                    robust: robust.then(|| Box::new((b.clone(), *r))),
                    range: b.range,
                })
                .collect(),
        }
    }
}

/// The highest control rate a node runs, Hz: the plant integrates at 10 kHz.
pub const MAX_RATE_HZ: f64 = 5000.0;

/// The SDO answer timeout of a wall-clock controller, s: a loaded machine
/// delays a reply across processes by tens of milliseconds.
pub const WALL_SDO_TIMEOUT_S: f64 = 0.05;

/// The controller settings a bounds file gets by default, for joints with
/// these bounds at `rate_hz` running `law`: PID gains by
/// [`PidGains::from_bounds`] at [`PID_POLE_HZ`] with a 5 ms derivative filter (the
/// feedback is the motor encoder: a 50 ms filter, right for a link
/// encoder, lets puma's shoulder drift unstable over 20 s at 500 Hz); the
/// robust law's [`RobustParams::initial`] for the drives' encoders
/// ([`crate::drive_velocity_noise`]) with `delta_f` and `link_gain` (the
/// boundary layer re-sized by its rule for that gain), or `preset`'s
/// parameters with that link gain; the wall-clock watchdog ([`crate::WATCHDOG_S`]), heartbeat
/// timeout ([`crate::HEARTBEAT_TIMEOUT_S`]) and SDO timeout
/// ([`WALL_SDO_TIMEOUT_S`]); no fault reset.
pub fn default_settings(
    bounds: &[mrr_control::JointBounds],
    rate_hz: f64,
    law: mrr_control::LawKind,
    delta_f: mrr_control::DeltaF,
    link_gain: f64,
    preset: Option<&[RobustParams]>,
) -> mrr_control::ControllerSettings {
    let noise = crate::drive_velocity_noise(rate_hz);
    mrr_control::ControllerSettings {
        rate_hz,
        law,
        pid: bounds
            .iter()
            .map(|b| PidGains::from_bounds(b, PID_POLE_HZ, 0.005))
            .collect(),
        robust: bounds
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let p = match preset.and_then(|p| p.get(i).copied()) {
                    Some(p) => p,
                    None => {
                        let p = RobustParams::initial(b, &noise);
                        RobustParams {
                            k32: noise.boundary_layer(b, link_gain, p.k33),
                            ..p
                        }
                    }
                };
                RobustParams {
                    delta_f,
                    link_gain,
                    ..p
                }
            })
            .collect(),
        supervision: mrr_control::Supervision {
            watchdog_s: crate::WATCHDOG_S,
            heartbeat_timeout_s: crate::HEARTBEAT_TIMEOUT_S,
            fault_reset_s: None,
            sdo_timeout_s: WALL_SDO_TIMEOUT_S,
            max_error_deg: mrr_control::MAX_ERROR_DEG,
            following_error_deg: mrr_control::FOLLOWING_ERROR.0,
            following_error_timeout_s: mrr_control::FOLLOWING_ERROR.1,
        },
    }
}

impl ControllerConfig {
    /// The controller a bounds file configures: its law, gains, rate and
    /// supervision, following `trajectory` (the file's own when `None`)
    /// on every joint. Nothing else: the file is the whole configuration.
    ///
    /// Refused: a file with an out-of-range value (every one named), a rate
    /// outside `(0, MAX_RATE_HZ]` or one whose frames a bus of `bitrate`
    /// cannot carry ([`crate::CycleLoad`]), and a trajectory faster than the
    /// one the bounds were computed for, because the bounds would not hold
    /// for it.
    pub fn from_file(
        file: &mrr_control::BoundsFile,
        bitrate: f64,
        trajectory: Option<SineSpec>,
    ) -> Result<(ControllerConfig, SineSpec), crate::Error> {
        let own = file
            .checked_trajectory()
            .map_err(|why| crate::Error::Config {
                name: "bounds",
                why,
            })?;
        let c = &file.controller;
        let rate_hz = c.rate_hz;
        if rate_hz > MAX_RATE_HZ {
            return Err(crate::Error::Config {
                name: "rate_hz",
                why: format!("{rate_hz} Hz: a rate is at most {MAX_RATE_HZ} Hz"),
            });
        }
        let robust = c.law == mrr_control::LawKind::Robust;
        let link = if robust { file.joints.len() } else { 0 };
        crate::CycleLoad::of(file.joints.len(), link).check(rate_hz, bitrate)?;
        let want = trajectory.unwrap_or(own);
        if !file.motion.covers(&want.motion()) {
            return Err(crate::Error::Config {
                name: "trajectory",
                why: format!(
                    "{want} is faster than the bounds were computed for ({}): recompute them with mrr bounds --trajectory",
                    file.trajectory
                ),
            });
        }
        let cfg = ControllerConfig::from_settings(&file.joints, c);
        Ok((cfg, want))
    }
}

/// One step of the boot: read a drive's object, or write one.
#[derive(Debug, Clone, Copy, PartialEq)]
enum BootStep {
    Read(u16, u8),
    Write(u16, u8, u32, usize),
}

impl BootStep {
    /// This step, as a failure to report.
    fn failure(self) -> BootFailure {
        match self {
            BootStep::Read(i, s) => BootFailure::SdoRead(i, s),
            BootStep::Write(i, s, ..) => BootFailure::SdoWrite(i, s),
        }
    }
}

/// What the boot reads before it configures: the rated torque that target
/// torques are per mille of (0x6076, mN m) and the encoder counts per
/// motor revolution (0x608F:1).
const READS: [(u16, u8); 2] = [(0x6076, 0), (0x608F, 1)];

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

/// The link encoder into TPDO2, for joints under the robust law.
const LINK_MAP: [(u16, u8, u32, usize); 3] = [
    (0x1A01, 0, 0, 1),
    (0x1A01, 1, 0x60E4_0120, 4),
    (0x1A01, 0, 1, 1),
];

/// Boot steps: `READS`, `BOOT`, `LINK_MAP` (or three 0x1A01:0 = 0 writes
/// without the link encoder), the software position limits 0x607D:1 and
/// :2, then 0x1006.
const BOOT_STEPS: usize = READS.len() + BOOT.len() + LINK_MAP.len() + 3;

/// The controller node.
#[derive(Debug, Clone)]
pub struct Controller {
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
    /// Per joint: when its last complete feedback was used (s). The
    /// watchdog measures silence in time, not in cycles, so cycles dropped
    /// by an overrun count for what they lasted.
    fed_at: Vec<f64>,
    /// SYNCs not sent because the controller itself was late by more than
    /// half a period (the grid restarts then instead of bursting).
    skipped_cycles: u64,
    /// Per joint: since when its error has been outside the following-
    /// error window (s).
    outside_since: Vec<Option<f64>>,
    max_error_deg: f64,
    following_error: (f64, f64),
    last_heartbeat: Vec<f64>,
    laws: Vec<JointLaw>,
    /// Per joint: under the robust law, so fed by the link encoder too.
    link: Vec<bool>,
    /// This cycle's link encoder counts (TPDO2).
    fresh_link: Vec<Option<i32>>,
    /// The link angle at the start of operation.
    link0: Option<Vec<f64>>,
    /// Last cycle's (link angle, motor angle), for velocities.
    last: Vec<Option<(f64, f64)>>,
    ratio: Vec<f64>,
    /// Per joint: its range, for the software position limits.
    ranges: Vec<Option<[f64; 2]>>,
    rated: Vec<f64>,
    counts_per_rad: Vec<f64>,
    theta0: Option<Vec<f64>>,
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
    laws0: Vec<JointLaw>,
    enable_word: u16,
    enable_cycles: u32,
    sdo_timeout: f64,
    /// Per joint: sum of squared measured tracking errors (deg^2), largest
    /// |error| (deg), samples.
    tracking: Vec<(f64, f64, u64)>,
}

impl Controller {
    /// A controller node for drives 1..=n of `cfg.joints`.
    pub fn new(cfg: &ControllerConfig) -> Self {
        let n = cfg.joints.len();
        let period = 1.0 / cfg.rate_hz;
        let laws: Vec<JointLaw> = cfg
            .joints
            .iter()
            .map(|j| match &j.robust {
                Some(r) => JointLaw::Robust(Robust::new(&r.0, r.1)),
                None => JointLaw::Pid(Pid::new(j.pid, j.ratio, j.torque_limit, period)),
            })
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
            fed_at: vec![0.0; n],
            skipped_cycles: 0,
            outside_since: vec![None; n],
            max_error_deg: cfg.max_error_deg,
            following_error: cfg.following_error,
            last_heartbeat: vec![0.0; n],
            laws: laws.clone(),
            link: cfg.joints.iter().map(|j| j.robust.is_some()).collect(),
            fresh_link: vec![None; n],
            link0: None,
            last: vec![None; n],
            ratio: cfg.joints.iter().map(|j| j.ratio).collect(),
            ranges: cfg.joints.iter().map(|j| j.range).collect(),
            rated: vec![0.0; n],
            counts_per_rad: vec![0.0; n],
            theta0: None,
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
            laws0: laws,
            enable_word: cw::SHUTDOWN,
            enable_cycles: 0,
            sdo_timeout: cfg.sdo_timeout,
            tracking: vec![(0.0, 0.0, 0); n],
        }
    }

    /// Per joint, the mean squared and the largest tracking error the
    /// controller measured (motor encoder over the ratio), deg^2 and deg.
    /// `None` for a joint without a single control cycle.
    pub fn tracking(&self) -> Vec<(Option<f64>, Option<f64>)> {
        self.tracking
            .iter()
            .map(|&(s, m, k)| ((k > 0).then(|| s / k as f64), (k > 0).then_some(m)))
            .collect()
    }

    /// The next instant (s) at which [`Controller::tick`] has something to do,
    /// so a wall-clock loop can wait for frames until then.
    pub fn next_event(&self) -> f64 {
        match self.phase {
            Phase::Boot => self
                .sdo_deadline
                .iter()
                .zip(&self.boot_sent)
                .filter(|(_, sent)| **sent)
                .map(|(d, _)| *d)
                .fold(f64::INFINITY, f64::min),
            _ => self.compute_at.unwrap_or(f64::INFINITY).min(self.next_sync),
        }
    }

    /// The rated torque (N m) and encoder counts per motor revolution read
    /// from each drive at boot (0 until read).
    pub fn drive_data(&self) -> Vec<(f64, f64)> {
        self.rated
            .iter()
            .zip(&self.counts_per_rad)
            .map(|(r, c)| (*r, c * std::f64::consts::TAU))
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

    /// How long a drive may go without complete feedback before the
    /// watchdog reacts: the configured cycles at this rate.
    fn watchdog_window(&self) -> f64 {
        // Less a microsecond, so exactly the configured cycles trips it in
        // virtual time despite rounding.
        f64::from(self.watchdog_cycles) * self.period - 1e-6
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

    fn rpdo(&self, i: usize, word: u16, per_mille: i16) -> CanFrame {
        let c = word.to_le_bytes();
        let t = per_mille.to_le_bytes();
        CanFrame::standard(
            (cob::RPDO[0] + i as u32 + 1) as u16,
            &[c[0], c[1], t[0], t[1]],
        )
        .expect("valid PDO")
    }

    /// Advance to `now` (s): boot, SYNC, compute; frames to send go to `out`.
    pub fn tick(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        match self.phase {
            Phase::Boot => {
                for i in 0..self.n {
                    if !self.boot_sent[i] && self.boot_step[i] < BOOT_STEPS {
                        let req = match self.boot_entry(i, self.boot_step[i]) {
                            BootStep::Read(index, sub) => sdo_upload_request(index, sub),
                            BootStep::Write(index, sub, v, size) => {
                                sdo_download_request(index, sub, v, size)
                                    .expect("boot sizes are 1, 2 or 4")
                            }
                        };
                        out.push(
                            CanFrame::standard((cob::SDO_RX + i as u32 + 1) as u16, &req)
                                .expect("valid SDO"),
                        );
                        self.boot_sent[i] = true;
                        self.sdo_tries[i] += 1;
                        self.sdo_deadline[i] = now + self.sdo_timeout;
                    }
                }
                // An unanswered request is sent again (an expedited download
                // is idempotent), up to SDO_TRIES times in all.
                for i in 0..self.n {
                    if self.boot_sent[i] && now > self.sdo_deadline[i] {
                        if self.sdo_tries[i] < SDO_TRIES {
                            self.boot_sent[i] = false;
                        } else {
                            let step = self.boot_entry(i, self.boot_step[i]).failure();
                            self.react_at(ReactionKind::BootFailed, i as u8 + 1, now, Some(step));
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
                    self.compute_at =
                        Some(self.cycle_start + crate::load::COMPUTE_AT * self.period);
                    self.fresh.iter_mut().for_each(|f| *f = None);
                    self.fresh_link.iter_mut().for_each(|f| *f = None);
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
        self.fed_at.iter_mut().for_each(|m| *m = now);
        self.outside_since.iter_mut().for_each(|s| *s = None);
        self.laws.clone_from(&self.laws0);
        self.last.iter_mut().for_each(|l| *l = None);
        out.push(
            Message::Nmt {
                command: NmtCommand::Start,
                node: 0,
            }
            .encode(),
        );
    }

    /// Boot step `k`: the reads, the fixed configuration, then the cycle
    /// period (0x1006, us), so each drive can refuse a command that missed
    /// its SYNC.
    fn boot_entry(&self, i: usize, k: usize) -> BootStep {
        let link = self.link[i];
        if let Some(&(index, sub)) = READS.get(k) {
            return BootStep::Read(index, sub);
        }
        let k = k - READS.len();
        let (index, sub, v, size) = match BOOT.get(k) {
            Some(e) => *e,
            None => match LINK_MAP.get(k - BOOT.len()) {
                Some(e) if link => *e,
                Some(_) => (0x1A01, 0, 0, 1),
                None => match k - BOOT.len() - LINK_MAP.len() {
                    0 => (0x607D, 1, self.soft_limit(i, 0) as u32, 4),
                    1 => (0x607D, 2, self.soft_limit(i, 1) as u32, 4),
                    _ => (0x1006, 0, (self.period * 1e6).round() as u32, 4),
                },
            },
        };
        BootStep::Write(index, sub, v, size)
    }

    /// Joint `i`'s software position limit (`end` 0: min, 1: max) in the
    /// drive's motor counts: [`SOFT_LIMIT_DEG`] inside the range, times the
    /// ratio (0x6064 counts the motor, `N (q + delta)`); the widest value
    /// without a range, or with one too narrow for the margin.
    fn soft_limit(&self, i: usize, end: usize) -> i32 {
        let widest = [i32::MIN, i32::MAX][end];
        let Some([lo, hi]) = self.ranges[i] else {
            return widest;
        };
        let m = SOFT_LIMIT_DEG.to_radians();
        if hi - lo <= 2.0 * m || self.counts_per_rad[i] <= 0.0 {
            return widest;
        }
        let q = [lo + m, hi - m][end];
        let counts = (q * self.ratio[i] * self.counts_per_rad[i]).round();
        counts.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }

    fn quick_stop(&mut self, out: &mut Vec<CanFrame>) {
        for i in 0..self.n {
            out.push(self.rpdo(i, cw::QUICK_STOP, 0));
        }
    }

    /// Joint i's feedback of this cycle: TPDO1, and TPDO2 if it needs the link.
    fn feedback(&self, i: usize) -> Option<(u16, i32, Option<i32>)> {
        let (sw, counts) = self.fresh[i]?;
        if self.link[i] {
            Some((sw, counts, Some(self.fresh_link[i]?)))
        } else {
            Some((sw, counts, None))
        }
    }

    fn compute(&mut self, now: f64, traj: &[Sinusoid], out: &mut Vec<CanFrame>) {
        let complete = (0..self.n).all(|i| self.feedback(i).is_some());
        if !complete {
            self.deadline_misses += 1;
        }
        if self.phase == Phase::Enable {
            self.enable_step(now, complete, out);
            return;
        }
        self.cycles += 1;
        let t = self.cycle_start;
        for i in 0..self.n {
            match self.feedback(i) {
                Some(fb) => {
                    if !self.command(i, fb, now, (t, &traj[i]), out) {
                        break;
                    }
                }
                None => {
                    // No fresh feedback: send nothing computed from old data;
                    // the drive applies zero torque this cycle, and the next
                    // velocity is not taken across the gap.
                    self.last[i] = None;
                    if now - self.fed_at[i] >= self.watchdog_window() {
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
            let step = Some(BootFailure::Enable);
            self.react_at(ReactionKind::BootFailed, node as u8 + 1, now, step);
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
            self.fed_at.iter_mut().for_each(|m| *m = now);
            self.mark_origin();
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
    }

    /// The start of operation is the trajectory's origin, once: the link
    /// and motor angles the drives report then.
    fn mark_origin(&mut self) {
        if self.link0.is_none() {
            self.link0 = Some(
                (0..self.n)
                    .map(|i| {
                        self.fresh_link[i].map_or(0.0, |c| f64::from(c) / self.counts_per_rad[i])
                    })
                    .collect(),
            );
        }
        if self.theta0.is_none() {
            self.theta0 = Some(
                (0..self.n)
                    .map(|i| {
                        self.fresh[i].map_or(0.0, |(_, c)| f64::from(c) / self.counts_per_rad[i])
                    })
                    .collect(),
            );
        }
    }

    /// Joint `i`'s command from this cycle's feedback `(statusword, motor
    /// counts, link counts)`; `false` when the drive is not in operation
    /// enabled, which stops every drive.
    fn command(
        &mut self,
        i: usize,
        (sw, counts, link_counts): (u16, i32, Option<i32>),
        now: f64,
        (t, traj): (f64, &Sinusoid),
        out: &mut Vec<CanFrame>,
    ) -> bool {
        self.fed_at[i] = now;
        match State::from_statusword(sw) {
            Some(State::OperationEnabled) => {}
            Some(State::Fault) => {
                self.react(ReactionKind::DriveFault, i as u8 + 1, now);
                return false;
            }
            _ => {
                // Torque off on one joint: stop the others too.
                self.react(ReactionKind::DriveStopped, i as u8 + 1, now);
                return false;
            }
        }
        // Link angle from the link encoder if there is one, else
        // the motor encoder over the ratio; relative to the start.
        let theta = f64::from(counts) / self.counts_per_rad[i];
        let theta0 = self.theta0.as_ref().map_or(theta, |t| t[i]);
        let q = match link_counts {
            Some(c) => {
                let l = f64::from(c) / self.counts_per_rad[i];
                traj.offset + l - self.link0.as_ref().map_or(l, |z| z[i])
            }
            None => traj.offset + (theta - theta0) / self.ratio[i],
        };
        // The motor angle on the law's scale. With a link encoder
        // both are absolute (theta = N (q + delta) on the drive),
        // so shifting them by the same link-side origin keeps the
        // flexspline deflection theta / N - q true; without one,
        // N q at the start.
        let theta = match (link_counts, &self.link0) {
            (Some(_), Some(z)) => theta - self.ratio[i] * (z[i] - traj.offset),
            _ => theta - theta0 + self.ratio[i] * traj.offset,
        };
        let d = traj.sample(t);
        let e = (d[0] - q).to_degrees();
        self.tracking[i].0 += e * e;
        self.tracking[i].1 = self.tracking[i].1.max(e.abs());
        self.tracking[i].2 += 1;
        if !self.supervise(i, e.abs(), now) {
            return false;
        }
        // Velocities by difference over the period; the first
        // cycle (no previous sample) takes the desired ones.
        let (qd, theta_d) = self.last[i].map_or((d[1], self.ratio[i] * d[1]), |(q1, t1)| {
            ((q - q1) / self.period, (theta - t1) / self.period)
        });
        self.last[i] = Some((q, theta));
        let tau = self.laws[i].step(
            &d,
            &JointState {
                q,
                qd,
                theta,
                theta_d,
            },
        );
        let pm = (tau / self.rated[i] * 1000.0)
            .round()
            .clamp(-32768.0, 32767.0) as i16;
        out.push(self.rpdo(i, cw::ENABLE_OPERATION, pm));
        true
    }

    /// The tracking-error limit and the following-error window on joint
    /// `i`'s error `err` (deg): `false`, with the reaction, when either
    /// stops the loop.
    fn supervise(&mut self, i: usize, err: f64, now: f64) -> bool {
        let node = i as u8 + 1;
        if err > self.max_error_deg {
            self.react(ReactionKind::TrackingError, node, now);
            return false;
        }
        let (window, timeout) = self.following_error;
        if err <= window {
            self.outside_since[i] = None;
            return true;
        }
        let since = *self.outside_since[i].get_or_insert(now);
        // Less a microsecond, as the watchdog, for rounding in virtual time.
        if now - since >= timeout - 1e-6 {
            self.react(ReactionKind::FollowingError, node, now);
            return false;
        }
        true
    }

    /// Count something the transport received that was no usable frame.
    pub fn receive_bad(&mut self) {
        self.bad_frames += 1;
    }

    /// Handle a frame received at `now` (s).
    pub fn receive(&mut self, f: &CanFrame, now: f64) {
        let id = f.raw_id();
        let ours = |node: u8| (1..=self.n).contains(&usize::from(node));
        match Message::decode(f) {
            Ok(Some(Message::Heartbeat { node, .. })) if ours(node) => {
                self.last_heartbeat[usize::from(node) - 1] = now;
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
            let step = self.boot_entry(i, self.boot_step[i].min(BOOT_STEPS - 1));
            let (BootStep::Read(index, sub) | BootStep::Write(index, sub, ..)) = step;
            let next = |c: &mut Self| {
                c.boot_step[i] += 1;
                c.boot_sent[i] = false;
                c.sdo_tries[i] = 0;
            };
            match (step, sdo_decode_response(id, f.data(), index, sub)) {
                (BootStep::Write(..), Ok(SdoResponse::Downloaded)) => next(self),
                (BootStep::Read(0x6076, _), Ok(SdoResponse::Uploaded(v, _))) if v > 0 => {
                    self.rated[i] = f64::from(v) / 1000.0;
                    next(self);
                }
                (BootStep::Read(0x608F, _), Ok(SdoResponse::Uploaded(v, _))) if v > 0 => {
                    self.counts_per_rad[i] = f64::from(v) / std::f64::consts::TAU;
                    next(self);
                }
                // The drive refused, or gave a value we cannot use (a zero
                // rated torque or resolution): configuration cannot go on.
                (_, Ok(_)) => {
                    self.react_at(
                        ReactionKind::BootFailed,
                        node as u8,
                        now,
                        Some(step.failure()),
                    );
                }
                // Not an answer to the outstanding request (a stale or
                // garbled frame): ignored; the timeout asks again.
                (_, Err(_)) => self.bad_frames += 1,
            }
        } else if id & 0x780 == cob::SDO_TX {
            // An SDO answer outside the boot: nothing was asked.
            self.bad_frames += 1;
        } else if id & 0x780 == cob::TPDO[1] && self.link[i] {
            if f.data().len() != 4 {
                self.bad_frames += 1;
            } else if now - self.cycle_start < self.period {
                let d = f.data();
                self.fresh_link[i] = Some(i32::from_le_bytes([d[0], d[1], d[2], d[3]]));
            }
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
        let mut c = Controller::new(&crate::DemoConfig::new("puma").controller(&joints));
        c.rated = vec![0.81, 1.96, 4.08];
        c.counts_per_rad = vec![f64::from(1u32 << 20) / std::f64::consts::TAU; 3];
        c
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
        let t = c.period;
        c.compute(t, &traj, &mut out);
        let ids: Vec<u32> = out.iter().map(CanFrame::raw_id).collect();
        assert_eq!(ids, [0x201, 0x203], "no RPDO for drive 2");
        assert_eq!(c.deadline_misses, 1);
        assert_eq!(c.watchdog_cycles, 3);
        // One more cycle without drive 2 is within the watchdog's three.
        c.fresh = vec![Some((0x27, 0)), None, Some((0x27, 0))];
        c.compute(2.0 * t, &traj, &mut out);
        assert!(c.reaction.is_none());
        // The third cycle without drive 2: the watchdog quick-stops everyone.
        c.fresh = vec![Some((0x27, 0)), None, Some((0x27, 0))];
        out.clear();
        c.compute(3.0 * t, &traj, &mut out);
        assert_eq!(
            c.reaction.map(|r| (r.kind, r.node)),
            Some((ReactionKind::MissingFeedback, 2))
        );
        assert_ends_with_quick_stops(&out);
    }

    #[test]
    fn an_overrun_drops_the_cycles_that_passed_instead_of_bursting_syncs() {
        let mut c = puma_controller();
        c.phase = Phase::Running;
        let t = c.period;
        c.next_sync = t;
        let mut out = Vec::new();
        // The process is scheduled again 10.3 periods after its SYNC was due.
        let now = 11.3 * t;
        c.tick(now, &TRAJ, &mut out);
        let syncs = out.iter().filter(|f| f.raw_id() == cob::SYNC).count();
        assert_eq!(syncs, 1);
        assert_eq!(c.skipped_cycles(), 10);
        // The grid starts again now: the next SYNC a period on, and this
        // cycle's compute waits its 0.7 period for the drives' answers.
        assert!((c.next_sync - (now + t)).abs() < 1e-12, "{}", c.next_sync);
        assert_eq!(c.compute_at, Some(now + crate::load::COMPUTE_AT * t));
        out.clear();
        c.tick(now + 0.1 * t, &TRAJ, &mut out);
        assert!(out.is_empty(), "no burst: {out:?}");
        // Half a period late or less keeps the grid.
        let mut c = puma_controller();
        c.phase = Phase::Running;
        c.next_sync = t;
        c.tick(1.4 * t, &TRAJ, &mut out);
        assert_eq!(c.skipped_cycles(), 0);
        assert!((c.next_sync - 2.0 * t).abs() < 1e-12);
        // A stall between a SYNC and its compute, woken 0.2 period past the
        // next SYNC: the uncomputed cycle is dropped, and the grid kept.
        let mut c = puma_controller();
        c.phase = Phase::Running;
        c.next_sync = t;
        c.tick(t, &TRAJ, &mut out);
        assert_eq!(c.compute_at, Some(t + crate::load::COMPUTE_AT * t));
        c.tick(2.2 * t, &TRAJ, &mut out);
        assert_eq!((c.cycles(), c.skipped_cycles()), (0, 1));
        assert!((c.next_sync - 3.0 * t).abs() < 1e-12);
    }

    /// Feedback putting joint `i` `err` degrees from the desired angle (0
    /// at the trajectory's origin), the others on it.
    fn off_by(c: &mut Controller, i: usize, err: f64) {
        let on = State::OperationEnabled.statusword();
        c.theta0 = Some(vec![0.0; 3]);
        c.cycle_start = 0.0;
        c.fresh = vec![Some((on, 0)); 3];
        let counts = err.to_radians() * c.ratio[i] * c.counts_per_rad[i];
        c.fresh[i] = Some((on, counts.round() as i32));
    }

    #[test]
    fn a_joint_past_the_error_limit_stops_the_loop_at_once() {
        let mut c = puma_controller();
        c.phase = Phase::Running;
        assert_eq!(c.max_error_deg, mrr_control::MAX_ERROR_DEG);
        let mut out = Vec::new();
        // Just inside the limit (and in the window for less than its
        // time-out): the loop goes on.
        let limit = c.max_error_deg;
        off_by(&mut c, 1, limit - 0.1);
        c.compute(0.001, &TRAJ, &mut out);
        assert!(c.reaction.is_none(), "{:?}", c.reaction);
        off_by(&mut c, 1, limit + 0.1);
        out.clear();
        c.compute(0.002, &TRAJ, &mut out);
        let r = c.reaction.expect("a reaction");
        assert_eq!((r.kind, r.node), (ReactionKind::TrackingError, 2));
        assert_ends_with_quick_stops(&out);
    }

    #[test]
    fn a_joint_outside_the_following_error_window_for_its_time_out_stops_the_loop() {
        let mut c = puma_controller();
        c.phase = Phase::Running;
        let (window, timeout) = c.following_error;
        assert_eq!((window, timeout), mrr_control::FOLLOWING_ERROR);
        let mut out = Vec::new();
        // Outside for most of the time-out, back inside once: the clock
        // starts again.
        let (out_, in_) = (window + 1.0, window - 1.0);
        let step = 0.3 * timeout;
        for (k, err) in [out_, out_, out_, in_, out_, out_].into_iter().enumerate() {
            off_by(&mut c, 0, err);
            c.compute(step * k as f64, &TRAJ, &mut out);
            assert!(c.reaction.is_none(), "cycle {k}: {:?}", c.reaction);
        }
        // Outside again from the fifth sample on: a full time-out later.
        off_by(&mut c, 0, out_);
        out.clear();
        c.compute(4.0 * step + timeout, &TRAJ, &mut out);
        let r = c.reaction.expect("a reaction");
        assert_eq!((r.kind, r.node), (ReactionKind::FollowingError, 1));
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
    fn the_boot_reads_rated_torque_and_resolution_and_refuses_zero() {
        let mut c = puma_controller();
        c.rated = vec![0.0; 3];
        let mut out = Vec::new();
        c.tick(0.0, &TRAJ, &mut out);
        // The first request to each drive is the upload of 0x6076.
        assert_eq!(out.len(), 3);
        assert_eq!(out[0].data()[..4], [0x40, 0x76, 0x60, 0]);
        let answer = |v: u32| {
            let b = v.to_le_bytes();
            CanFrame::standard(0x581, &[0x43, 0x76, 0x60, 0, b[0], b[1], b[2], b[3]]).unwrap()
        };
        c.receive(&answer(810), 0.001);
        assert_eq!(c.rated[0], 0.81);
        assert_eq!(c.boot_step[0], 1);
        // Drive 2 says its rated torque is 0: nothing could be scaled by it.
        let zero = CanFrame::standard(0x582, &[0x43, 0x76, 0x60, 0, 0, 0, 0, 0]).unwrap();
        c.receive(&zero, 0.001);
        assert_eq!(
            c.reaction.map(|r| (r.kind, r.node)),
            Some((ReactionKind::BootFailed, 2))
        );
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
