//! Chapter 5 end to end: one tuning per controller, the four scenarios of
//! section 5.2 with seeded trials, the rate sweep and section 5.1.

use crate::tune::cost;
use crate::{
    Error, Kind, Law, Run, RunResult, THESIS_LOAD_KG, Tuning, VelocitySource, bounds_in_tube,
    check_rate, initial, radii, robust_start, simulate, tubes, tune, tune_on, with_delta_f,
};
use mrr_catalog::Catalog;
use mrr_control::{JointBounds, RobustParams, Sinusoid};
use mrr_kinematics::Model;
use rayon::prelude::*;

pub use crate::results::{
    Ablation, AblationEntry, DisturbancePoint, FRICTION_SCALES, JointRow, ScenarioResult,
    SingleJoint, Summary, SweepPoint, ThesisResult, Trial, TrialJoint, scenario_title,
};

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
pub struct ThesisConfig {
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
    /// Control periods between a reading and its torque (0 or 1,
    /// [`Run::delay_periods`]).
    pub delay_periods: u8,
    /// The velocity filter's time constant, s (0: none;
    /// [`Run::velocity_filter_s`]).
    pub velocity_filter_s: f64,
    /// Bounds over the closed loop's region (the desired motion in this
    /// error tube, `None` inside: the trajectory's default,
    /// [`mrr_control::Tube::for_sinusoid`], and the trials' friction
    /// spread), and every run supervised on the tube. `None`: bounds over
    /// the desired motion, no tube.
    pub tube: Option<Option<mrr_control::Tube>>,
    /// Every run starts under way on the trajectory ([`Run::start_moving`])
    /// instead of at rest.
    pub start_moving: bool,
}

impl Default for ThesisConfig {
    fn default() -> Self {
        ThesisConfig {
            rate_hz: 1000.0,
            trials: 10,
            seed: 1,
            sweep_hz: vec![50.0, 100.0, 250.0, 500.0, 1000.0],
            delta_f: mrr_control::DeltaF::AsPrinted,
            // Chapter 5's robot: a bus loop that reads at one SYNC and
            // applies at the next, and drives that report a filtered,
            // differentiated velocity (crate::VELOCITY_FILTER_S, assumed).
            delay_periods: 1,
            velocity_filter_s: crate::VELOCITY_FILTER_S,
            tube: None,
            start_moving: false,
        }
    }
}

impl ThesisConfig {
    /// Refuse rates the plant cannot sample and an empty experiment.
    pub fn check(&self) -> Result<(), Error> {
        check_rate("rate_hz", self.rate_hz)?;
        for &f in &self.sweep_hz {
            check_rate("sweep_hz", f)?;
        }
        if self.delay_periods > 1 {
            return Err(Error::Config {
                name: "delay_periods",
                why: format!("{}: 0 or 1 period", self.delay_periods),
            });
        }
        if !(self.velocity_filter_s.is_finite() && self.velocity_filter_s >= 0.0) {
            return Err(Error::Config {
                name: "velocity_filter_s",
                why: format!("{} s: must be finite and >= 0", self.velocity_filter_s),
            });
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

impl ThesisConfig {
    /// `run` on the plant these options ask for: its delay, its velocity
    /// filter and, with `tube`, supervised on `bounds`' tubes.
    fn plant(&self, run: Run, bounds: &[JointBounds]) -> Run {
        Run {
            delay_periods: self.delay_periods,
            velocity_filter_s: self.velocity_filter_s,
            tube: if self.tube.is_some() {
                tubes(bounds, run.controlled)
            } else {
                Vec::new()
            },
            start_moving: self.start_moving,
            ..run
        }
    }

    /// The bounds of `model` for `trajectory`: over the closed loop's
    /// region with `tube`, over the desired motion otherwise.
    fn bounds(
        &self,
        catalog: &Catalog,
        model: &Model,
        trajectory: &Sinusoid,
        controlled: usize,
    ) -> Result<Vec<JointBounds>, Error> {
        let tube = self.tube.map(|t| {
            t.unwrap_or_else(|| {
                mrr_control::Tube::for_sinusoid(trajectory.amplitude, trajectory.period)
            })
        });
        bounds_in_tube(catalog, model, trajectory, controlled, THESIS_LOAD_KG, tube)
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
    opts: ThesisConfig,
    bounds: Vec<Vec<JointBounds>>,
    pid: Tuning,
    pd_ff: Tuning,
    robust: Tuning,
    thesis_5_7: Law,
}

impl Tuned {
    fn law(&self, k: Kind) -> &Law {
        match k {
            Kind::Pid => &self.pid.law,
            Kind::PdFf => &self.pd_ff.law,
            Kind::Robust => &self.robust.law,
            Kind::Thesis57 => &self.thesis_5_7,
        }
    }

    fn bounds_of(&self, configuration: u8) -> &[JointBounds] {
        &self.bounds[usize::from(configuration) - 1]
    }

    /// The run of scenario `s` at `rate_hz` with `seed`, supervised on its
    /// bounds' tubes.
    fn run(&self, s: usize, rate_hz: f64, seed: u64) -> Run {
        let (c, id, load) = SCENARIOS[s];
        self.opts
            .plant(Run::esi(id, load, rate_hz, seed), self.bounds_of(c))
    }

    /// The spectral radius of law `k`'s sampled, linearized loop on each
    /// controlled joint of scenario `s`'s run.
    fn radii(&self, k: Kind, run: &Run, configuration: u8) -> Vec<f64> {
        radii(self.law(k), self.bounds_of(configuration), run)
    }
}

/// Why law `k` is not run on `run`: a joint whose sampled loop is not
/// stable (its radius named).
fn refusal(rho: &[f64]) -> Option<String> {
    rho.iter().position(|r| *r >= 1.0).map(|i| {
        format!(
            "refused: joint {}'s sampled loop has spectral radius {:.4} >= 1",
            i + 1,
            rho[i]
        )
    })
}

/// Bounds of both configurations for section 5.2's motion, and each
/// controller tuned once on configuration 1 without load: the PID, then
/// the PD+FF (the robust law's linear part, K33 = 0), then the robust law's
/// nonlinear term on that PD+FF, K33 from table 5.7's.
fn tune_all(catalog: &Catalog, opts: &ThesisConfig) -> Result<Tuned, Error> {
    let rate = opts.rate_hz;
    let traj = Run::esi("esi-config1", 0.0, rate, 0).trajectory;
    let mut bounds = Vec::new();
    for id in ["esi-config1", "esi-config2"] {
        bounds.push(opts.bounds(catalog, &model_of(catalog, id)?, &traj, 3)?);
    }
    let tune_run = opts.plant(
        Run::esi("esi-config1", 0.0, rate, opts.seed.wrapping_sub(1)),
        &bounds[0],
    );
    // The start is stable on both configurations: each joint's inertia
    // range spans both (the parameters run on both unchanged).
    let spanning: Vec<JointBounds> = bounds[0][..3]
        .iter()
        .zip(&bounds[1])
        .map(|(a, b)| JointBounds {
            inertia: [
                a.inertia[0].min(b.inertia[0]),
                a.inertia[1].max(b.inertia[1]),
            ],
            ..a.clone()
        })
        .collect();
    let start = |k| with_delta_f(initial(k, &spanning, &tune_run), opts.delta_f);
    // The PID first: the robust law's tunings keep their torque variation
    // within twice the PID's on every joint (the cap makes the comparison
    // one of equally smooth commands, not of chatter).
    let other = [bounds[1].as_slice()];
    let pid = tune_on(
        catalog,
        &tune_run,
        start(Kind::Pid),
        &bounds[0],
        &other,
        None,
    )?;
    let cap: Vec<f64> = pid
        .torque_variation
        .iter()
        .map(|v| VARIATION_CAP * v)
        .collect();
    let pd_ff = tune_on(
        catalog,
        &tune_run,
        start(Kind::PdFf),
        &bounds[0],
        &other,
        Some(&cap),
    )?;
    let table: Vec<f64> = RobustParams::thesis_5_7(3).iter().map(|p| p.k33).collect();
    let robust = tune_on(
        catalog,
        &tune_run,
        robust_start(&pd_ff.law, &table, &bounds[0][..3], &tune_run),
        &bounds[0],
        &other,
        Some(&cap),
    )?;
    let thesis_5_7 = with_delta_f(Law::Robust(RobustParams::thesis_5_7(3)), opts.delta_f);
    Ok(Tuned {
        opts: opts.clone(),
        pid,
        pd_ff,
        robust,
        thesis_5_7,
        bounds,
    })
}

/// One (scenario, controller, trial).
type Job = (usize, Kind, usize);

/// Every (scenario, controller, trial) run whose law is stable there, in
/// parallel, in a fixed order; a refused law gets no run.
fn run_trials(
    catalog: &Catalog,
    opts: &ThesisConfig,
    tuned: &Tuned,
) -> Result<(Vec<Job>, Vec<RunResult>), Error> {
    let jobs: Vec<Job> = (0..SCENARIOS.len())
        .flat_map(|s| Kind::ALL.into_iter().map(move |k| (s, k)))
        .filter(|&(s, k)| {
            let run = tuned.run(s, opts.rate_hz, opts.seed);
            refusal(&tuned.radii(k, &run, SCENARIOS[s].0)).is_none()
        })
        .flat_map(|(s, k)| (0..opts.trials).map(move |t| (s, k, t)))
        .collect();
    let results = jobs
        .par_iter()
        .map(|&(s, k, t)| {
            let (c, _, _) = SCENARIOS[s];
            let run = tuned.run(s, opts.rate_hz, opts.seed + t as u64);
            simulate(catalog, &run, tuned.law(k), tuned.bounds_of(c))
        })
        .collect::<Result<_, _>>()?;
    Ok((jobs, results))
}

/// Appendix A: one record per trial.
fn trial_records(opts: &ThesisConfig, jobs: &[Job], results: &[RunResult]) -> Vec<Trial> {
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
                stable: r.stable && r.reaction.is_none(),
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

/// Why a set of trials has no MSE: the first that diverged or ended in a
/// reaction; `None` when every one ran to its end.
fn unfinished(rs: &[&RunResult]) -> Option<String> {
    if rs.is_empty() {
        return Some("no trial ran".into());
    }
    rs.iter().enumerate().find_map(|(t, r)| {
        if let Some(why) = &r.reaction {
            Some(format!("trial {}: {why}", t + 1))
        } else if !r.stable {
            Some(format!("trial {} diverged", t + 1))
        } else {
            None
        }
    })
}

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// One law's entry in joint `i`'s cell, from its trials `rs` (empty when
/// refused, with its radius `rho`), against the PID's MSE `pid`.
fn entry(rs: &[&RunResult], i: usize, rho: f64, refused: Option<String>) -> AblationEntry {
    let reason = refused.or_else(|| unfinished(rs));
    let done = reason.is_none();
    let tube_ratio = rs
        .iter()
        .filter_map(|r| r.tube_ratio.get(i).copied().flatten())
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    AblationEntry {
        mse_deg2: done
            .then(|| mean(rs.iter().map(|r| r.mse_deg2[i])))
            .flatten(),
        improvement_pct: None,
        torque_variation: done
            .then(|| mean(rs.iter().map(|r| r.torque_variation[i])))
            .flatten(),
        tube_ratio,
        spectral_radius: rho,
        reason,
    }
}

/// Tables 5.3-5.6: per scenario and joint, each law's mean of the trials'
/// MSE (`None` when a trial did not run to its end), eq. 5.5, the robust
/// law's parameters and term, the torque peaks.
fn scenario_tables(
    opts: &ThesisConfig,
    tuned: &Tuned,
    jobs: &[Job],
    results: &[RunResult],
) -> Vec<ScenarioResult> {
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
            let runs: Vec<Vec<&RunResult>> = Kind::ALL.iter().map(|&k| of(k)).collect();
            let run = tuned.run(s, opts.rate_hz, opts.seed);
            let rho: Vec<Vec<f64>> = Kind::ALL.iter().map(|&k| tuned.radii(k, &run, c)).collect();
            let robust_params = match tuned.law(Kind::Robust) {
                Law::Robust(p) => p.clone(),
                Law::Pid(_) => Vec::new(),
            };
            ScenarioResult {
                configuration: c,
                assembly: id.into(),
                load_kg: load,
                rate_hz: opts.rate_hz,
                joints: (0..3)
                    .map(|i| joint_row(tuned, (s, c), i, &runs, &rho, &robust_params))
                    .collect(),
            }
        })
        .collect()
}

/// Scenario `s`'s (configuration `c`'s) row of joint `i`: each law's
/// entry (`runs`, `rho` per law), set beside the thesis's figures, and the
/// robust law's parameters, term and torque peaks.
fn joint_row(
    tuned: &Tuned,
    (s, c): (usize, u8),
    i: usize,
    runs: &[Vec<&RunResult>],
    rho: &[Vec<f64>],
    robust_params: &[RobustParams],
) -> JointRow {
    let mut e: Vec<AblationEntry> = (0..4)
        .map(|k| entry(&runs[k], i, rho[k][i], refusal(&rho[k])))
        .collect();
    let pid = e[0].mse_deg2;
    for x in &mut e {
        x.improvement_pct = pid.zip(x.mse_deg2).map(|(p, r)| (p - r) / p * 100.0);
    }
    let [pid_e, pd_e, rob_e, t57_e]: [AblationEntry; 4] = e.try_into().expect("four laws");
    let th = THESIS_TABLES[s][i];
    let b = &tuned.bounds_of(c)[i];
    let r = mrr_control::Robust::new(b, robust_params[i]);
    let (k30p, k31p) = r.saturation_gains();
    let rob = &runs[2];
    let tube_ratio = [&pid_e, &pd_e, &rob_e]
        .iter()
        .filter_map(|x| x.tube_ratio)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    JointRow {
        joint: i + 1,
        pid_mse_deg2: pid_e.mse_deg2,
        robust_mse_deg2: rob_e.mse_deg2,
        improvement_pct: rob_e.improvement_pct,
        thesis_pid_mse: th.0,
        thesis_robust_mse: th.1,
        thesis_improvement_pct: th.2,
        thesis_improvement_from_mse_pct: (th.0 - th.1) / th.0 * 100.0,
        pid_over_thesis_pid: pid_e.mse_deg2.map(|p| p / th.0),
        robust_over_tenth_of_thesis: rob_e.mse_deg2.map(|r| r / (th.1 / 10.0)),
        pid_torque_variation: pid_e.torque_variation,
        robust_torque_variation: rob_e.torque_variation,
        spectral_radius: rho[2][i],
        k33: robust_params[i].k33,
        k30p,
        k31p,
        k32: robust_params[i].k32,
        beta: rob
            .iter()
            .filter_map(|r| r.beta_max[i])
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))),
        robust_share: mean(rob.iter().filter_map(|r| r.robust_share[i])),
        tube_ratio,
        pid_max_torque: peak(&runs[0], i),
        robust_max_torque: peak(rob, i),
        torque_limit: b.torque_limit,
        ablation: Ablation {
            pid: pid_e,
            pd_ff: pd_e,
            robust: rob_e,
            thesis_5_7: t57_e,
        },
    }
}

/// The largest torque of joint `i` over the runs `rs`.
fn peak(rs: &[&RunResult], i: usize) -> f64 {
    rs.iter().map(|r| r.max_torque[i]).fold(0.0, f64::max)
}

/// The outcome of tables 5.3-5.6 in counts.
fn summary(scenarios: &[ScenarioResult]) -> Summary {
    let rows = || scenarios.iter().flat_map(|s| &s.joints);
    let count =
        |f: &dyn Fn(&JointRow) -> Option<bool>| rows().filter(|r| f(r) == Some(true)).count();
    let a = |e: &AblationEntry| e.mse_deg2;
    Summary {
        cells: rows()
            .filter(|r| r.pid_mse_deg2.is_some() && r.robust_mse_deg2.is_some())
            .count(),
        robust_beats_pid: count(&|r| r.robust_mse_deg2.zip(r.pid_mse_deg2).map(|(x, p)| x < p)),
        robust_beats_pd_ff: count(&|r| {
            a(&r.ablation.robust)
                .zip(a(&r.ablation.pd_ff))
                .map(|(x, p)| x < p)
        }),
        robust_variation_within_cap: count(&|r| {
            r.robust_torque_variation
                .zip(r.pid_torque_variation)
                .map(|(x, p)| x <= VARIATION_CAP * p)
        }),
        pid_within_2x_of_thesis: count(&|r| {
            r.pid_over_thesis_pid.map(|x| (0.5..=2.0).contains(&x))
        }),
    }
}

/// The same parameters at every rate of the sweep, every scenario; a law
/// whose sampled loop is not stable at a rate is not run there.
fn sweep(catalog: &Catalog, opts: &ThesisConfig, tuned: &Tuned) -> Result<Vec<SweepPoint>, Error> {
    let jobs: Vec<(f64, usize, Kind)> = opts
        .sweep_hz
        .iter()
        .flat_map(|&f| {
            (0..SCENARIOS.len()).flat_map(move |s| [Kind::Pid, Kind::Robust].map(|k| (f, s, k)))
        })
        .collect();
    let runs: Vec<Option<RunResult>> = jobs
        .par_iter()
        .map(|&(f, s, k)| {
            let c = SCENARIOS[s].0;
            let run = tuned.run(s, f, opts.seed);
            if refusal(&tuned.radii(k, &run, c)).is_some() {
                return Ok(None);
            }
            simulate(catalog, &run, tuned.law(k), tuned.bounds_of(c)).map(Some)
        })
        .collect::<Result<_, _>>()?;
    let finished =
        |r: &Option<RunResult>| r.as_ref().filter(|r| r.reaction.is_none()).and_then(cost);
    Ok(jobs
        .chunks(2)
        .zip(runs.chunks(2))
        .map(|(j, r)| {
            let (c, _, load) = SCENARIOS[j[0].1];
            let run = tuned.run(j[0].1, j[0].0, opts.seed);
            SweepPoint {
                rate_hz: j[0].0,
                configuration: c,
                load_kg: load,
                pid_mse_deg2: finished(&r[0]),
                robust_mse_deg2: finished(&r[1]),
                robust_spectral_radius: tuned.radii(Kind::Robust, &run, c),
            }
        })
        .collect())
}

/// Every scenario with every joint's friction scaled by each of
/// [`FRICTION_SCALES`], the tuned laws unchanged: where, as the
/// disturbance grows, the robust law overtakes the PID (or does not).
fn disturbance_sweep(
    catalog: &Catalog,
    opts: &ThesisConfig,
    tuned: &Tuned,
) -> Result<Vec<DisturbancePoint>, Error> {
    let laws = [Kind::Pid, Kind::PdFf, Kind::Robust];
    let jobs: Vec<(f64, usize, Kind)> = FRICTION_SCALES
        .iter()
        .flat_map(|&x| (0..SCENARIOS.len()).flat_map(move |s| laws.map(|k| (x, s, k))))
        .collect();
    let runs: Vec<Option<Vec<f64>>> = jobs
        .par_iter()
        .map(|&(x, s, k)| {
            let c = SCENARIOS[s].0;
            let run = Run {
                friction_scale: x,
                ..tuned.run(s, opts.rate_hz, opts.seed)
            };
            if refusal(&tuned.radii(k, &run, c)).is_some() {
                return Ok(None);
            }
            let r = simulate(catalog, &run, tuned.law(k), tuned.bounds_of(c))?;
            Ok(r.reaction.is_none().then(|| cost(&r)).flatten())
        })
        .collect::<Result<_, Error>>()?;
    Ok(jobs
        .chunks(3)
        .zip(runs.chunks(3))
        .map(|(j, r)| {
            let (c, _, load) = SCENARIOS[j[0].1];
            DisturbancePoint {
                friction_scale: j[0].0,
                configuration: c,
                load_kg: load,
                pid_mse_deg2: r[0].clone(),
                pd_ff_mse_deg2: r[1].clone(),
                robust_mse_deg2: r[2].clone(),
            }
        })
        .collect())
}

/// Section 5.1: its own robot, so its own tuning, on the unloaded case
/// (its PD+FF, then its saturation term from table 5.7's third row), then
/// the runs without and with load, supervised on the bounds' tube.
fn single_joint(
    catalog: &Catalog,
    opts: &ThesisConfig,
) -> Result<(Tuning, Vec<SingleJoint>), Error> {
    let rate = opts.rate_hz;
    let bench = model_of(catalog, "small-bench")?;
    let traj = single_joint_run(0.0, rate, 0).trajectory;
    let bounds = opts.bounds(catalog, &bench, &traj, 1)?;
    let supervised = |load| opts.plant(single_joint_run(load, rate, opts.seed), &bounds);
    let tune_run = Run {
        trace_every: 0,
        ..supervised(0.0)
    };
    let start = with_delta_f(initial(Kind::PdFf, &bounds, &tune_run), opts.delta_f);
    let pd_ff = tune(catalog, &tune_run, start, &bounds, None)?;
    let k33 = [RobustParams::table_5_7()[2].k33];
    let tuning = tune(
        catalog,
        &tune_run,
        robust_start(&pd_ff.law, &k33, &bounds, &tune_run),
        &bounds,
        None,
    )?;
    let runs = [0.0, THESIS_LOAD_KG]
        .par_iter()
        .map(|&load| {
            simulate(catalog, &supervised(load), &tuning.law, &bounds).map(|result| SingleJoint {
                load_kg: load,
                result,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((tuning, runs))
}

/// Chapter 5 in simulation: tune each controller once on configuration 1
/// without load, then run the four scenarios with those parameters
/// (`trials` seeds each, the four laws each), the rate sweep, the
/// disturbance sweep and section 5.1.
pub fn thesis(catalog: &Catalog, opts: &ThesisConfig) -> Result<ThesisResult, Error> {
    opts.check()?;
    let tuned = tune_all(catalog, opts)?;
    let (jobs, results) = run_trials(catalog, opts, &tuned)?;
    let trials = trial_records(opts, &jobs, &results);
    let scenarios = scenario_tables(opts, &tuned, &jobs, &results);
    let sweep = sweep(catalog, opts, &tuned)?;
    let disturbance_sweep = disturbance_sweep(catalog, opts, &tuned)?;
    let (single_joint_tuning, single_joint) = single_joint(catalog, opts)?;
    Ok(ThesisResult {
        rate_hz: opts.rate_hz,
        delta_f: opts.delta_f,
        summary: summary(&scenarios),
        pid_tuning: tuned.pid,
        pd_ff_tuning: tuned.pd_ff,
        robust_tuning: tuned.robust,
        scenarios,
        trials,
        sweep,
        disturbance_sweep,
        single_joint_tuning,
        single_joint,
    })
}
