//! The thesis's validation (chapter 5) in simulation: sampled joint
//! controllers at a control rate against the coupled flexible-joint plant,
//! the automatic tuning, the four scenarios of section 5.2 with seeded
//! trials (appendix A), a rate sweep, and section 5.1's single joint.
//! No CAN here: the loops over CAN are `mrr-nodes`'.
//!
//! One run: the plant integrates at 10 kHz; every `1 / rate` seconds the
//! controller reads the encoders (motor and link; velocities are the
//! encoder difference over the last period, as a drive reports them, or
//! the observer of eqs. 5.1-5.2), computes each controlled joint's motor
//! torque and holds it until the next instant (zero-order hold). Joints
//! beyond the controlled ones are the load (section 5.2: "the last joint
//! together with the gripper and torque sensor were considered as load"):
//! their brake holds them, modelled as a stiff motor-side hold evaluated at
//! the plant rate.

//!
//! ```no_run
//! // The whole chapter takes about 25 s on two cores.
//! let catalog = mrr_catalog::embedded().unwrap();
//! let r = mrr_experiment::thesis(&catalog, &mrr_experiment::ThesisConfig::default()).unwrap();
//! assert_eq!(r.scenarios.len(), 4);
//! ```
//!
//! One run:
//!
//! ```
//! use mrr_experiment::{Kind, Run, THESIS_LOAD_KG, bounds_for, initial, simulate};
//! let catalog = mrr_catalog::embedded().unwrap();
//! let run = Run { duration: 0.5, ..Run::esi("esi-config1", 0.0, 1000.0, 1) };
//! let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&catalog, &run.assembly).unwrap()).unwrap();
//! let b = bounds_for(&catalog, &model, &run.trajectory, 3, THESIS_LOAD_KG).unwrap();
//! let r = simulate(&catalog, &run, &initial(Kind::Pid, &b, &run), &b).unwrap();
//! assert!(r.stable);
//! ```

mod results;
mod run;
mod thesis;
mod tune;

pub use run::{
    FRICTION_SPREAD, Run, RunResult, TracePoint, VELOCITY_FILTER_S, VelocitySource, bounds_for,
    bounds_in_tube, simulate, tubes,
};
pub use thesis::{
    Ablation, AblationEntry, DisturbancePoint, FRICTION_SCALES, JointRow, SCENARIOS,
    ScenarioResult, SingleJoint, Summary, SweepPoint, THESIS_TABLES, ThesisConfig, ThesisResult,
    Trial, TrialJoint, VARIATION_CAP, scenario_title, single_joint_run, thesis,
};
pub use tune::{Tuning, initial, radii, robust_start, tune, tune_on, with_delta_f};

use mrr_control::{PidGains, RobustParams};
use serde::{Deserialize, Serialize};

/// The plant's integration rate, Hz; every control rate must divide it.
pub const PLANT_HZ: f64 = 10_000.0;

/// 30 lb, the load of section 5.2 (and 5.1's 13.6 kg).
pub const THESIS_LOAD_KG: f64 = mrr_dynamics::Payload::THESIS_WRIST_KG;

/// Why an experiment could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The assembly.
    #[error(transparent)]
    Assembly(#[from] mrr_assembly::Error),
    /// The model.
    #[error(transparent)]
    Model(#[from] mrr_kinematics::Error),
    /// The plant.
    #[error(transparent)]
    Dynamics(#[from] mrr_dynamics::Error),
    /// The joint bounds.
    #[error(transparent)]
    Control(#[from] mrr_control::Error),
    /// A setting.
    #[error("setting `{name}`: {why}")]
    Config {
        /// Setting.
        name: &'static str,
        /// Why.
        why: String,
    },
}

/// Refuse a control rate that does not divide the plant's [`PLANT_HZ`]:
/// the controller samples the plant every whole number of steps.
pub fn check_rate(name: &'static str, rate_hz: f64) -> Result<(), Error> {
    let per = PLANT_HZ / rate_hz;
    if rate_hz.is_finite() && per >= 1.0 && (per - per.round()).abs() < 1e-9 {
        Ok(())
    } else {
        Err(Error::Config {
            name,
            why: format!("{rate_hz} Hz: a control rate must divide the plant's {PLANT_HZ} Hz"),
        })
    }
}

/// Which controller a run uses, with its per-joint parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// The PID baseline.
    Pid(Vec<PidGains>),
    /// The robust law of eqs. 4.21 and 4.43.
    Robust(Vec<RobustParams>),
}

impl Law {
    /// The law a controller's settings name, with their per-joint parameters.
    pub fn from_settings(c: &mrr_control::ControllerSettings) -> Law {
        match c.law {
            mrr_control::LawKind::Pid => Law::Pid(c.pid.clone()),
            mrr_control::LawKind::Robust => Law::Robust(c.robust.clone()),
        }
    }
}

/// The controller kinds: the four laws of each cell's ablation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// PID.
    Pid,
    /// The robust law with its saturation term off (K33 = 0): its
    /// collocated PD with the feedforward of 4.21 and 4.28.
    PdFf,
    /// The robust law with its saturation term on (K33 > 0).
    Robust,
    /// The robust law with table 5.7's printed parameters (the preset).
    Thesis57,
}

impl Kind {
    /// Every kind, in the tables' order.
    pub const ALL: [Kind; 4] = [Kind::Pid, Kind::PdFf, Kind::Robust, Kind::Thesis57];

    /// The name in tables: `PID`, `PD+FF`, `robust`, `table 5.7`.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Pid => "PID",
            Kind::PdFf => "PD+FF",
            Kind::Robust => "robust",
            Kind::Thesis57 => "table 5.7",
        }
    }
}
