//! The closed loop over CAN, in virtual time: one emulated CiA 402 drive per
//! joint around the coupled flexible-joint plant, a CANopen controller node
//! that boots them (SDO configuration, NMT start, CiA 402 enable), produces
//! SYNC, reads TPDOs, runs one decentralized controller per joint and sends
//! RPDOs, and a watchdog that quick-stops every drive on missing feedback, a
//! lost heartbeat, an EMCY or a drive fault. Everything is deterministic
//! for a seed.
//!
//! ```
//! let catalog = mrr_catalog::embedded().unwrap();
//! let cfg = mrr_rig::DemoConfig { duration: 0.3, ..mrr_rig::DemoConfig::new("puma") };
//! let r = mrr_rig::demo(&catalog, &cfg).unwrap();
//! assert!(r.cycles > 0 && r.reaction.is_none());
//! ```

mod controller;
mod drive;
pub mod experiment;
pub mod realtime;

pub use controller::{ControlledJoint, Controller, ControllerConfig, Reaction, ReactionKind};
pub use drive::{DriveNode, MISSED_LIMIT, Nmt};

use mrr_canopen::CanFrame;
use mrr_canopen::bus::{Fault, SimBus};
use mrr_control::{PidGains, Sinusoid, Trajectory};
use mrr_dynamics::{Reading, SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;
use serde::Serialize;

/// Why a demo could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The assembly.
    #[error(transparent)]
    Assembly(#[from] mrr_assembly::Error),
    /// The model.
    #[error(transparent)]
    Model(#[from] mrr_kinematics::Error),
    /// The drives.
    #[error(transparent)]
    Dynamics(#[from] mrr_dynamics::Error),
    /// The joint bounds.
    #[error(transparent)]
    Control(#[from] mrr_control::Error),
    /// The CAN transport failed (the connection is gone).
    #[error("CAN transport")]
    Transport(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// A setting.
    #[error("setting `{name}`: {why}")]
    Config {
        /// Setting.
        name: &'static str,
        /// Why.
        why: String,
    },
}

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DemoFault {
    /// A bus fault rule.
    Bus(Fault),
    /// A foreign node (id 127 on the bus) sends `frame` at `at`: garbage, a
    /// wrong-length PDO, a malformed SDO, an unknown COB-ID.
    Inject {
        /// The frame.
        frame: CanFrame,
        /// When, s.
        at: f64,
    },
    /// Drive `node` (1-based) faults at time `at`.
    DriveFault {
        /// Node id.
        node: u8,
        /// When, s.
        at: f64,
    },
    /// Drive `node` goes silent at `at` (unplugged).
    NodeLost {
        /// Node id.
        node: u8,
        /// When, s.
        at: f64,
    },
}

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
}

impl DemoConfig {
    /// The controller node's settings for drives of these joints.
    pub fn controller(&self, joints: &[mrr_dynamics::FlexJoint]) -> ControllerConfig {
        ControllerConfig {
            rate_hz: self.rate_hz,
            watchdog_cycles: self.watchdog_cycles,
            heartbeat_timeout: self.heartbeat_timeout,
            fault_reset: self.fault_reset,
            sdo_timeout: controller::SDO_TIMEOUT,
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
                })
                .collect(),
        }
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
            pid_per_joint: None,
            robust: None,
            delta_f: mrr_control::DeltaF::AsPrinted,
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
    /// Mean squared error while running, deg^2.
    pub mse_deg2: f64,
    /// Largest |applied motor torque| / peak torque.
    pub peak_torque_ratio: f64,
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

fn describe(f: &DemoFault) -> String {
    match f {
        DemoFault::Inject { frame, at } => {
            use embedded_can::Frame as _;
            let data: Vec<String> = frame.data().iter().map(|b| format!("{b:02X}")).collect();
            format!(
                "Inject 0x{:03X} [{}] at {at} s",
                frame.raw_id(),
                data.join(" ")
            )
        }
        other => format!("{other:?}"),
    }
}

/// The plant of an assembly with one emulated drive's data per joint.
pub(crate) struct Plant {
    pub(crate) model: Model,
    pub(crate) joints: Vec<mrr_dynamics::FlexJoint>,
    pub(crate) sim: Simulator,
    /// 0x6076: the motor rated torque (table 2.1) target torques are per mille of.
    pub(crate) rated: Vec<f64>,
    /// Start angles: 0, or the middle of a range that excludes 0.
    pub(crate) q0: Vec<f64>,
    /// Motor encoder counts per revolution.
    pub(crate) cpr: u32,
}

impl Plant {
    /// At rest at `q0` with the springs carrying gravity.
    pub(crate) fn build(
        catalog: &mrr_catalog::Catalog,
        assembly: &str,
        seed: u64,
    ) -> Result<Plant, Error> {
        let model = Model::new(&mrr_assembly::resolve(catalog, assembly)?)?;
        if model.dof() > 127 {
            return Err(Error::Config {
                name: "assembly",
                why: "more than 127 drives".into(),
            });
        }
        let joints = flex_joints(&model, catalog)?;
        let plant_cfg = SimConfig {
            seed,
            ..SimConfig::default()
        };
        let cpr = plant_cfg.sensors.motor_counts_per_rev;
        let mut sim = Simulator::new(&model, None, joints.clone(), plant_cfg);
        let q0: Vec<f64> = model
            .limits()
            .map(|(lo, hi)| {
                if lo > 0.0 || hi < 0.0 {
                    0.5 * (lo + hi)
                } else {
                    0.0
                }
            })
            .collect();
        sim.set_rest(&q0);
        let rated: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                catalog
                    .module(&j.module)
                    .and_then(|m| m.joint.as_ref())
                    .map_or(1.0, |s| s.motor.rated_torque)
            })
            .collect();
        Ok(Plant {
            model,
            joints,
            sim,
            rated,
            q0,
            cpr,
        })
    }
}

/// The robust law's bounds and parameters for every joint of a demo: the
/// bounds of its assembly for its trajectory (payloads up to 13.6 kg), the
/// experiment's starting parameters ([`experiment::initial`]).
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
    let params = experiment::initial_robust(bounds.len());
    Ok(bounds
        .into_iter()
        .zip(params)
        .map(|(b, p)| {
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

/// The bus node that sends injected frames.
const INJECTOR: usize = 127;

/// Run the closed loop.
pub fn demo(catalog: &mrr_catalog::Catalog, cfg: &DemoConfig) -> Result<DemoResult, Error> {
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
    let Plant {
        model,
        joints,
        mut sim,
        rated,
        q0,
        cpr,
    } = Plant::build(catalog, &cfg.assembly, cfg.seed)?;
    let n = model.dof();
    let mut drives: Vec<DriveNode> = (0..n)
        .map(|i| {
            DriveNode::new((i + 1) as u8, rated[i], cpr).with_missed_limit(cfg.watchdog_cycles)
        })
        .collect();
    let mut ctl = Controller::new(&cfg.controller(&joints));
    let mut bus = SimBus::new(cfg.bitrate, cfg.seed);
    for f in &cfg.faults {
        if let DemoFault::Bus(b) = f {
            bus.inject(*b);
        }
    }
    let dt = sim.dt();
    let traj: Vec<Sinusoid> = q0
        .iter()
        .map(|q| Sinusoid {
            amplitude: cfg.trajectory.0,
            period: cfg.trajectory.1,
            offset: *q,
        })
        .collect();
    let mut reading = Reading::new(n);
    let mut se = vec![0.0; n];
    let mut peak = vec![0.0f64; n];
    let mut samples = 0u64;
    let mut outbox: Vec<(usize, CanFrame)> = Vec::new();
    let steps = (cfg.duration / dt).round() as u64;
    let period = 1.0 / cfg.rate_hz;
    let mut last_cmd = vec![f64::NEG_INFINITY; n];
    let mut stale_applied = 0u64;
    let mut last_sync = vec![f64::NEG_INFINITY; n];
    let mut triggered = vec![false; cfg.faults.len()];
    for step in 0..steps {
        let t = step as f64 * dt;
        for (k, f) in cfg.faults.iter().enumerate() {
            match *f {
                DemoFault::DriveFault { node, at } if !triggered[k] && t >= at => {
                    triggered[k] = true;
                    let mut out = Vec::new();
                    if let Some(d) = drives.get_mut(usize::from(node).wrapping_sub(1)) {
                        d.fail(&mut out);
                    }
                    outbox.extend(out.into_iter().map(|fr| (usize::from(node), fr)));
                }
                DemoFault::Inject { frame, at } if !triggered[k] && t >= at => {
                    triggered[k] = true;
                    outbox.push((INJECTOR, frame));
                }
                DemoFault::NodeLost { node, at } if !triggered[k] && t >= at => {
                    triggered[k] = true;
                    if let Some(d) = drives.get_mut(usize::from(node).wrapping_sub(1)) {
                        d.go_silent();
                    }
                }
                _ => {}
            }
        }
        sim.read(&mut reading);
        let theta: Vec<f64> = reading
            .motor_counts
            .iter()
            .map(|c| sim.motor_angle_of(*c))
            .collect();
        let link: Vec<f64> = sim.q().to_vec();
        let mut out = Vec::new();
        ctl.tick(t, &traj, &mut out);
        outbox.extend(out.into_iter().map(|f| (0, f)));
        for d in &mut drives {
            let mut out = Vec::new();
            d.tick(t, &mut out);
            outbox.extend(out.into_iter().map(|f| (usize::from(d.node), f)));
        }
        // The bus in 10 us slices, so replies queue close to when they are made.
        for slice in 1..=10 {
            for (from, f) in outbox.drain(..) {
                bus.send(from, f);
            }
            let until = t + dt * f64::from(slice) / 10.0;
            let mut delivered = Vec::new();
            bus.run_until(until, |d| delivered.push(*d));
            for d in delivered {
                if d.from != 0 {
                    ctl.receive(&d.frame, d.delivered);
                }
                let id = d.frame.raw_id();
                for (i, node) in drives.iter_mut().enumerate() {
                    if d.from != usize::from(node.node) {
                        let mut out = Vec::new();
                        node.receive(&d.frame, d.delivered, (theta[i], link[i]), &mut out);
                        outbox.extend(out.into_iter().map(|f| (usize::from(node.node), f)));
                    }
                    // The independent stale-torque monitor: a torque applied at
                    // a SYNC must come from a command the controller sent
                    // within the last period.
                    if d.from == 0 && id == mrr_canopen::cob::RPDO[0] + u32::from(node.node) {
                        last_cmd[i] = d.delivered;
                    }
                    if d.from == 0 && id == mrr_canopen::cob::SYNC {
                        last_sync[i] = d.delivered;
                        if node.applied_torque() != 0.0 && d.delivered - last_cmd[i] > period + 1e-9
                        {
                            stale_applied += 1;
                        }
                    }
                }
            }
        }
        // ... and a torque held with no SYNC for 1.5 periods (plus a plant
        // step, the drive's clock) is stale too.
        for (i, d) in drives.iter().enumerate() {
            if d.applied_torque() != 0.0 && t + dt - last_sync[i] > 1.5 * period + dt + 1e-9 {
                stale_applied += 1;
            }
        }
        let tau: Vec<f64> = drives.iter().map(DriveNode::applied_torque).collect();
        sim.set_motor_torque(&tau);
        if ctl.running() {
            samples += 1;
            for i in 0..n {
                let e = traj[i].sample(t)[0] - sim.q()[i];
                se[i] += e.to_degrees().powi(2);
                peak[i] = peak[i].max(sim.motor_torque()[i].abs() / joints[i].peak_torque);
            }
        }
        sim.step();
    }
    let st = bus.stats();
    Ok(DemoResult {
        rate_hz: cfg.rate_hz,
        cycles: ctl.cycles(),
        deadline_misses: ctl.deadline_misses(),
        bus_load: bus.load(),
        latency_us: Latency {
            mean: st.mean_latency() * 1e6,
            max: st.max_latency * 1e6,
        },
        boot_s: ctl.boot_time().unwrap_or(cfg.duration),
        joints: (0..n)
            .map(|i| JointResult {
                joint: model.joints[i].name.clone(),
                mse_deg2: if samples > 0 {
                    se[i] / samples as f64
                } else {
                    0.0
                },
                peak_torque_ratio: peak[i],
            })
            .collect(),
        faults: cfg.faults.iter().map(describe).collect(),
        reaction: ctl.reaction(),
        reactions: ctl.reactions().to_vec(),
        stale_refused: drives.iter().map(DriveNode::stale_commands).sum(),
        stale_applied,
        bad_frames: ctl.bad_frames() + drives.iter().map(DriveNode::bad_frames).sum::<u64>(),
        recovered_at: ctl.recovered_at().to_vec(),
        frames: (st.delivered, st.lost, st.errors),
        final_states: drives
            .iter()
            .map(|d| format!("{:?}", d.cia402.state()))
            .collect(),
    })
}
