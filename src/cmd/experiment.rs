//! `mrr experiment thesis`: chapter 5 in simulation, as tables, JSON and an
//! HTML report.

use crate::args::Global;
use crate::failure::Failure;
use crate::output::folder::Folder;
use crate::output::{Table, emit};
use clap::Subcommand;
use mrr_catalog::Catalog;
use mrr_control::DeltaF;
use mrr_experiment::{ThesisConfig, ThesisResult};
use mrr_report::experiment::cell;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, Subcommand)]
pub enum Action {
    /// Chapter 5: tune PID and the robust law on configuration 1 without
    /// load, run the four scenarios of section 5.2 (tables 5.3-5.6) with
    /// seeded trials (appendix A), sweep the control rate, and simulate the
    /// single joint of section 5.1.
    Thesis(ThesisArgs),
    /// One simulated run of the controller a bounds file configures
    /// (`mrr bounds`): its assembly, every joint under control, its law,
    /// gains and rate, one period of its trajectory, the plant at 10 kHz
    /// with seeded encoder noise and friction. Exits 3 if it diverged.
    Run(RunArgs),
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Bounds file (YAML or JSON) from `mrr bounds`.
    #[arg(long, value_name = "FILE")]
    pub bounds: PathBuf,
    /// Load at the tool centre point, kg (at most the file's payload).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub load: f64,
    /// Seed of the trial: encoder noise and friction spread.
    #[arg(long, default_value_t = 1, value_parser = crate::args::seed)]
    pub seed: u64,
}

#[derive(Debug, clap::Args)]
pub struct ThesisArgs {
    /// Control rate of the tuning and the tables, Hz (divides 10 kHz).
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// Seeded trials per scenario and controller.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub trials: u32,
    /// Seed of the first trial.
    #[arg(long, default_value_t = 1, value_parser = crate::args::seed)]
    pub seed: u64,
    /// Rates of the sweep, Hz (each divides 10 kHz).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "50,100,250,500,1000",
        value_name = "HZ,..."
    )]
    pub sweep: Vec<f64>,
    /// Write the tables and figures as HTML into this folder: checked and
    /// created before the experiment; one with files mrr did not write is
    /// refused (docs/cli.md, "Folders mrr writes").
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Write the report even where its folder holds files mrr did not
    /// write or that were edited since (files mrr did not write are kept).
    #[arg(long, requires = "report")]
    pub force: bool,
    /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
    /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
    /// sign of the link velocity error, the reading that makes 4.20 hold).
    #[arg(long, default_value = "printed")]
    pub delta_f: DeltaF,
    /// Control periods between a reading and the torque it gives: 1 (the
    /// default), a bus loop that reads at one SYNC and applies at the
    /// next, as chapter 5's robot does; 0 for none.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(0..=1))]
    pub delay: u8,
    /// Time constant of a first-order filter on the differenced
    /// velocities, s: chapter 5's drives report a filtered velocity
    /// (default 0.005, assumed: a servo drive's usual filter); 0 for none.
    #[arg(long, default_value_t = mrr_experiment::VELOCITY_FILTER_S, allow_negative_numbers = true)]
    pub velocity_filter: f64,
    /// Bounds over the closed loop's region (the desired motion in an
    /// error tube and the trials' friction spread), every run supervised
    /// on the tube: a joint that leaves it ends its run. The tube as
    /// `mrr bounds --tube` takes it; given alone, `default` (10 deg,
    /// 1.25 A w, 400 A w^2).
    #[arg(long, value_name = "DEG,RAD/S,RAD/S^2", num_args = 0..=1, default_missing_value = "default")]
    pub tube: Option<super::bounds::TubeArg>,
    /// Start every run under way on the trajectory (link and motor
    /// velocities the desired ones at t = 0) instead of at rest: eq. 5.3
    /// starts at full speed, so a start at rest is a velocity step of A w.
    #[arg(long)]
    pub start_moving: bool,
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    match &a.action {
        Action::Thesis(a) => thesis(g, cat, a),
        Action::Run(a) => one_run(g, cat, a),
    }
}

/// What `experiment run` prints: the run and its result.
#[derive(Debug, serde::Serialize)]
struct RunReport {
    assembly: String,
    law: mrr_control::LawKind,
    rate_hz: f64,
    load_kg: f64,
    seed: u64,
    duration_s: f64,
    #[serde(flatten)]
    result: mrr_experiment::RunResult,
}

fn one_run(g: &Global, cat: &Catalog, a: &RunArgs) -> Result<(), Failure> {
    let file = crate::input::read_bounds(&a.bounds)?;
    let run = mrr_experiment::Run::from_file(&file, a.load, a.seed)
        .map_err(|e| anyhow::anyhow!("`{}`: {e}", a.bounds.display()))?;
    let law = mrr_experiment::Law::from_settings(&file.controller);
    let result = mrr_experiment::simulate(cat, &run, &law, &file.joints)
        .map_err(|e| anyhow::anyhow!("`{}`: {e}", a.bounds.display()))?;
    let stable = result.stable;
    emit(
        g.format,
        &RunReport {
            assembly: run.assembly,
            law: file.controller.law,
            rate_hz: run.rate_hz,
            load_kg: run.load_kg,
            seed: run.seed,
            duration_s: run.duration,
            result,
        },
    )?;
    if stable {
        Ok(())
    } else {
        Err(Failure::Reaction(anyhow::anyhow!(
            "the run diverged: a joint left 90 deg of its desired angle or a state went non-finite"
        )))
    }
}

impl Table for RunReport {
    fn table(&self) -> String {
        let r = &self.result;
        let mut s = format!(
            "{} with the {} at {} Hz, {} kg, seed {}, {} s: {}\n",
            self.assembly,
            match self.law {
                mrr_control::LawKind::Pid => "PID",
                mrr_control::LawKind::Robust => "robust law",
            },
            self.rate_hz,
            self.load_kg,
            self.seed,
            self.duration_s,
            if r.stable { "stable" } else { "diverged" }
        );
        let _ = writeln!(
            s,
            "  {:<6} {:>12} {:>14} {:>16} {:>18}",
            "joint", "MSE deg^2", "max |e| deg", "peak torque %", "variation N m/s"
        );
        for i in 0..r.mse_deg2.len() {
            let _ = writeln!(
                s,
                "  {:<6} {:>12.5} {:>14.4} {:>16.1} {:>18.2}",
                i + 1,
                r.mse_deg2[i],
                r.max_error_deg[i],
                100.0 * r.max_torque[i] / r.torque_limit[i],
                r.torque_variation[i]
            );
        }
        s
    }
}

fn thesis(g: &Global, cat: &Catalog, a: &ThesisArgs) -> Result<(), Failure> {
    let opts = ThesisConfig {
        rate_hz: a.rate,
        trials: a.trials as usize,
        seed: a.seed,
        sweep_hz: a.sweep.clone(),
        delta_f: a.delta_f,
        delay_periods: a.delay,
        velocity_filter_s: a.velocity_filter,
        // `--tube none` is no tube: the desired motion alone, unsupervised.
        tube: a
            .tube
            .map(|t| t.0)
            .filter(|t| *t != Some(mrr_control::Tube::NONE)),
        start_moving: a.start_moving,
    };
    opts.check()?;
    let folder = match &a.report {
        Some(dir) => Some(Folder::prepare(dir, "--report", a.force)?),
        None => None,
    };
    let r = mrr_experiment::thesis(cat, &opts).map_err(Failure::internal)?;
    if let Some(mut f) = folder {
        let page = mrr_report::experiment::page(&r).map_err(Failure::internal)?;
        f.write("index.html", &page)?;
    }
    emit(g.format, &r)?;
    // A trial that diverged or ended in a reaction (a joint left its tube)
    // is a run that did not do what was asked: its cell is null with the
    // reason, and the command says so by its exit code.
    let unfinished = r.trials.iter().filter(|t| !t.stable).count();
    if unfinished > 0 {
        return Err(Failure::Reaction(anyhow::anyhow!(
            "{unfinished} of {} trials did not run to their end (diverged, or a joint left its tube): see each cell's `ablation` reason",
            r.trials.len()
        )));
    }
    Ok(())
}

impl Table for ThesisResult {
    fn table(&self) -> String {
        let mut s = String::new();
        scenario_tables(&mut s, self);
        let m = &self.summary;
        let _ = writeln!(
            s,
            "of {} cells: robust beats PID in {}, beats its own PD+FF in {}, its torque variation within twice the PID's in {}; the simulated PID within 2x of the thesis's in {}",
            m.cells,
            m.robust_beats_pid,
            m.robust_beats_pd_ff,
            m.robust_variation_within_cap,
            m.pid_within_2x_of_thesis
        );
        sweep_tables(&mut s, self);
        single_joint_lines(&mut s, self);
        s
    }
}

/// Tables 5.3-5.6: a line per joint of each scenario.
fn scenario_tables(s: &mut String, r: &ThesisResult) {
    for (i, sc) in r.scenarios.iter().enumerate() {
        let _ = writeln!(
            s,
            "table 5.{}: {} at {} Hz (MSE deg^2; thesis in brackets; - : see the JSON's ablation reason)",
            i + 3,
            sc.title(),
            sc.rate_hz
        );
        let _ = writeln!(
            s,
            "  {:<5} {:>19} {:>8} {:>19} {:>9} {:>8} {:>17} {:>6} {:>6} {:>6} {:>5}",
            "joint",
            "PID",
            "PD+FF",
            "robust",
            "table 5.7",
            "impr %",
            "TV N m/s PID rob",
            "rho",
            "K33",
            "share",
            "tube"
        );
        for j in &sc.joints {
            let ab = &j.ablation;
            let _ = writeln!(
                s,
                "  {:<5} {:>9} [{:>7.4}] {:>8} {:>9} [{:>7.4}] {:>9} {:>8} {:>8} {:>8} {:>6.4} {:>6.3} {:>6} {:>5}",
                j.joint,
                cell(j.pid_mse_deg2, 4),
                j.thesis_pid_mse,
                cell(ab.pd_ff.mse_deg2, 4),
                cell(j.robust_mse_deg2, 4),
                j.thesis_robust_mse,
                cell(ab.thesis_5_7.mse_deg2, 4),
                cell(j.improvement_pct, 1),
                cell(j.pid_torque_variation, 2),
                cell(j.robust_torque_variation, 2),
                j.spectral_radius,
                j.k33,
                cell(j.robust_share, 3),
                cell(j.tube_ratio, 2)
            );
        }
    }
}

/// The friction and rate sweeps of configuration 1 without load.
fn sweep_tables(s: &mut String, r: &ThesisResult) {
    let _ = writeln!(
        s,
        "friction sweep, configuration 1 without load (MSE deg^2, joints 1-3; the tuned laws unchanged)"
    );
    let f = |m: &Option<Vec<f64>>| {
        m.as_ref().map_or_else(
            || "did not end".to_string(),
            |v| {
                v.iter()
                    .map(|x| format!("{x:.4}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            },
        )
    };
    for p in r
        .disturbance_sweep
        .iter()
        .filter(|p| p.configuration == 1 && p.load_kg == 0.0)
    {
        let _ = writeln!(
            s,
            "  x{:<5} PID {:<22}  PD+FF {:<22}  robust {}",
            p.friction_scale,
            f(&p.pid_mse_deg2),
            f(&p.pd_ff_mse_deg2),
            f(&p.robust_mse_deg2)
        );
    }
    let _ = writeln!(
        s,
        "rate sweep, configuration 1 without load (MSE deg^2, joints 1-3)"
    );
    for p in r
        .sweep
        .iter()
        .filter(|p| p.configuration == 1 && p.load_kg == 0.0)
    {
        let _ = writeln!(
            s,
            "  {:>6} Hz  PID {:<24}  robust {}",
            p.rate_hz,
            f(&p.pid_mse_deg2),
            f(&p.robust_mse_deg2)
        );
    }
}

/// Section 5.1: a line per load.
fn single_joint_lines(s: &mut String, r: &ThesisResult) {
    for sj in &r.single_joint {
        let r = &sj.result;
        if !r.stable {
            let _ = writeln!(s, "section 5.1, {} kg: diverged", sj.load_kg);
            continue;
        }
        let _ = writeln!(
            s,
            "section 5.1, {} kg: MSE {:.4} deg^2, max |error| {:.3} deg, max |torque| {:.3} of {:.3} N m",
            sj.load_kg, r.mse_deg2[0], r.max_error_deg[0], r.max_torque[0], r.torque_limit[0]
        );
    }
}
