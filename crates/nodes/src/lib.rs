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
//! let cfg = mrr_nodes::DemoConfig { duration: 0.3, ..mrr_nodes::DemoConfig::new("puma") };
//! let r = mrr_nodes::demo(&catalog, &cfg).unwrap();
//! assert!(r.cycles > 0 && r.reaction.is_none());
//! ```

mod bounds;
mod controller;
mod demo;
pub mod discover;
mod drive;
pub mod drive_bus;
mod fault;
pub mod identity;
mod load;
pub mod pdo;
pub mod realtime;

pub use bounds::{BoundsRequest, FRICTION_SPREAD, bounds_file};
pub use controller::{
    BootFailure, ControlledJoint, Controller, ControllerConfig, MAX_RATE_HZ, Reaction,
    ReactionKind, SOFT_LIMIT_DEG, WALL_SDO_TIMEOUT_S, default_settings,
};
pub use demo::{DemoConfig, DemoResult, JointResult, Latency, demo, robust_for};
pub use drive::{DriveNode, EMCY_POSITION_LIMIT, MISSED_LIMIT, Nmt};
pub use fault::{DemoFault, FaultSpecError};
pub use load::{COMPUTE_AT, CycleLoad, HEARTBEAT_S};
pub use realtime::{DRIVE_WATCHDOG_CYCLES, HEARTBEAT_TIMEOUT_S, WATCHDOG_S};

use mrr_dynamics::{SimConfig, Simulator, flex_joints};
use mrr_kinematics::Model;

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
    /// A bounds request with values out of range: every one, by field.
    #[error("bounds request: {}", render_problems(problems))]
    Request {
        /// (field, what is wrong), in field order.
        problems: Vec<(&'static str, String)>,
    },
    /// A setting.
    #[error("setting `{name}`: {why}")]
    Config {
        /// Setting.
        name: &'static str,
        /// Why.
        why: String,
    },
}

fn render_problems(p: &[(&'static str, String)]) -> String {
    p.iter()
        .map(|(n, w)| format!("{n}: {w}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The plant of an assembly with one emulated drive's data per joint.
pub(crate) struct Plant {
    pub(crate) model: Model,
    pub(crate) joints: Vec<mrr_dynamics::FlexJoint>,
    pub(crate) sim: Simulator,
    /// The motor rated torque (table 2.1) target torques are per mille of
    /// ([`MOTOR_RATED_TORQUE`](mrr_canopen::od::entries::MOTOR_RATED_TORQUE)).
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
        sim.set_end_stops_at_limits(&model);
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

/// What the emulated drives' velocities are made of at `rate_hz`: the
/// plant's default 20-bit encoders, no noise (the boundary-layer rule of
/// [`mrr_control::VelocityNoise`]). The link encoder
/// ([`ADDITIONAL_POSITION_ACTUAL_VALUE`](mrr_canopen::od::entries::ADDITIONAL_POSITION_ACTUAL_VALUE)) counts in
/// the same units as the motor's.
pub fn drive_velocity_noise(rate_hz: f64) -> mrr_control::VelocityNoise {
    let s = mrr_dynamics::SensorConfig::default();
    let r = std::f64::consts::TAU / f64::from(s.motor_counts_per_rev);
    mrr_control::VelocityNoise {
        rate_hz,
        link_resolution: r,
        motor_resolution: r,
        noise_std: s.noise_std,
        velocity_filter: 0.0,
    }
}

/// Encoder counts per motor revolution of the emulated drives
/// ([`POSITION_ENCODER_RESOLUTION`](mrr_canopen::od::entries::POSITION_ENCODER_RESOLUTION)):
/// the plant's motor encoder.
pub const MOTOR_COUNTS_PER_REV: u32 = mrr_dynamics::SensorConfig::DEFAULT_MOTOR_COUNTS_PER_REV;

/// The emulated drives' heartbeat period
/// ([`PRODUCER_HEARTBEAT_TIME`](mrr_canopen::od::entries::PRODUCER_HEARTBEAT_TIME)), ms.
pub const HEARTBEAT_MS: u16 = (HEARTBEAT_S * 1000.0) as u16;

/// The EDS file (CiA 306) of the emulated drive for catalog joint module
/// `module` at node `node`: the module's product code in its identity
/// ([`identity::product_code`]), its motor's rated torque in
/// [`MOTOR_RATED_TORQUE`](mrr_canopen::od::entries::MOTOR_RATED_TORQUE).
pub fn drive_eds(node: u8, module: &str, spec: &mrr_catalog::JointSpec) -> String {
    let rated_mnm = (spec.motor.rated_torque * 1000.0).round() as u32;
    let mut od = mrr_canopen::od::drive_dictionary(node, rated_mnm);
    // The identity's defaults: this vendor, the module's product code.
    let [_, vendor, product, revision, _] = mrr_canopen::od::entries::IDENTITY;
    let id = identity::identity(module, identity::SERIAL_BASE);
    for (o, v) in [
        (vendor, id.vendor),
        (product, id.product),
        (revision, id.revision),
    ] {
        od.set_value(o, v);
    }
    od.eds(&format!("mrr emulated CiA 402 drive for `{module}`"), "mrr")
}
