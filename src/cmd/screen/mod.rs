//! `mrr screen` and `mrr screen merge`: the options, their limits and the
//! run. `shard.rs` reads and writes shard files, `table.rs` renders the
//! result and the report.

mod shard;
mod table;

use crate::args::{Global, count, real};
use crate::failure::Failure;
use crate::output::emit;
use crate::output::folder::Folder;
use anyhow::anyhow;
use clap::{Subcommand, ValueEnum};
use mrr_assembly::Enumeration;
use mrr_catalog::Catalog;
use mrr_screening::shard::ShardSpec;
use mrr_screening::{AssemblyResult, Screening, Settings, Shard, Task, Weights};
use shard::{ShardOut, merge, merge_lines, write_shard};
use std::path::PathBuf;
use table::{progress, write_report};

/// The most joint-space samples per assembly.
pub const MAX_SAMPLES: u64 = 10_000_000;
/// The most coarse-stage samples per assembly.
pub const MAX_COARSE: u64 = 1_000_000;
/// Samples (coarse and full) times assemblies above which a run asks for
/// `--yes`: `--layout arm6` at the defaults is 1.8e8 and runs about 3
/// minutes on 2 cores.
pub const WORK_LIMIT: u64 = 200_000_000;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub opts: ScreenArgs,
    #[command(subcommand)]
    pub sub: Option<ScreenSub>,
}

#[derive(Debug, clap::Args)]
pub struct ScreenArgs {
    /// Layout to screen.
    #[arg(long, default_value = "thesis")]
    pub layout: String,
    /// Joint-space samples per assembly (Halton sequence within limits),
    /// 1 to 10^7.
    #[arg(long, default_value_t = 2048, value_parser = count(1, MAX_SAMPLES))]
    pub samples: usize,
    /// Task rows of the Jacobian: position, or pose (default: position for
    /// n <= 3 joints, pose otherwise).
    #[arg(long, value_enum)]
    pub task: Option<TaskRows>,
    /// Task points of the catalog to reach, or `none`.
    #[arg(long, default_value = "back-seat")]
    pub task_points: String,
    /// Skip self-collision checks.
    #[arg(long)]
    pub no_collision: bool,
    /// Voxel edge of the workspace volume, m, 0.001 to 1.
    #[arg(long, default_value_t = 0.05, value_parser = real(0.001, 1.0, false))]
    pub voxel: f64,
    /// Inverse condition number below which a sample is near-singular,
    /// above 0 and at most 1.
    #[arg(long, default_value_t = 0.01, value_parser = real(0.0, 1.0, true))]
    pub near_singular: f64,
    /// Point-mass payload at the tool centre point for the torque check,
    /// kg (default: the task's `payload_kg`, else 0): a task point whose
    /// every solution found needs more than a joint's rated torque rejects
    /// the assembly; a joint over its rating elsewhere in the workspace is
    /// a warning. 0 to 1000 kg.
    #[arg(long, value_name = "KG")]
    pub payload: Option<f64>,
    /// Process only the K-th of N index ranges and write JSON lines (to
    /// standard output, or to --out).
    /// `auto` takes K and N from a Slurm job array (SLURM_ARRAY_TASK_ID,
    /// _MIN, _MAX or _COUNT) or a Kubernetes Indexed Job
    /// (JOB_COMPLETION_INDEX, with --shards N).
    #[arg(long, value_name = "K/N|auto")]
    pub shard: Option<ShardSpec>,
    /// The number of shards for `--shard auto` (a Kubernetes Job's
    /// completions; with Slurm, checked against the array).
    #[arg(long, value_name = "N", requires = "shard", value_parser = count(1, u64::MAX))]
    pub shards: Option<usize>,
    /// Write the shard to FILE: Parquet when it ends in `.parquet` (a build
    /// with the cargo feature `parquet`), JSON lines when it ends in
    /// `.jsonl`.
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub out: Option<PathBuf>,
    /// Random samples of the coarse stage, which decides each assembly's
    /// generic task rank first; only those that reach it get the full
    /// sample, collision, task and torque treatment (0: all of them; off
    /// with --report, which plots every assembly). 0 to 10^6.
    #[arg(long, value_name = "N", default_value_t = mrr_screening::COARSE_SAMPLES, value_parser = count(0, MAX_COARSE))]
    pub coarse: usize,
    /// Where the layout's key twists reject a port assembly, try every
    /// other quarter turn its ports allow at one mate at a time; the port
    /// choice passes when one does, and the record names those that do.
    #[arg(long)]
    pub twist_search: bool,
    /// Rank the accepted assemblies by a weighted cost of mass, module
    /// count, worst torque margin, manipulability at the task and reach
    /// margin (docs/cli.md, "Ranking").
    #[arg(long)]
    pub rank: bool,
    /// The ranking's weights: NAME=W,... with names mass, modules, torque,
    /// manipulability, reach (unnamed terms weigh 1).
    #[arg(long, value_name = "NAME=W,...", requires = "rank")]
    pub weights: Option<Weights>,
    /// Write a static HTML report to this folder (not with --shard: a
    /// report needs every assembly; write it from `screen merge`'s result
    /// by running the whole layout).
    /// The folder is checked and created before the screening, and one
    /// with files mrr did not write is refused (docs/cli.md, "Folders mrr
    /// writes").
    #[arg(long, value_name = "DIR", conflicts_with = "shard")]
    pub report: Option<PathBuf>,
    /// Write the report even where its folder holds files mrr did not
    /// write or that were edited since (files mrr did not write are kept).
    #[arg(long, requires = "report")]
    pub force: bool,
    /// Run even when samples times assemblies passes 2 x 10^8 (about 3
    /// minutes of 2 cores per 2 x 10^8).
    #[arg(long)]
    pub yes: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TaskRows {
    /// The 3 linear rows.
    Position,
    /// All 6 rows.
    Pose,
}

impl TaskRows {
    fn task(self) -> Task {
        match self {
            TaskRows::Position => Task::Position,
            TaskRows::Pose => Task::Pose,
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum ScreenSub {
    /// Join the outputs of `--shard` runs into one result.
    Merge {
        /// Shard files, in any order: Parquet (`.parquet`) or JSON lines.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Stream: JSON lines as the shards are read, in index order: a
        /// header `{"layout", "samples", "settings"}`, one classified
        /// assembly per line, then `{"classes": [{"name", "size"}],
        /// "ranking"}`. Memory grows with the classes and the accepted
        /// assemblies, not with all of them (--format does not apply).
        #[arg(long)]
        lines: bool,
        /// Rank the accepted assemblies (as `screen --rank`).
        #[arg(long)]
        rank: bool,
        /// The ranking's weights (as `screen --weights`).
        #[arg(long, value_name = "NAME=W,...", requires = "rank")]
        weights: Option<Weights>,
    },
}

/// The settings the options ask for; the library checks them.
fn settings(o: &ScreenArgs) -> Settings {
    Settings {
        layout: o.layout.clone(),
        samples: o.samples,
        task: o.task.map(|t| t.task().as_str().to_owned()),
        task_points: o.task_points.clone(),
        collision: !o.no_collision,
        voxel: o.voxel,
        near_singular: o.near_singular,
        payload_kg: o.payload,
        coarse: o.coarse,
        twist_search: o.twist_search,
        count: 0,
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    if let Some(ScreenSub::Merge {
        files,
        lines,
        rank,
        weights,
    }) = &a.sub
    {
        let rank = rank.then(|| weights.unwrap_or_default());
        return if *lines {
            merge_lines(rank, files)
        } else {
            merge(g, rank, files)
        };
    }
    let o = &a.opts;
    let out = o.out.as_deref().map(ShardOut::of).transpose()?;
    let e = Enumeration::new(cat, &o.layout).map_err(|e| crate::input::named(cat, e))?;
    let mut st = settings(o);
    st.count = e.len();
    let cfg = st.config(cat, o.report.is_some())?;
    let shard = shard(o)?;
    let range = shard.map_or(0..e.len(), |s| s.range(e.len()));
    within_work(o, range.end - range.start, cfg.coarse)?;
    // Every output is checked, and created, before the work.
    if let Some(p) = &o.out {
        crate::output::check_writable("--out", p)?;
    }
    let mut folder = match &o.report {
        Some(dir) => Some(Folder::prepare(dir, "--report", o.force)?),
        None => None,
    };
    let bar = progress(range.end - range.start);
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let results = mrr_screening::screen_range(&e, range, &cfg, &tick)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(s) = &shard {
        return write_shard(s, st, &results, out.as_ref());
    }
    finish(g, st, results, ranking(o), |doc| match &mut folder {
        Some(f) => write_report(&e, f, &cfg.task_points, doc),
        None => Ok(()),
    })
}

/// Refuse a run whose samples times assemblies passes [`WORK_LIMIT`]
/// unless `--yes`, with the estimate.
fn within_work(o: &ScreenArgs, assemblies: u64, coarse: usize) -> Result<(), Failure> {
    let per = o.samples as u64 + coarse as u64;
    let work = per.saturating_mul(assemblies);
    if work <= WORK_LIMIT || o.yes {
        return Ok(());
    }
    // 2e8 samples take about 3 minutes of this machine's 2 cores.
    let minutes = work as f64 / WORK_LIMIT as f64 * 3.0;
    Err(anyhow!(
        "{assemblies} assemblies x {per} samples = {work:.3e} samples, over the {WORK_LIMIT:.0e} that asks for --yes (about {minutes:.0} minutes on 2 cores); add --yes to run it, or lower --samples or --coarse",
        work = work as f64,
        WORK_LIMIT = WORK_LIMIT as f64,
    )
    .into())
}

/// The shard to screen: `K/N`, or from the scheduler's environment, read
/// here in the CLI (the library takes it as a lookup).
fn shard(o: &ScreenArgs) -> Result<Option<Shard>, Failure> {
    let shards = o.shards.map(|n| n as u64);
    Ok(match o.shard {
        None => {
            if o.shards.is_some() {
                return Err(anyhow!("--shards N goes with --shard auto").into());
            }
            None
        }
        Some(ShardSpec::Fixed(s)) => {
            if o.shards.is_some() {
                return Err(anyhow!("--shards N goes with --shard auto, not with K/N").into());
            }
            Some(s)
        }
        Some(ShardSpec::Auto) => Some(Shard::from_scheduler(&|k| std::env::var(k).ok(), shards)?),
    })
}

/// Classify, rank when asked, let `before` use the complete document (the
/// report), drop the kept samples, and emit: the one path for whole runs
/// and merged shards.
pub fn finish(
    g: &Global,
    st: Settings,
    results: Vec<AssemblyResult>,
    rank: Option<Weights>,
    before: impl FnOnce(&Screening) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let mut doc = Screening::new(st, results);
    if let Some(w) = rank {
        doc.rank(&w);
    }
    before(&doc)?;
    doc.drop_samples();
    emit(g.format, &doc)
}

/// The weights to rank by, when `--rank` asks.
fn ranking(o: &ScreenArgs) -> Option<Weights> {
    o.rank.then(|| o.weights.unwrap_or_default())
}
