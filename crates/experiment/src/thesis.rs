//! Chapter 5 end to end: one tuning per controller, the four scenarios of
//! section 5.2 with seeded trials, the rate sweep and section 5.1.

use crate::tune::cost;
use crate::{
    Error, Kind, Law, Run, RunResult, THESIS_LOAD_KG, Tuning, VelocitySource, bounds_for,
    check_rate, initial, simulate, tune, with_delta_f,
};
use mrr_catalog::Catalog;
use mrr_control::{JointBounds, Sinusoid};
use mrr_kinematics::Model;
use rayon::prelude::*;
use serde::Serialize;

/// Tables 5.3 to 5.6: (PID MSE, robust MSE, improvement %) per joint, for
/// configuration 1 without and with load, then configuration 2.
pub const THESIS_TABLES: [[(f64, f64, f64); 3]; 4] = [
    [
        (0.2290, 0.1527, 33.32),
        (0.5191, 0.3675, 29.20),
        (0.7540, 0.4744, 37.08),
    ],
    [
        (0.7023, 0.3668, 47.77),
        (2.5363, 1.7483, 31.70),
        (3.3558, 3.0056, 10.44),
    ],
    [
        (0.1797, 0.1463, 18.75),
        (0.5623, 0.4039, 28.17),
        (0.5234, 0.3058, 41.57),
    ],
    [
        (0.4160, 0.3378, 18.80),
        (1.5943, 1.0629, 33.33),
        (1.0777, 0.586, 45.62),
    ],
];

/// The robust law's torque variation may be at most this many times the
/// PID's, joint by joint, on the tuning scenario.
pub const VARIATION_CAP: f64 = 2.0;

/// The four scenarios of section 5.2: (configuration, assembly, load kg).
pub const SCENARIOS: [(u8, &str, f64); 4] = [
    (1, "esi-config1", 0.0),
    (1, "esi-config1", THESIS_LOAD_KG),
    (2, "esi-config2", 0.0),
    (2, "esi-config2", THESIS_LOAD_KG),
];

/// Settings of [`thesis`].
#[derive(Debug, Clone, PartialEq)]
pub struct ThesisOptions {
    /// Control rate of the tuning and of tables 5.3-5.6, Hz.
    pub rate_hz: f64,
    /// Seeded trials per scenario and controller (appendix A: 10).
    pub trials: usize,
    /// Seed of the first trial; trial k uses `seed + k`.
    pub seed: u64,
    /// Rates of the sweep, Hz.
    pub sweep_hz: Vec<f64>,
    /// The robust law's compensation term: as printed, or the
    /// saturation-type reading (see [`mrr_control::DeltaF`]).
    pub delta_f: mrr_control::DeltaF,
}

impl Default for ThesisOptions {
    fn default() -> Self {
        ThesisOptions {
            rate_hz: 1000.0,
            trials: 10,
            seed: 1,
            sweep_hz: vec![50.0, 100.0, 250.0, 500.0, 1000.0],
            delta_f: mrr_control::DeltaF::AsPrinted,
        }
    }
}

/// One joint's row of tables 5.3-5.6.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointRow {
    /// 1-based joint number.
    pub joint: usize,
    /// PID mean of the trials' MSE, deg^2; `None` when a trial diverged.
    pub pid_mse_deg2: Option<f64>,
    /// Robust mean of the trials' MSE, deg^2; `None` when a trial diverged.
    pub robust_mse_deg2: Option<f64>,
    /// Eq. 5.5, %.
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
    /// Our robust MSE over a tenth of the thesis's robust MSE: below 1, the
    /// simulation tracks ten times better than the thesis's robot did.
    pub robust_over_tenth_of_thesis: Option<f64>,
    /// PID mean of the trials' torque variation, N m/s (`None`: a trial diverged).
    pub pid_torque_variation: Option<f64>,
    /// Robust mean of the trials' torque variation, N m/s.
    pub robust_torque_variation: Option<f64>,
    /// The spectral radius of the robust law's sampled, linearized loop on
    /// this joint at this rate ([`mrr_control::worst_spectral_radius`]:
    /// the worst over the link inertia's range and the saturation term's
    /// slope); below 1, that loop is stable.
    pub robust_spectral_radius: f64,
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
    /// linearized loop at this rate ([`JointRow::robust_spectral_radius`]).
    pub robust_spectral_radius: Vec<f64>,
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
    /// The tuned robust law (configuration 1 without load).
    pub robust_tuning: Tuning,
    /// Tables 5.3-5.6.
    pub scenarios: Vec<ScenarioResult>,
    /// Appendix A.
    pub trials: Vec<Trial>,
    /// MSE against control rate, every scenario.
    pub sweep: Vec<SweepPoint>,
    /// The single-joint tuning of section 5.1 (robust law, observer velocity).
    pub single_joint_tuning: Tuning,
    /// Section 5.1 without and with load.
    pub single_joint: Vec<SingleJoint>,
}

impl ThesisOptions {
    /// Refuse rates the plant cannot sample and an empty experiment.
    pub fn check(&self) -> Result<(), Error> {
        check_rate("rate_hz", self.rate_hz)?;
        for &f in &self.sweep_hz {
            check_rate("sweep_hz", f)?;
        }
        if self.trials == 0 {
            return Err(Error::Config {
                name: "trials",
                why: "at least one trial".into(),
            });
        }
        Ok(())
    }
}

fn model_of(catalog: &Catalog, id: &str) -> Result<Model, Error> {
    Ok(Model::new(&mrr_assembly::resolve(catalog, id)?)?)
}

/// Section 5.1's run: the smallest joint on its stand, 1/20 Hz and 90 deg,
/// one period, observer velocities (gain 200 /s) at `rate_hz`.
pub fn single_joint_run(load_kg: f64, rate_hz: f64, seed: u64) -> Run {
    Run {
        controlled: 1,
        trajectory: Sinusoid {
            amplitude: 90f64.to_radians(),
            period: 20.0,
            offset: 0.0,
        },
        duration: 20.0,
        velocity: VelocitySource::Observer(200.0),
        trace_every: (rate_hz / 20.0).round().max(1.0) as usize,
        ..Run::esi("small-bench", load_kg, rate_hz, seed)
    }
}

/// The tuned laws, and each configuration's bounds.
struct Tuned {
    bounds: Vec<Vec<JointBounds>>,
    pid: Tuning,
    robust: Tuning,
}

impl Tuned {
    fn law(&self, k: Kind) -> &Law {
        match k {
            Kind::Pid => &self.pid.law,
            Kind::Robust => &self.robust.law,
        }
    }

    fn bounds_of(&self, configuration: u8) -> &[JointBounds] {
        &self.bounds[usize::from(configuration) - 1]
    }

    /// The spectral radius of the tuned robust law's sampled, linearized
    /// loop on each controlled joint of `configuration` at `rate_hz`.
    fn radii(&self, configuration: u8, rate_hz: f64) -> Vec<f64> {
        let Law::Robust(p) = &self.robust.law else {
            return Vec::new();
        };
        p.iter()
            .zip(self.bounds_of(configuration))
            .map(|(p, b)| {
                mrr_control::worst_spectral_radius(b, p, rate_hz, mrr_control::Timing::Immediate)
            })
            .collect()
    }
}

/// Bounds of both configurations for section 5.2's motion, and each
/// controller tuned once on configuration 1 without load.
fn tune_both(catalog: &Catalog, opts: &ThesisOptions) -> Result<Tuned, Error> {
    let rate = opts.rate_hz;
    let traj = Run::esi("esi-config1", 0.0, rate, 0).trajectory;
    let mut bounds = Vec::new();
    for id in ["esi-config1", "esi-config2"] {
        bounds.push(bounds_for(
            catalog,
            &model_of(catalog, id)?,
            &traj,
            3,
            THESIS_LOAD_KG,
        )?);
    }
    let tune_run = Run::esi("esi-config1", 0.0, rate, opts.seed.wrapping_sub(1));
    let start = |k| with_delta_f(initial(k, &bounds[0][..3], &tune_run), opts.delta_f);
    // The PID first: the robust law's tuning keeps its torque variation
    // within twice the PID's on every joint (issue target; the cap makes
    // the comparison one of equally smooth commands, not of chatter).
    let pid = tune(catalog, &tune_run, start(Kind::Pid), &bounds[0], None)?;
    let cap: Vec<f64> = pid
        .torque_variation
        .iter()
        .map(|v| VARIATION_CAP * v)
        .collect();
    let robust = tune(
        catalog,
        &tune_run,
        start(Kind::Robust),
        &bounds[0],
        Some(&cap),
    )?;
    Ok(Tuned {
        pid,
        robust,
        bounds,
    })
}

/// One (scenario, controller, trial).
type Job = (usize, Kind, usize);

/// Every (scenario, controller, trial) run, in parallel, in a fixed order.
fn run_trials(
    catalog: &Catalog,
    opts: &ThesisOptions,
    tuned: &Tuned,
) -> Result<(Vec<Job>, Vec<RunResult>), Error> {
    let jobs: Vec<Job> = (0..SCENARIOS.len())
        .flat_map(|s| {
            [Kind::Pid, Kind::Robust]
                .into_iter()
                .flat_map(move |k| (0..opts.trials).map(move |t| (s, k, t)))
        })
        .collect();
    let results = jobs
        .par_iter()
        .map(|&(s, k, t)| {
            let (c, id, load) = SCENARIOS[s];
            let run = Run::esi(id, load, opts.rate_hz, opts.seed + t as u64);
            simulate(catalog, &run, tuned.law(k), tuned.bounds_of(c))
        })
        .collect::<Result<_, _>>()?;
    Ok((jobs, results))
}

/// Appendix A: one record per trial.
fn trial_records(opts: &ThesisOptions, jobs: &[Job], results: &[RunResult]) -> Vec<Trial> {
    jobs.iter()
        .zip(results)
        .map(|(&(s, k, t), r)| {
            let (c, _, load) = SCENARIOS[s];
            Trial {
                configuration: c,
                load_kg: load,
                controller: k,
                trial: t + 1,
                seed: opts.seed + t as u64,
                stable: r.stable,
                joints: (0..3)
                    .map(|i| TrialJoint {
                        joint: i + 1,
                        mean_deg: r.mean_deg[i],
                        variance_deg2: r.variance_deg2[i],
                        std_deg: r.variance_deg2[i].sqrt(),
                        mse_deg2: r.mse_deg2[i],
                    })
                    .collect(),
            }
        })
        .collect()
}

/// Tables 5.3-5.6: per scenario and joint, the mean of the trials' MSE
/// (`None` when a trial diverged), eq. 5.5, and the torque peaks.
fn scenario_tables(
    opts: &ThesisOptions,
    tuned: &Tuned,
    jobs: &[Job],
    results: &[RunResult],
) -> Vec<ScenarioResult> {
    let mean = |rs: &[&RunResult], i: usize| {
        rs.iter()
            .all(|r| r.stable)
            .then(|| rs.iter().map(|r| r.mse_deg2[i]).sum::<f64>() / rs.len().max(1) as f64)
    };
    let peak = |rs: &[&RunResult], i: usize| rs.iter().map(|r| r.max_torque[i]).fold(0.0, f64::max);
    let variation = |rs: &[&RunResult], i: usize| {
        rs.iter()
            .all(|r| r.stable)
            .then(|| rs.iter().map(|r| r.torque_variation[i]).sum::<f64>() / rs.len().max(1) as f64)
    };
    SCENARIOS
        .iter()
        .enumerate()
        .map(|(s, &(c, id, load))| {
            let of = |k: Kind| -> Vec<&RunResult> {
                jobs.iter()
                    .zip(results)
                    .filter(|((js, jk, _), _)| *js == s && *jk == k)
                    .map(|(_, r)| r)
                    .collect()
            };
            let (pid, rob) = (of(Kind::Pid), of(Kind::Robust));
            let rho = tuned.radii(c, opts.rate_hz);
            let row = |i: usize| {
                let (p, r) = (mean(&pid, i), mean(&rob, i));
                let th = THESIS_TABLES[s][i];
                JointRow {
                    joint: i + 1,
                    pid_mse_deg2: p,
                    robust_mse_deg2: r,
                    improvement_pct: p.zip(r).map(|(p, r)| (p - r) / p * 100.0),
                    thesis_pid_mse: th.0,
                    thesis_robust_mse: th.1,
                    thesis_improvement_pct: th.2,
                    thesis_improvement_from_mse_pct: (th.0 - th.1) / th.0 * 100.0,
                    robust_over_tenth_of_thesis: r.map(|r| r / (th.1 / 10.0)),
                    pid_torque_variation: variation(&pid, i),
                    robust_torque_variation: variation(&rob, i),
                    robust_spectral_radius: rho[i],
                    pid_max_torque: peak(&pid, i),
                    robust_max_torque: peak(&rob, i),
                    torque_limit: tuned.bounds_of(c)[i].torque_limit,
                }
            };
            ScenarioResult {
                configuration: c,
                assembly: id.into(),
                load_kg: load,
                rate_hz: opts.rate_hz,
                joints: (0..3).map(row).collect(),
            }
        })
        .collect()
}

/// The same parameters at every rate of the sweep, every scenario.
fn sweep(catalog: &Catalog, opts: &ThesisOptions, tuned: &Tuned) -> Result<Vec<SweepPoint>, Error> {
    let jobs: Vec<(f64, usize, Kind)> = opts
        .sweep_hz
        .iter()
        .flat_map(|&f| {
            (0..SCENARIOS.len()).flat_map(move |s| [Kind::Pid, Kind::Robust].map(|k| (f, s, k)))
        })
        .collect();
    let runs: Vec<RunResult> = jobs
        .par_iter()
        .map(|&(f, s, k)| {
            let (c, id, load) = SCENARIOS[s];
            let run = Run::esi(id, load, f, opts.seed);
            simulate(catalog, &run, tuned.law(k), tuned.bounds_of(c))
        })
        .collect::<Result<_, _>>()?;
    Ok(jobs
        .chunks(2)
        .zip(runs.chunks(2))
        .map(|(j, r)| {
            let (c, _, load) = SCENARIOS[j[0].1];
            SweepPoint {
                rate_hz: j[0].0,
                configuration: c,
                load_kg: load,
                pid_mse_deg2: cost(&r[0]),
                robust_mse_deg2: cost(&r[1]),
                robust_spectral_radius: tuned.radii(c, j[0].0),
            }
        })
        .collect())
}

/// Section 5.1: its own robot, so its own tuning, on the unloaded case;
/// then the runs without and with load.
fn single_joint(
    catalog: &Catalog,
    opts: &ThesisOptions,
) -> Result<(Tuning, Vec<SingleJoint>), Error> {
    let rate = opts.rate_hz;
    let bench = model_of(catalog, "small-bench")?;
    let traj = single_joint_run(0.0, rate, 0).trajectory;
    let bounds = bounds_for(catalog, &bench, &traj, 1, THESIS_LOAD_KG)?;
    let tuning = tune(
        catalog,
        &Run {
            trace_every: 0,
            ..single_joint_run(0.0, rate, opts.seed)
        },
        with_delta_f(
            initial(
                Kind::Robust,
                &bounds,
                &single_joint_run(0.0, rate, opts.seed),
            ),
            opts.delta_f,
        ),
        &bounds,
        None,
    )?;
    let runs = [0.0, THESIS_LOAD_KG]
        .par_iter()
        .map(|&load| {
            let run = single_joint_run(load, rate, opts.seed);
            simulate(catalog, &run, &tuning.law, &bounds).map(|result| SingleJoint {
                load_kg: load,
                result,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((tuning, runs))
}

/// Chapter 5 in simulation: tune each controller once on configuration 1
/// without load, then run the four scenarios with those parameters
/// (`trials` seeds each), the rate sweep, and section 5.1.
pub fn thesis(catalog: &Catalog, opts: &ThesisOptions) -> Result<ThesisResult, Error> {
    opts.check()?;
    let tuned = tune_both(catalog, opts)?;
    let (jobs, results) = run_trials(catalog, opts, &tuned)?;
    let trials = trial_records(opts, &jobs, &results);
    let scenarios = scenario_tables(opts, &tuned, &jobs, &results);
    let sweep = sweep(catalog, opts, &tuned)?;
    let (single_joint_tuning, single_joint) = single_joint(catalog, opts)?;
    Ok(ThesisResult {
        rate_hz: opts.rate_hz,
        delta_f: opts.delta_f,
        pid_tuning: tuned.pid,
        robust_tuning: tuned.robust,
        scenarios,
        trials,
        sweep,
        single_joint_tuning,
        single_joint,
    })
}
