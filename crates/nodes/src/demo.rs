//! `demo`: the closed loop in virtual time. The plant steps at 10 kHz and
//! the simulated bus runs in 10 us slices between, so replies queue within
//! 10 us of being made; an outside monitor of the bus counts any torque
//! applied from a stale command.

use crate::{
    ControlledJoint, Controller, ControllerConfig, DemoFault, DriveNode, Error, Plant, Reaction,
};
use mrr_canopen::CanFrame;
use mrr_canopen::bus::{Delivery, SimBus};
use mrr_control::{PidGains, Sinusoid, Trajectory};
use mrr_dynamics::{Reading, Simulator};
use mrr_kinematics::Model;
use serde::Serialize;

/// Demo settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoConfig {
    /// Assembly.
    pub assembly: String,
    /// Control (SYNC) rate, Hz.
    pub rate_hz: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Bit rate, bit/s.
    pub bitrate: f64,
    /// Seed of sensor noise and bus faults.
    pub seed: u64,
    /// Faults to inject.
    pub faults: Vec<DemoFault>,
    /// Cycles of missing feedback before the watchdog quick-stops.
    pub watchdog_cycles: u32,
    /// Heartbeat consumer timeout, s.
    pub heartbeat_timeout: f64,
    /// Amplitude and period of the sinusoid every joint follows about its start.
    pub trajectory: (f64, f64),
    /// PID gains (link side, N m per rad) of every joint.
    pub pid: PidGains,
    /// Per-joint gains instead of `pid` (e.g. from
    /// [`ControllerConfig::from_bounds`]).
    pub pid_per_joint: Option<Vec<PidGains>>,
    /// Run the robust law on every joint with these bounds and parameters
    /// (one per joint) instead of the PID; the drives then also report
    /// their link encoder.
    pub robust: Option<Vec<(mrr_control::JointBounds, mrr_control::RobustParams)>>,
    /// The compensation term [`robust_for`] gives the robust law.
    pub delta_f: mrr_control::DeltaF,
    /// Seconds after a reaction to try a fault reset and enable again, once
    /// every drive answers and heartbeats are fresh; `None`: stay stopped.
    pub fault_reset: Option<f64>,
    /// The largest tracking error, deg (`supervision.max_error_deg`).
    pub max_error_deg: f64,
    /// The following-error window, deg, and its time-out, s.
    pub following_error: (f64, f64),
    /// The error tube the controller supervises on each joint (one per
    /// joint); `None`: no tube.
    pub tube: Option<Vec<mrr_control::Tube>>,
}

impl DemoConfig {
    /// The controller node's settings for drives of these joints.
    pub fn controller(&self, joints: &[mrr_dynamics::FlexJoint]) -> ControllerConfig {
        ControllerConfig {
            rate_hz: self.rate_hz,
            watchdog_cycles: self.watchdog_cycles,
            heartbeat_timeout: self.heartbeat_timeout,
            fault_reset: self.fault_reset,
            sdo_timeout: crate::controller::SDO_TIMEOUT,
            max_error_deg: self.max_error_deg,
            following_error: self.following_error,
            joints: joints
                .iter()
                .enumerate()
                .map(|(i, j)| ControlledJoint {
                    ratio: j.ratio,
                    torque_limit: j.peak_torque,
                    pid: self
                        .pid_per_joint
                        .as_ref()
                        .and_then(|g| g.get(i).copied())
                        .unwrap_or(self.pid),
                    robust: self
                        .robust
                        .as_ref()
                        .and_then(|r| r.get(i).cloned())
                        .map(Box::new),
                    range: None,
                    tube: self.tube.as_ref().and_then(|t| t.get(i).copied()),
                })
                .collect(),
        }
    }

    /// The demo of the controller a bounds file configures: its assembly,
    /// rate, trajectory, law, per-joint gains and supervision; the rest
    /// (duration, bit rate, seed, faults) as [`DemoConfig::new`].
    /// Refused: a file with an out-of-range value, every one named.
    pub fn from_file(file: &mrr_control::BoundsFile) -> Result<DemoConfig, Error> {
        let sine = file.checked_trajectory().map_err(|why| Error::Config {
            name: "bounds",
            why,
        })?;
        let c = &file.controller;
        let s = &c.supervision;
        let robust = c.law == mrr_control::LawKind::Robust;
        Ok(DemoConfig {
            rate_hz: c.rate_hz,
            watchdog_cycles: s.watchdog_cycles(c.rate_hz),
            heartbeat_timeout: s.heartbeat_timeout_s,
            fault_reset: s.fault_reset_s,
            max_error_deg: s.max_error_deg,
            following_error: (s.following_error_deg, s.following_error_timeout_s),
            trajectory: (sine.amplitude_deg.to_radians(), sine.period),
            pid_per_joint: Some(c.pid.clone()),
            robust: robust.then(|| file.joints.iter().cloned().zip(c.robust.clone()).collect()),
            tube: file
                .joints
                .iter()
                .any(|b| b.tube != mrr_control::Tube::NONE)
                .then(|| file.joints.iter().map(|b| b.tube).collect()),
            ..DemoConfig::new(&file.assembly)
        })
    }

    /// 1 kHz at 1 Mbit/s for 2 s, 0.2 rad over 2 s, watchdog 3 cycles, heartbeat timeout 0.35 s.
    pub fn new(assembly: &str) -> Self {
        DemoConfig {
            assembly: assembly.into(),
            rate_hz: 1000.0,
            duration: 2.0,
            bitrate: 1e6,
            seed: 0,
            faults: Vec::new(),
            watchdog_cycles: 3,
            heartbeat_timeout: 0.35,
            trajectory: (0.2, 2.0),
            pid: PidGains {
                kp: 2000.0,
                ki: 500.0,
                kd: 200.0,
                tf: 0.005,
            },
            fault_reset: None,
            max_error_deg: mrr_control::MAX_ERROR_DEG,
            following_error: mrr_control::FOLLOWING_ERROR,
            pid_per_joint: None,
            robust: None,
            delta_f: mrr_control::DeltaF::AsPrinted,
            tube: None,
        }
    }
}

/// Latency statistics, microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Latency {
    /// Mean queue-to-delivery latency.
    pub mean: f64,
    /// Largest.
    pub max: f64,
}

/// One joint's tracking.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointResult {
    /// Joint instance.
    pub joint: String,
    /// Mean squared error while running, deg^2; `None` when the loop never
    /// ran (see `mse_missing`).
    pub mse_deg2: Option<f64>,
    /// Why there is no MSE.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mse_missing: Option<&'static str>,
    /// Largest |applied motor torque| / peak torque.
    pub peak_torque_ratio: f64,
    /// The largest error the controller measured relative to the joint's
    /// tube ([`Controller::tube_ratio`]); `None`: no tube supervised.
    pub tube_ratio: Option<f64>,
    /// The largest |error| the controller measured: position (rad),
    /// velocity (rad/s), acceleration (rad/s^2) ([`Controller::excursion`]).
    pub excursion: [f64; 3],
}

/// What a demo measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemoResult {
    /// SYNC rate, Hz.
    pub rate_hz: f64,
    /// Control cycles run (after boot).
    pub cycles: u64,
    /// Cycles whose feedback was incomplete at the compute instant.
    pub deadline_misses: u64,
    /// Bus load over the run.
    pub bus_load: f64,
    /// Bus latency.
    pub latency_us: Latency,
    /// Time the boot (SDO configuration, start, enable) took, s.
    pub boot_s: f64,
    /// Per joint.
    pub joints: Vec<JointResult>,
    /// Faults injected, described.
    pub faults: Vec<String>,
    /// The watchdog's first reaction, if any.
    pub reaction: Option<Reaction>,
    /// Every reaction, in order (more than one only with fault resets).
    pub reactions: Vec<Reaction>,
    /// When each fault reset put the drives back into the enable sequence, s.
    pub recovered_at: Vec<f64>,
    /// Commands the drives refused at a SYNC as older than one cycle (a SYNC
    /// between was lost).
    pub stale_refused: u64,
    /// SYNCs at which a drive applied a torque from a command older than one
    /// cycle, or plant steps with a torque held 1.5 cycles past the last
    /// SYNC, as an outside monitor of the bus sees them. Always 0.
    pub stale_applied: u64,
    /// Frames received and ignored as bad, by the controller and the drives.
    pub bad_frames: u64,
    /// Frames delivered, lost, corrupted.
    pub frames: (u64, u64, u64),
    /// Each drive's CiA 402 state at the end.
    pub final_states: Vec<String>,
}

/// The robust law's bounds and parameters for every joint of a demo: the
/// bounds of its assembly for its trajectory (payloads up to 13.6 kg), the
/// default parameters ([`mrr_control::RobustParams::initial`]).
pub fn robust_for(
    catalog: &mrr_catalog::Catalog,
    cfg: &DemoConfig,
) -> Result<Vec<(mrr_control::JointBounds, mrr_control::RobustParams)>, Error> {
    let model = Model::new(&mrr_assembly::resolve(catalog, &cfg.assembly)?)?;
    let (a, t) = cfg.trajectory;
    let bounds = mrr_control::joint_bounds(
        &model,
        catalog,
        &mrr_control::Config::for_sinusoid(model.dof(), a, t),
    )?;
    let noise = crate::drive_velocity_noise(cfg.rate_hz);
    Ok(bounds
        .into_iter()
        .map(|b| {
            let p = mrr_control::RobustParams::initial(&b, &noise);
            (
                b,
                mrr_control::RobustParams {
                    delta_f: cfg.delta_f,
                    ..p
                },
            )
        })
        .collect())
}

/// Why a run has no tracking figures.
pub const NO_CYCLES: &str = "no control cycle ran: the drives never reached operation";

/// The bus node that sends injected frames.
const INJECTOR: usize = 127;

/// Refuse settings the loop cannot run.
fn check(cfg: &DemoConfig) -> Result<(), Error> {
    for (name, v) in [
        ("rate_hz", cfg.rate_hz),
        ("duration", cfg.duration),
        ("bitrate", cfg.bitrate),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::Config {
                name,
                why: format!("{v} must be positive"),
            });
        }
    }
    if cfg.rate_hz > 5000.0 {
        return Err(Error::Config {
            name: "rate_hz",
            why: "at most 5 kHz: the plant runs at 10 kHz".into(),
        });
    }
    Ok(())
}

/// Refuse a fault that can never fire: a node that is not on the bus, or
/// a time at or after the end of the run.
fn check_faults(cfg: &DemoConfig, drives: usize) -> Result<(), Error> {
    for f in &cfg.faults {
        let (node, at) = f.node_and_time();
        if let Some(node) = node.filter(|&k| k == 0 || k > drives) {
            return Err(Error::Config {
                name: "faults",
                why: format!("`{f}` names node {node}, but the bus has drives 1 to {drives}"),
            });
        }
        if at.is_some_and(|t| t >= cfg.duration) {
            return Err(Error::Config {
                name: "faults",
                why: format!(
                    "`{f}` fires at or after the end of the {} s run: it would never happen",
                    cfg.duration
                ),
            });
        }
    }
    Ok(())
}

/// The independent monitor of stale torques: a torque applied at a SYNC
/// must come from a command the controller sent within the last period,
/// and a torque held with no SYNC for 1.5 periods is stale too.
struct StaleMonitor {
    period: f64,
    last_cmd: Vec<f64>,
    last_sync: Vec<f64>,
    applied: u64,
}

impl StaleMonitor {
    fn new(n: usize, period: f64) -> Self {
        StaleMonitor {
            period,
            last_cmd: vec![f64::NEG_INFINITY; n],
            last_sync: vec![f64::NEG_INFINITY; n],
            applied: 0,
        }
    }

    /// A frame from the controller (`d.from == 0`) seen by drive `i`.
    fn saw(&mut self, i: usize, drive: &DriveNode, d: &Delivery) {
        if d.from != 0 {
            return;
        }
        let id = d.frame.raw_id();
        if id == mrr_canopen::cob::RPDO[0] + u32::from(drive.node) {
            self.last_cmd[i] = d.delivered;
        }
        if id == mrr_canopen::cob::SYNC {
            self.last_sync[i] = d.delivered;
            if drive.applied_torque() != 0.0 && d.delivered - self.last_cmd[i] > self.period + 1e-9
            {
                self.applied += 1;
            }
        }
    }

    /// After the plant step at `t`: a torque held 1.5 periods past the last
    /// SYNC (plus a plant step, the drive's clock).
    fn held(&mut self, drives: &[DriveNode], t: f64, dt: f64) {
        for (i, d) in drives.iter().enumerate() {
            if d.applied_torque() != 0.0
                && t + dt - self.last_sync[i] > 1.5 * self.period + dt + 1e-9
            {
                self.applied += 1;
            }
        }
    }
}

/// The nodes and the bus of a demo, and what it measures.
struct Loop<'c> {
    cfg: &'c DemoConfig,
    drives: Vec<DriveNode>,
    ctl: Controller,
    bus: SimBus,
    outbox: Vec<(usize, CanFrame)>,
    /// Scratch: one node's frames of a tick, and the bus's deliveries.
    scratch: Vec<CanFrame>,
    delivered: Vec<Delivery>,
    triggered: Vec<bool>,
    monitor: StaleMonitor,
    /// Per joint: squared tracking error sum (deg^2), peak torque ratio.
    se: Vec<f64>,
    peak: Vec<f64>,
    samples: u64,
}

impl Loop<'_> {
    /// Fire the node faults whose time has come.
    fn fire_faults(&mut self, t: f64) {
        for (k, f) in self.cfg.faults.iter().enumerate() {
            if self.triggered[k] {
                continue;
            }
            match *f {
                DemoFault::DriveFault { node, at } if t >= at => {
                    self.triggered[k] = true;
                    let mut out = Vec::new();
                    if let Some(d) = self.drives.get_mut(usize::from(node).wrapping_sub(1)) {
                        d.fail(&mut out);
                    }
                    self.outbox
                        .extend(out.into_iter().map(|fr| (usize::from(node), fr)));
                }
                DemoFault::Inject { frame, at } if t >= at => {
                    self.triggered[k] = true;
                    self.outbox.push((INJECTOR, frame));
                }
                DemoFault::NodeLost { node, at } if t >= at => {
                    self.triggered[k] = true;
                    if let Some(d) = self.drives.get_mut(usize::from(node).wrapping_sub(1)) {
                        d.go_silent();
                    }
                }
                _ => {}
            }
        }
    }

    /// Every node's tick at `t`, their frames into the outbox.
    fn tick_nodes(&mut self, t: f64, traj: &[Sinusoid]) {
        self.ctl.tick(t, traj, &mut self.scratch);
        self.outbox.extend(self.scratch.drain(..).map(|f| (0, f)));
        for d in &mut self.drives {
            d.tick(t, &mut self.scratch);
            let node = usize::from(d.node);
            self.outbox
                .extend(self.scratch.drain(..).map(|f| (node, f)));
        }
    }

    /// The bus over one plant step in 10 slices, so replies queue close to
    /// when they are made; the drives sense `(theta, link)`.
    fn run_bus(&mut self, t: f64, dt: f64, theta: &[f64], link: &[f64]) {
        for slice in 1..=10 {
            for (from, f) in self.outbox.drain(..) {
                self.bus.send(from, f);
            }
            let until = t + dt * f64::from(slice) / 10.0;
            let delivered = &mut self.delivered;
            self.bus.run_until(until, |d| delivered.push(*d));
            for d in self.delivered.drain(..) {
                if d.from != 0 {
                    self.ctl.receive(&d.frame, d.delivered);
                }
                for (i, node) in self.drives.iter_mut().enumerate() {
                    if d.from != usize::from(node.node) {
                        node.receive(
                            &d.frame,
                            d.delivered,
                            (theta[i], link[i]),
                            &mut self.scratch,
                        );
                        let from = usize::from(node.node);
                        self.outbox
                            .extend(self.scratch.drain(..).map(|f| (from, f)));
                    }
                    self.monitor.saw(i, node, &d);
                }
            }
        }
    }

    /// Tracking while the controller runs: the true link angle against
    /// the desired one, and the applied torque against the peak.
    fn track(&mut self, sim: &Simulator, traj: &[Sinusoid], peak_torque: &[f64], t: f64) {
        if !self.ctl.running() {
            return;
        }
        self.samples += 1;
        for i in 0..self.se.len() {
            let e = traj[i].sample(t)[0] - sim.q()[i];
            self.se[i] += e.to_degrees().powi(2);
            self.peak[i] = self.peak[i].max(sim.motor_torque()[i].abs() / peak_torque[i]);
        }
    }

    fn result(self, model: &Model) -> DemoResult {
        let (cfg, ctl, bus, drives) = (self.cfg, &self.ctl, &self.bus, &self.drives);
        let st = bus.stats();
        let samples = self.samples;
        let tube = ctl.tube_ratio();
        let excursion = ctl.excursion();
        DemoResult {
            rate_hz: cfg.rate_hz,
            cycles: ctl.cycles(),
            deadline_misses: ctl.deadline_misses(),
            bus_load: bus.load(),
            latency_us: Latency {
                mean: st.mean_latency() * 1e6,
                max: st.max_latency * 1e6,
            },
            boot_s: ctl.boot_time().unwrap_or(cfg.duration),
            joints: (0..self.se.len())
                .map(|i| JointResult {
                    joint: model.joints[i].name.clone(),
                    mse_deg2: (samples > 0).then(|| self.se[i] / samples as f64),
                    mse_missing: (samples == 0).then_some(NO_CYCLES),
                    peak_torque_ratio: self.peak[i],
                    tube_ratio: tube[i],
                    excursion: excursion[i],
                })
                .collect(),
            faults: cfg.faults.iter().map(ToString::to_string).collect(),
            reaction: ctl.reaction(),
            reactions: ctl.reactions().to_vec(),
            stale_refused: drives.iter().map(DriveNode::stale_commands).sum(),
            stale_applied: self.monitor.applied,
            bad_frames: ctl.bad_frames() + drives.iter().map(DriveNode::bad_frames).sum::<u64>(),
            recovered_at: ctl.recovered_at().to_vec(),
            frames: (st.delivered, st.lost, st.errors),
            final_states: drives
                .iter()
                .map(|d| format!("{:?}", d.cia402.state()))
                .collect(),
        }
    }
}

/// The link torques of the pushes active at `t`, into `tau_d`.
fn push_at(faults: &[DemoFault], t: f64, tau_d: &mut [f64]) {
    tau_d.fill(0.0);
    for f in faults {
        if let DemoFault::Push {
            node,
            at,
            until,
            torque,
        } = *f
            && (at..until).contains(&t)
            && let Some(d) = tau_d.get_mut(usize::from(node).wrapping_sub(1))
        {
            *d += torque;
        }
    }
}

/// The simulated bus, with the bus faults of `cfg` injected.
fn sim_bus(cfg: &DemoConfig) -> SimBus {
    let mut bus = SimBus::new(cfg.bitrate, cfg.seed);
    for f in &cfg.faults {
        if let DemoFault::Bus(b) = f {
            bus.inject(*b);
        }
    }
    bus
}

/// The controller's configuration, with the drives' software position
/// limits from the plant's joint ranges.
fn controller_config(
    cfg: &DemoConfig,
    joints: &[mrr_dynamics::FlexJoint],
    model: &Model,
) -> ControllerConfig {
    let mut ctl_cfg = cfg.controller(joints);
    for (j, (lo, hi)) in ctl_cfg.joints.iter_mut().zip(model.limits()) {
        j.range = Some([lo, hi]);
    }
    ctl_cfg
}

/// Each joint's sinusoid about its start angle `q0`.
fn trajectories(cfg: &DemoConfig, q0: &[f64]) -> Vec<Sinusoid> {
    q0.iter()
        .map(|q| Sinusoid {
            amplitude: cfg.trajectory.0,
            period: cfg.trajectory.1,
            offset: *q,
        })
        .collect()
}

/// Run the closed loop.
pub fn demo(catalog: &mrr_catalog::Catalog, cfg: &DemoConfig) -> Result<DemoResult, Error> {
    check(cfg)?;
    let Plant {
        model,
        joints,
        mut sim,
        rated,
        q0,
        cpr,
    } = Plant::build(catalog, &cfg.assembly, cfg.seed)?;
    let n = model.dof();
    check_faults(cfg, n)?;
    let link = cfg.robust.as_ref().map_or(0, Vec::len);
    crate::CycleLoad::of(n, link).check(cfg.rate_hz, cfg.bitrate)?;
    let bus = sim_bus(cfg);
    let ctl_cfg = controller_config(cfg, &joints, &model);
    let mut lp = Loop {
        cfg,
        drives: (0..n)
            .map(|i| {
                DriveNode::new((i + 1) as u8, rated[i], cpr).with_missed_limit(cfg.watchdog_cycles)
            })
            .collect(),
        ctl: Controller::new(&ctl_cfg),
        bus,
        outbox: Vec::new(),
        scratch: Vec::new(),
        delivered: Vec::new(),
        triggered: vec![false; cfg.faults.len()],
        monitor: StaleMonitor::new(n, 1.0 / cfg.rate_hz),
        se: vec![0.0; n],
        peak: vec![0.0; n],
        samples: 0,
    };
    let dt = sim.dt();
    let traj = trajectories(cfg, &q0);
    let peak_torque: Vec<f64> = joints.iter().map(|j| j.peak_torque).collect();
    let mut reading = Reading::new(n);
    let (mut theta, mut link, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let pushes = (cfg.faults.iter()).any(|f| matches!(f, DemoFault::Push { .. }));
    let mut tau_d = vec![0.0; n];
    let steps = (cfg.duration / dt).round() as u64;
    for step in 0..steps {
        let t = step as f64 * dt;
        lp.fire_faults(t);
        sim.read(&mut reading);
        for i in 0..n {
            theta[i] = sim.motor_angle_of(reading.motor_counts[i]);
        }
        link.copy_from_slice(sim.q());
        lp.tick_nodes(t, &traj);
        lp.run_bus(t, dt, &theta, &link);
        lp.monitor.held(&lp.drives, t, dt);
        for (t, d) in tau.iter_mut().zip(&lp.drives) {
            *t = d.applied_torque();
        }
        sim.set_motor_torque(&tau);
        if pushes {
            push_at(&cfg.faults, t, &mut tau_d);
            sim.set_disturbance(&tau_d);
        }
        lp.track(&sim, &traj, &peak_torque, t);
        sim.step();
    }
    Ok(lp.result(&model))
}
