//! The loop in wall-clock time, over a real transport ([`CanBus`]): the
//! emulated drives with their plant in one process (`mrr drive emulate`),
//! the controller node in another (`mrr control run`), and between them
//! `mrr bus serve`, a socketcand daemon, or SocketCAN.
//!
//! The same state machines as the simulated demo run here; only the clock
//! and the transport differ. The plant integrates at 10 kHz and catches up
//! with the wall clock before every wait, so a drive answers a SYNC with
//! the plant's state at the time it arrived.

use crate::discover::MatedPort;
use crate::drive::DriveNode;
use crate::{Controller, ControllerConfig, Error, Plant, Reaction};
use mrr_canopen::CanFrame;
use mrr_canopen::cob;
use mrr_canopen::transport::{CanBus, Received};
use mrr_control::Sinusoid;
use mrr_dynamics::Reading;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

fn transport<E: std::error::Error + Send + Sync + 'static>(e: E) -> Error {
    Error::Transport(Box::new(e))
}

/// Settings of [`emulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct EmulateConfig {
    /// Assembly id: one drive per joint.
    pub assembly: String,
    /// Node id of each joint's drive, in chain order (default 1..=n).
    pub nodes: Option<Vec<u8>>,
    /// Stop after this many seconds; `None`: until `stop`.
    pub duration: Option<f64>,
    /// Seed of the plant's sensor noise.
    pub seed: u64,
    /// SYNCs without a fresh command after which a drive quick-stops itself.
    pub watchdog_cycles: u32,
    /// Boot every drive without a node id (0xFF): LSS only until a master
    /// configures it (CiA 305). `nodes` is then not used.
    pub unconfigured: bool,
    /// Each joint's drive's serial number, in chain order (default
    /// [`SERIAL_BASE`](crate::identity::SERIAL_BASE) + the joint's index).
    pub serials: Option<Vec<u32>>,
    /// End once every drive has been sent an NMT reset node (a
    /// controller's last word, `mrr control run`'s): the emulation lasts
    /// one controller's run.
    pub exit_on_reset: bool,
}

/// Why an emulation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ended {
    /// Its duration passed.
    Duration,
    /// It was asked to stop.
    Stopped,
    /// The bus went away (the server closed the connection).
    BusClosed,
    /// Every drive was reset by NMT (with `exit_on_reset`).
    NmtReset,
}

impl EmulateConfig {
    /// The node ids for `n` joints: given, or 1..=n; each 1 to 127, once.
    pub fn node_ids(&self, n: usize) -> Result<Vec<u8>, Error> {
        let nodes: Vec<u8> = self
            .nodes
            .clone()
            .unwrap_or_else(|| (1..=n.min(127) as u8).collect());
        if nodes.len() != n || nodes.iter().any(|&id| !(1..=127).contains(&id)) {
            return Err(Error::Config {
                name: "nodes",
                why: format!("{} node ids for {n} joints, each 1 to 127", nodes.len()),
            });
        }
        let mut seen = [false; 128];
        for &id in &nodes {
            if std::mem::replace(&mut seen[usize::from(id)], true) {
                return Err(Error::Config {
                    name: "nodes",
                    why: format!("node id {id} given twice"),
                });
            }
        }
        Ok(nodes)
    }

    /// The serial numbers for `n` joints: given (one per joint), or derived
    /// from the joint's index.
    pub fn serials(&self, n: usize) -> Result<Vec<u32>, Error> {
        match &self.serials {
            Some(s) if s.len() != n => Err(Error::Config {
                name: "serials",
                why: format!("{} serial numbers for {n} joints", s.len()),
            }),
            Some(s) => Ok(s.clone()),
            None => Ok((0..n as u32)
                .map(|i| crate::identity::SERIAL_BASE + i)
                .collect()),
        }
    }

    /// Check the settings against the catalog before any bus is opened.
    pub fn check(&self, catalog: &mrr_catalog::Catalog) -> Result<(), Error> {
        let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(catalog, &self.assembly)?)?;
        mrr_dynamics::flex_joints(&model, catalog)?;
        self.serials(model.dof())?;
        self.node_ids(model.dof()).map(|_| ())
    }
}

/// What an emulation saw.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmulateReport {
    /// Assembly id.
    pub assembly: String,
    /// Node ids, in chain order, at the end (255: still unconfigured).
    pub nodes: Vec<u8>,
    /// Each drive's identity (its LSS address), in chain order.
    pub identities: Vec<DriveIdentity>,
    /// Wall-clock seconds run.
    pub seconds: f64,
    /// Plant steps integrated.
    pub plant_steps: u64,
    /// Longest this process woke past the end of an idle wait (how long
    /// the machine left it unscheduled), ms.
    pub max_lag_ms: f64,
    /// Frames received, sent.
    pub frames: (u64, u64),
    /// Frames the drives could not use.
    pub bad_frames: u64,
    /// Commands the drives refused as older than one cycle.
    pub stale_refused: u64,
    /// Each drive's CiA 402 state at the end.
    pub final_states: Vec<String>,
    /// Link angles at the end, rad.
    pub final_q: Vec<f64>,
    /// Why it ended.
    pub ended: Ended,
}

/// One drive's identity object, as an emulation reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DriveIdentity {
    /// The catalog joint module the product code names.
    pub module: String,
    /// Vendor id.
    pub vendor_id: u32,
    /// Product code.
    pub product_code: u32,
    /// Revision number.
    pub revision: u32,
    /// Serial number.
    pub serial: u32,
}

/// Run one emulated drive per joint of `cfg.assembly`, around its plant,
/// on `bus`, until the duration has passed or `stop` is set.
pub fn emulate<B: CanBus>(
    catalog: &mrr_catalog::Catalog,
    bus: &mut B,
    cfg: &EmulateConfig,
    stop: &AtomicBool,
) -> Result<EmulateReport, Error> {
    let Plant {
        model,
        sim,
        rated,
        cpr,
        ..
    } = Plant::build(catalog, &cfg.assembly, cfg.seed)?;
    let n = model.dof();
    let nodes = cfg.node_ids(n)?;
    let serials = cfg.serials(n)?;
    let identities = identities(&model, &serials);
    let mates =
        crate::discover::mates_of(&mrr_assembly::resolve(catalog, &cfg.assembly)?, &serials);
    let drives = drive_nodes(cfg, &nodes, &rated, cpr, &identities, &mates);
    let mut em = Emulation {
        dt: sim.dt(),
        sim,
        drives,
        reading: Reading::new(n),
        theta: vec![0.0; n],
        tau: vec![0.0; n],
        plant_t: 0.0,
        steps: 0,
    };
    let start = Instant::now();
    let mut traffic = Traffic::default();
    let ended = serve(bus, &mut em, cfg, stop, start, &mut traffic)?;
    let drives = &em.drives;
    Ok(EmulateReport {
        assembly: cfg.assembly.clone(),
        nodes: drives.iter().map(|d| d.node).collect(),
        identities,
        seconds: start.elapsed().as_secs_f64(),
        plant_steps: em.steps,
        max_lag_ms: traffic.max_lag * 1e3,
        frames: (traffic.frames_in, traffic.frames_out),
        bad_frames: traffic.bus_bad + drives.iter().map(DriveNode::bad_frames).sum::<u64>(),
        stale_refused: drives.iter().map(DriveNode::stale_commands).sum(),
        final_states: drives
            .iter()
            .map(|d| format!("{:?}", d.cia402.state()))
            .collect(),
        final_q: em.sim.q().to_vec(),
        ended,
    })
}

/// Each drive's identity object, from its joint module and serial.
fn identities(model: &mrr_kinematics::Model, serials: &[u32]) -> Vec<DriveIdentity> {
    (0..model.dof())
        .map(|i| {
            let module = model.joints[i].module.clone();
            let a = crate::identity::identity(&module, serials[i]);
            DriveIdentity {
                module,
                vendor_id: a.vendor,
                product_code: a.product,
                revision: a.revision,
                serial: a.serial,
            }
        })
        .collect()
}

/// One drive per joint: its node id, rated torque, encoder, watchdog,
/// identity and mated ports, unconfigured when `cfg` asks.
fn drive_nodes(
    cfg: &EmulateConfig,
    nodes: &[u8],
    rated: &[f64],
    cpr: u32,
    identities: &[DriveIdentity],
    mates: &[(MatedPort, MatedPort)],
) -> Vec<DriveNode> {
    (0..identities.len())
        .map(|i| {
            let id = &identities[i];
            let d = DriveNode::new(nodes[i], rated[i], cpr)
                .with_missed_limit(cfg.watchdog_cycles)
                .with_identity(crate::identity::identity(&id.module, id.serial))
                .with_mates(mates[i]);
            if cfg.unconfigured {
                d.unconfigured()
            } else {
                d
            }
        })
        .collect()
}

/// The frames an emulation passed, and how late the bus woke it.
#[derive(Debug, Default)]
struct Traffic {
    frames_in: u64,
    frames_out: u64,
    bus_bad: u64,
    /// The latest a timed-out wait returned past its deadline, s.
    max_lag: f64,
}

/// The emulation's loop on `bus` from `start`: the plant and the drives
/// advanced, their frames sent, the next frame waited for, until the
/// duration, `stop`, a reset of every drive (when asked) or the bus ends.
fn serve<B: CanBus>(
    bus: &mut B,
    em: &mut Emulation,
    cfg: &EmulateConfig,
    stop: &AtomicBool,
    start: Instant,
    traffic: &mut Traffic,
) -> Result<Ended, Error> {
    let mut out: Vec<CanFrame> = Vec::with_capacity(16);
    let ended = loop {
        let now = start.elapsed().as_secs_f64();
        if stop.load(Ordering::Relaxed) {
            break Ended::Stopped;
        }
        if cfg.duration.is_some_and(|d| now >= d) {
            break Ended::Duration;
        }
        if cfg.exit_on_reset && em.drives.iter().all(|d| d.resets() > 0) {
            break Ended::NmtReset;
        }
        em.advance(now, &mut out);
        merge_lss_answers(&mut out);
        let mut closed = false;
        for f in out.drain(..) {
            match bus.send(&f) {
                Ok(()) => traffic.frames_out += 1,
                Err(e) if is_closed(&e) => closed = true,
                Err(e) => return Err(transport(e)),
            }
        }
        if closed {
            break Ended::BusClosed;
        }
        // Block for the next frame, at most a millisecond (the drives'
        // timers are caught up on waking; a heartbeat leaves at most that
        // late). Waking every plant step would cost a core's third in
        // wake-ups alone, which a busy machine does not give.
        let asked = start.elapsed().as_secs_f64() + IDLE_WAKE_S;
        match bus.recv(Duration::from_secs_f64(IDLE_WAKE_S)) {
            Ok(Received::Frame(f)) => {
                traffic.frames_in += 1;
                em.receive(&f, start.elapsed().as_secs_f64(), &mut out);
            }
            Ok(Received::Bad(_)) => traffic.bus_bad += 1,
            Ok(Received::Timeout) => {
                traffic.max_lag = f64::max(traffic.max_lag, start.elapsed().as_secs_f64() - asked);
            }
            Err(e) if is_closed(&e) => break Ended::BusClosed,
            Err(e) => return Err(transport(e)),
        }
    };
    Ok(ended)
}

/// Whether a transport error is the bus going away: an I/O error of a
/// closed connection (end of file, reset, broken pipe) anywhere in its
/// chain of causes.
fn is_closed(e: &(dyn std::error::Error + 'static)) -> bool {
    use std::io::ErrorKind as K;
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cause {
        if let Some(io) = c.downcast_ref::<std::io::Error>()
            && matches!(
                io.kind(),
                K::UnexpectedEof | K::ConnectionReset | K::ConnectionAborted | K::BrokenPipe
            )
        {
            return true;
        }
        cause = c.source();
    }
    false
}

/// The plant and the drives of [`emulate`], in plant time.
struct Emulation {
    sim: mrr_dynamics::Simulator,
    drives: Vec<DriveNode>,
    dt: f64,
    reading: Reading,
    theta: Vec<f64>,
    tau: Vec<f64>,
    plant_t: f64,
    steps: u64,
}

impl Emulation {
    /// The plant and the drives' timers (heartbeat, SYNC loss, watchdog) in
    /// plant time up to `now`: exact whenever this process runs, so it need
    /// not wake for every plant step.
    fn advance(&mut self, now: f64, out: &mut Vec<CanFrame>) {
        while self.plant_t + self.dt <= now {
            for d in &mut self.drives {
                d.tick(self.plant_t, out);
            }
            for (t, d) in self.tau.iter_mut().zip(self.drives.iter()) {
                *t = d.applied_torque();
            }
            self.sim.set_motor_torque(&self.tau);
            self.sim.step();
            self.plant_t += self.dt;
            self.steps += 1;
        }
    }

    /// A frame at `now`: the plant first catches up, then every drive
    /// senses it as it is and handles the frame.
    fn receive(&mut self, f: &CanFrame, now: f64, out: &mut Vec<CanFrame>) {
        self.advance(now, out);
        self.sim.read(&mut self.reading);
        for (th, c) in self.theta.iter_mut().zip(&self.reading.motor_counts) {
            *th = self.sim.motor_angle_of(*c);
        }
        for (i, d) in self.drives.iter_mut().enumerate() {
            d.receive(f, now, (self.theta[i], self.sim.q()[i]), out);
        }
    }
}

/// Identical LSS answers sent at once by several drives are one frame on
/// a CAN bus (same identifier, same data: no arbitration is lost, the bits
/// are the same): keep the first of each, as the wire would. Fastscan
/// relies on it: every slave whose address matches answers the same
/// "identify slave".
pub(crate) fn merge_lss_answers(out: &mut Vec<CanFrame>) {
    use embedded_can::Frame as _;
    let lss = u32::from(mrr_canopen::lss::SLAVE_TO_MASTER);
    let mut k = 0;
    while k < out.len() {
        let f = out[k];
        let dup = f.raw_id() == lss
            && out[..k]
                .iter()
                .any(|g| g.raw_id() == lss && g.data() == f.data());
        if dup {
            out.remove(k);
        } else {
            k += 1;
        }
    }
}

/// The longest a drive emulation waits idle for a frame, s.
const IDLE_WAKE_S: f64 = 1e-3;

/// The wall-clock controller's feedback watchdog, s: over the process
/// stalls of up to about 15 ms measured on a quiet 2-core machine
/// (docs/benchmarks.md), short enough that a lost drive is caught within a
/// few tens of cycles.
pub const WATCHDOG_S: f64 = 0.05;

/// The heartbeat consumer timeout of the wall-clock controller, s: ten
/// heartbeats of the drives' 0.1 s.
pub const HEARTBEAT_TIMEOUT_S: f64 = 1.0;

/// The drives' default for SYNCs without a fresh command before a quick
/// stop, in wall-clock runs.
pub const DRIVE_WATCHDOG_CYCLES: u32 = 50;

/// Cycle-time statistics of the SYNCs the controller sent, microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Jitter {
    /// The nominal period.
    pub period: f64,
    /// Intervals measured.
    pub intervals: u64,
    /// Mean interval.
    pub mean: f64,
    /// Standard deviation of the interval.
    pub std: f64,
    /// Shortest.
    pub min: f64,
    /// Longest.
    pub max: f64,
    /// 99th percentile of |interval - period|.
    pub p99_abs_dev: f64,
}

impl Jitter {
    /// Statistics of the intervals between `instants` (s), against `period` (s).
    pub fn of(instants: &[f64], period: f64) -> Jitter {
        let d: Vec<f64> = instants.windows(2).map(|w| (w[1] - w[0]) * 1e6).collect();
        let k = d.len().max(1) as f64;
        let mean = d.iter().sum::<f64>() / k;
        let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / k;
        let mut dev: Vec<f64> = d.iter().map(|x| (x - period * 1e6).abs()).collect();
        dev.sort_by(f64::total_cmp);
        let p99 = dev
            .get(((dev.len() as f64 * 0.99).ceil() as usize).saturating_sub(1))
            .copied()
            .unwrap_or(0.0);
        Jitter {
            period: period * 1e6,
            intervals: d.len() as u64,
            mean,
            std: var.sqrt(),
            min: if d.is_empty() {
                0.0
            } else {
                d.iter().copied().fold(f64::INFINITY, f64::min)
            },
            max: d.iter().copied().fold(0.0, f64::max),
            p99_abs_dev: p99,
        }
    }
}

/// One joint as the controller measured it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlJoint {
    /// Node id.
    pub node: u8,
    /// Rated torque read from the drive
    /// ([`MOTOR_RATED_TORQUE`](mrr_canopen::od::entries::MOTOR_RATED_TORQUE)), N m.
    pub rated_torque_nm: f64,
    /// Encoder counts per motor revolution read from the drive
    /// ([`POSITION_ENCODER_RESOLUTION`](mrr_canopen::od::entries::POSITION_ENCODER_RESOLUTION)).
    pub counts_per_rev: f64,
    /// Mean squared tracking error, measured, deg^2; `None` when no
    /// control cycle ran (see `mse_missing`).
    pub mse_deg2: Option<f64>,
    /// Largest |tracking error|, measured, deg; `None` likewise.
    pub max_error_deg: Option<f64>,
    /// Why there is no MSE.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mse_missing: Option<&'static str>,
    /// The largest error measured relative to the joint's tube
    /// ([`Controller::tube_ratio`]); `None`: no tube supervised.
    pub tube_ratio: Option<f64>,
    /// The state it started from: its link angle when operation began,
    /// rad, as the drive's encoders read it ([`Controller::start_angles`]);
    /// `None` when it never ran.
    pub start_rad: Option<f64>,
}

/// What a controller run saw.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlReport {
    /// SYNC rate, Hz.
    pub rate_hz: f64,
    /// Wall-clock seconds run.
    pub seconds: f64,
    /// When operation began, s (`None`: it never did).
    pub boot_s: Option<f64>,
    /// Control cycles run in operation.
    pub cycles: u64,
    /// Cycles whose feedback was incomplete at the compute instant.
    pub deadline_misses: u64,
    /// Cycles dropped because the controller was not scheduled in time
    /// for their SYNC (late by more than half a period): the grid restarts
    /// instead of bursting SYNCs no drive could answer; and cycles whose
    /// compute the next SYNC overtook (a stall between the two).
    pub skipped_cycles: u64,
    /// SYNC interval statistics over the whole run, us.
    pub cycle_time_us: Jitter,
    /// The first reaction, if any.
    pub reaction: Option<Reaction>,
    /// Every reaction.
    pub reactions: Vec<Reaction>,
    /// Frames received and ignored.
    pub bad_frames: u64,
    /// Per joint.
    pub joints: Vec<ControlJoint>,
}

/// A controller run's trajectories and rate refused where they do not fit
/// the joints or the bus.
fn control_config_ok(cfg: &ControllerConfig, trajectory: &[Sinusoid]) -> Result<(), Error> {
    let n = cfg.joints.len();
    if trajectory.len() != n || n == 0 || n > 127 {
        return Err(Error::Config {
            name: "trajectory",
            why: format!(
                "{} trajectories for {n} joints (1 to 127)",
                trajectory.len()
            ),
        });
    }
    if !(cfg.rate_hz.is_finite() && cfg.rate_hz > 0.0 && cfg.rate_hz <= 5000.0) {
        return Err(Error::Config {
            name: "rate_hz",
            why: format!("{} must be in (0, 5000] Hz", cfg.rate_hz),
        });
    }
    Ok(())
}

/// What the controller run from `start` saw, its SYNCs sent at `syncs`.
fn control_report(
    ctl: &Controller,
    cfg: &ControllerConfig,
    start: Instant,
    syncs: &[f64],
) -> ControlReport {
    let tracking = ctl.tracking();
    let tube = ctl.tube_ratio();
    let origin = ctl.start_angles();
    ControlReport {
        rate_hz: cfg.rate_hz,
        seconds: start.elapsed().as_secs_f64(),
        boot_s: ctl.boot_time(),
        cycles: ctl.cycles(),
        deadline_misses: ctl.deadline_misses(),
        skipped_cycles: ctl.skipped_cycles(),
        cycle_time_us: Jitter::of(syncs, 1.0 / cfg.rate_hz),
        reaction: ctl.reaction(),
        reactions: ctl.reactions().to_vec(),
        bad_frames: ctl.bad_frames(),
        joints: ctl
            .drive_data()
            .into_iter()
            .zip(tracking)
            .enumerate()
            .map(|(i, ((rated, cpr), (mse, max)))| ControlJoint {
                node: i as u8 + 1,
                rated_torque_nm: rated,
                counts_per_rev: cpr,
                mse_deg2: mse,
                max_error_deg: max,
                mse_missing: mse.is_none().then_some(crate::demo::NO_CYCLES),
                tube_ratio: tube[i],
                start_rad: origin[i],
            })
            .collect(),
    }
}

/// Run the controller node on `bus` for `duration` s (or until `stop`):
/// boot the drives, then SYNC at the rate and follow `trajectory` (one per
/// joint, about where each joint stands when operation begins).
pub fn control<B: CanBus>(
    bus: &mut B,
    cfg: &ControllerConfig,
    trajectory: &[Sinusoid],
    duration: f64,
    stop: &AtomicBool,
) -> Result<ControlReport, Error> {
    let n = cfg.joints.len();
    control_config_ok(cfg, trajectory)?;
    let mut ctl = Controller::new(cfg);
    let mut out: Vec<CanFrame> = Vec::with_capacity(2 * n + 2);
    let mut syncs: Vec<f64> = Vec::with_capacity((duration * cfg.rate_hz) as usize + 16);
    let start = Instant::now();
    loop {
        let now = start.elapsed().as_secs_f64();
        if now >= duration || stop.load(Ordering::Relaxed) {
            break;
        }
        ctl.tick(now, trajectory, &mut out);
        for f in out.drain(..) {
            if f.raw_id() == cob::SYNC {
                syncs.push(start.elapsed().as_secs_f64());
            }
            bus.send(&f).map_err(transport)?;
        }
        let until = ctl.next_event().min(duration);
        let wait = (until - start.elapsed().as_secs_f64()).clamp(10e-6, 1e-3);
        match bus.recv(Duration::from_secs_f64(wait)).map_err(transport)? {
            Received::Frame(f) => ctl.receive(&f, start.elapsed().as_secs_f64()),
            // Counted with the controller's own bad frames below.
            Received::Bad(_) => ctl.receive_bad(),
            Received::Timeout => {}
        }
    }
    // The controller's last word: reset every node, so the drives are left
    // as they boot (power stage off, no torque, pre-operational) and the
    // next controller starts them from that state.
    let reset = mrr_canopen::Message::Nmt {
        command: mrr_canopen::NmtCommand::ResetNode,
        node: 0,
    }
    .encode();
    // A bus that has closed has no node left to reset, and the run's
    // report is still what it saw.
    match bus.send(&reset) {
        Err(e) if !is_closed(&e) => return Err(transport(e)),
        _ => {}
    }
    Ok(control_report(&ctl, cfg, start, &syncs))
}
