//! What chapter 5 reports: each cell's four laws, tables 5.3-5.6, appendix
//! A's trials, the sweeps, section 5.1 and the counts.

use crate::{Kind, RunResult, Tuning};
use serde::Serialize;

/// One law's result in one joint's cell of tables 5.3-5.6.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AblationEntry {
    /// Mean of the trials' MSE, deg^2; `None` when the law did not run
    /// every trial to its end (`reason` says why).
    pub mse_deg2: Option<f64>,
    /// Eq. 5.5 over the PID, %.
    pub improvement_pct: Option<f64>,
    /// Mean of the trials' torque variation, N m/s.
    pub torque_variation: Option<f64>,
    /// The largest excursion of any trial relative to the joint's tube
    /// ([`RunResult::tube_ratio`]); at most 1: the bounds held.
    pub tube_ratio: Option<f64>,
    /// The spectral radius of this law's sampled, linearized loop on the
    /// joint, with the run's delay and velocity filter.
    pub spectral_radius: f64,
    /// Why `mse_deg2` is `None`.
    pub reason: Option<String>,
}

/// The four laws of one joint's cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ablation {
    /// The tuned PID.
    pub pid: AblationEntry,
    /// The robust law with K33 = 0, tuned.
    pub pd_ff: AblationEntry,
    /// The robust law with K33 > 0, tuned on the PD+FF.
    pub robust: AblationEntry,
    /// Table 5.7's parameters as printed.
    pub thesis_5_7: AblationEntry,
}

impl Ablation {
    /// The entry of `k`.
    pub fn of(&self, k: Kind) -> &AblationEntry {
        match k {
            Kind::Pid => &self.pid,
            Kind::PdFf => &self.pd_ff,
            Kind::Robust => &self.robust,
            Kind::Thesis57 => &self.thesis_5_7,
        }
    }
}

/// One joint's row of tables 5.3-5.6.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointRow {
    /// 1-based joint number.
    pub joint: usize,
    /// PID mean of the trials' MSE, deg^2; `None` when a trial did not end.
    pub pid_mse_deg2: Option<f64>,
    /// Robust (K33 > 0) mean of the trials' MSE, deg^2.
    pub robust_mse_deg2: Option<f64>,
    /// Eq. 5.5, robust over PID, %.
    pub improvement_pct: Option<f64>,
    /// The thesis's PID MSE.
    pub thesis_pid_mse: f64,
    /// The thesis's robust MSE.
    pub thesis_robust_mse: f64,
    /// The thesis's improvement as printed, %.
    pub thesis_improvement_pct: f64,
    /// The improvement eq. 5.5 gives from the thesis's own two MSEs, %
    /// (two printed figures do not follow from them: table 5.4 joint 2 and
    /// table 5.5 joint 1).
    pub thesis_improvement_from_mse_pct: f64,
    /// Our PID MSE over the thesis's PID MSE: how hard our plant is for the
    /// same baseline (1: as hard as the thesis's robot).
    pub pid_over_thesis_pid: Option<f64>,
    /// Our robust MSE over a tenth of the thesis's robust MSE.
    pub robust_over_tenth_of_thesis: Option<f64>,
    /// PID mean of the trials' torque variation, N m/s.
    pub pid_torque_variation: Option<f64>,
    /// Robust mean of the trials' torque variation, N m/s.
    pub robust_torque_variation: Option<f64>,
    /// The spectral radius of the robust law's sampled, linearized loop on
    /// this joint at this rate, with the delay and velocity filter
    /// ([`mrr_control::worst_spectral_radius`]: the worst over the link
    /// inertia's range and the saturation term's slope); below 1, that loop
    /// is stable.
    pub spectral_radius: f64,
    /// The robust law's K33 (4.41).
    pub k33: f64,
    /// Its K'30 (4.39), N m.
    pub k30p: f64,
    /// Its K'31 (4.38), N m s/rad.
    pub k31p: f64,
    /// Its boundary layer K32, motor rad/s.
    pub k32: f64,
    /// The largest `beta` (4.27) it computed over the trials, N m.
    pub beta: Option<f64>,
    /// RMS of its saturation term u1 over RMS of its torque, the trials'
    /// mean.
    pub robust_share: Option<f64>,
    /// The largest excursion relative to the tube of the three tuned laws'
    /// trials (PID, PD+FF, robust); at most 1: the bounds held for every
    /// one of their runs.
    pub tube_ratio: Option<f64>,
    /// The four laws.
    pub ablation: Ablation,
    /// Largest |PID torque| over the trials, N m.
    pub pid_max_torque: f64,
    /// Largest |robust torque| over the trials, N m.
    pub robust_max_torque: f64,
    /// The joint's motor torque limit, N m.
    pub torque_limit: f64,
}

/// One scenario of section 5.2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioResult {
    /// 1 or 2.
    pub configuration: u8,
    /// Assembly id.
    pub assembly: String,
    /// kg.
    pub load_kg: f64,
    /// Hz.
    pub rate_hz: f64,
    /// Rows.
    pub joints: Vec<JointRow>,
}

impl ScenarioResult {
    /// `configuration 1 without load`, `configuration 2 with 13.6 kg`.
    pub fn title(&self) -> String {
        scenario_title(self.configuration, self.load_kg)
    }
}

/// The name of a scenario in tables and figures.
pub fn scenario_title(configuration: u8, load_kg: f64) -> String {
    if load_kg > 0.0 {
        format!("configuration {configuration} with {load_kg} kg")
    } else {
        format!("configuration {configuration} without load")
    }
}

/// One joint of one trial (appendix A).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialJoint {
    /// 1-based joint number.
    pub joint: usize,
    /// Mean position error, deg.
    pub mean_deg: f64,
    /// Its variance, deg^2.
    pub variance_deg2: f64,
    /// Its standard deviation, deg.
    pub std_deg: f64,
    /// MSE, deg^2.
    pub mse_deg2: f64,
}

/// One trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    /// 1 or 2.
    pub configuration: u8,
    /// kg.
    pub load_kg: f64,
    /// Controller.
    pub controller: Kind,
    /// 1-based trial number.
    pub trial: usize,
    /// Its seed.
    pub seed: u64,
    /// It stayed stable.
    pub stable: bool,
    /// Per joint.
    pub joints: Vec<TrialJoint>,
}

/// One rate of the sweep, one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Hz.
    pub rate_hz: f64,
    /// 1 or 2.
    pub configuration: u8,
    /// kg.
    pub load_kg: f64,
    /// Per joint; `None`: diverged.
    pub pid_mse_deg2: Option<Vec<f64>>,
    /// Per joint; `None`: diverged.
    pub robust_mse_deg2: Option<Vec<f64>>,
    /// Per joint, the spectral radius of the robust law's sampled,
    /// linearized loop at this rate ([`JointRow::spectral_radius`]).
    pub robust_spectral_radius: Vec<f64>,
}

/// One magnitude of the disturbance sweep, one scenario: every joint's
/// friction (link and motor side, Stribeck included) scaled, the tuned
/// laws unchanged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisturbancePoint {
    /// The friction's factor over the catalog's.
    pub friction_scale: f64,
    /// 1 or 2.
    pub configuration: u8,
    /// kg.
    pub load_kg: f64,
    /// Per joint; `None`: the run did not end.
    pub pid_mse_deg2: Option<Vec<f64>>,
    /// Per joint; `None`: the run did not end.
    pub pd_ff_mse_deg2: Option<Vec<f64>>,
    /// Per joint; `None`: the run did not end.
    pub robust_mse_deg2: Option<Vec<f64>>,
}

/// The friction factors of the disturbance sweep.
pub const FRICTION_SCALES: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// The outcome in counts over the 12 cells (4 scenarios, 3 joints).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Cells with both MSEs.
    pub cells: usize,
    /// Cells where the robust law's MSE is below the PID's.
    pub robust_beats_pid: usize,
    /// Cells where the robust law's MSE is below its own PD+FF's.
    pub robust_beats_pd_ff: usize,
    /// Cells where the robust law's torque variation is at most twice the
    /// PID's.
    pub robust_variation_within_cap: usize,
    /// Cells where the simulated PID's MSE is within 2x of the thesis's
    /// (between half and twice it).
    pub pid_within_2x_of_thesis: usize,
}

/// Section 5.1: one smallest joint with the observer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingleJoint {
    /// kg.
    pub load_kg: f64,
    /// The run.
    pub result: RunResult,
}

/// Everything `mrr experiment thesis` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThesisResult {
    /// Control rate of the tables, Hz.
    pub rate_hz: f64,
    /// The robust law's compensation term.
    pub delta_f: mrr_control::DeltaF,
    /// The tuned PID (configuration 1 without load).
    pub pid_tuning: Tuning,
    /// The tuned PD+FF, the robust law with K33 = 0 (configuration 1
    /// without load).
    pub pd_ff_tuning: Tuning,
    /// The tuned robust law, K33 > 0, its nonlinear term tuned on the
    /// PD+FF (configuration 1 without load).
    pub robust_tuning: Tuning,
    /// Tables 5.3-5.6, each cell with its four laws.
    pub scenarios: Vec<ScenarioResult>,
    /// The outcome in counts.
    pub summary: Summary,
    /// The disturbance sweep: every scenario with the friction scaled by
    /// each of [`FRICTION_SCALES`].
    pub disturbance_sweep: Vec<DisturbancePoint>,
    /// Appendix A.
    pub trials: Vec<Trial>,
    /// MSE against control rate, every scenario.
    pub sweep: Vec<SweepPoint>,
    /// The single-joint tuning of section 5.1 (robust law, observer velocity).
    pub single_joint_tuning: Tuning,
    /// Section 5.1 without and with load.
    pub single_joint: Vec<SingleJoint>,
}
