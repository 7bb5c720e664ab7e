//! `mrr screen` and `mrr screen merge`.

use crate::Failure;
use crate::cli::Global;
use crate::input::read_text;
use crate::output::{Table, emit, stdout, write_file};
use anyhow::{Context, anyhow};
use clap::{Subcommand, ValueEnum};
use mrr_assembly::Enumeration;
use mrr_catalog::Catalog;
use mrr_kinematics::Model;
use mrr_screening::shard::ShardSpec;
use mrr_screening::shard::{Header, ShardFile};
use mrr_screening::{AssemblyResult, Screening, Settings, Shard, Task, Verdict, Weights};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub opts: ScreenOpts,
    #[command(subcommand)]
    pub sub: Option<ScreenSub>,
}

#[derive(Debug, clap::Args)]
pub struct ScreenOpts {
    /// Layout to screen.
    #[arg(long, default_value = "thesis")]
    pub layout: String,
    /// Joint-space samples per assembly (Halton sequence within limits).
    #[arg(long, default_value_t = 2048)]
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
    /// Voxel edge of the workspace volume, m.
    #[arg(long, default_value_t = 0.05)]
    pub voxel: f64,
    /// Inverse condition number below which a sample is near-singular.
    #[arg(long, default_value_t = 0.01)]
    pub near_singular: f64,
    /// Point-mass payload at the tool centre point for the torque check,
    /// kg (default: the task's `payload_kg`, else 0): a task point whose
    /// every solution found needs more than a joint's rated torque rejects
    /// the assembly; a joint over its rating elsewhere in the workspace is
    /// a warning.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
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
    #[arg(long, value_name = "N", requires = "shard")]
    pub shards: Option<u64>,
    /// Write the shard to FILE: Parquet when it ends in `.parquet` (a build
    /// with the cargo feature `parquet`), JSON lines when it ends in
    /// `.jsonl`.
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub out: Option<PathBuf>,
    /// Random samples of the coarse stage, which decides each assembly's
    /// generic task rank first; only those that reach it get the full
    /// sample, collision, task and torque treatment (0: all of them; off
    /// with --report, which plots every assembly).
    #[arg(long, value_name = "N", default_value_t = mrr_screening::COARSE_SAMPLES)]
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
    #[arg(long, value_name = "DIR", conflicts_with = "shard")]
    pub report: Option<PathBuf>,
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

/// `mrr screen`'s document: the library's [`Screening`].
pub type ScreenDoc = Screening;

impl Table for ScreenDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "layout {}: {} port assemblies, {} samples each, {} kinematic classes\n",
            self.layout,
            self.assemblies.len(),
            self.samples,
            self.classes.len()
        );
        let _ = writeln!(
            s,
            "{:>5}  {:<30} {:<9} {:>4} {:>10} {:>8} {:>7} {:>6} {:>5}  reasons",
            "index", "id", "verdict", "rank", "manip med", "reach m", "vol m3", "free", "task"
        );
        for r in &self.assemblies {
            let _ = writeln!(
                s,
                "{:>5}  {:<30} {:<9} {:>4} {:>10.4} {:>8.3} {:>7.3} {:>6} {:>5}  {}",
                r.index,
                r.id,
                r.verdict,
                r.task_rank,
                r.manipulability.manipulability.median,
                r.reach,
                r.workspace_volume,
                r.collision_free_fraction
                    .map_or("-".to_owned(), |f| format!("{:.0}%", 100.0 * f)),
                r.task.as_ref().map_or("-".to_owned(), |t| format!(
                    "{:.0}%",
                    100.0 * t.reachable_fraction
                )),
                r.reasons_and_warnings()
            );
        }
        let accepted: Vec<&str> = self
            .assemblies
            .iter()
            .filter(|r| r.verdict == Verdict::Accept)
            .map(|r| r.id.as_str())
            .collect();
        let _ = writeln!(
            s,
            "accepted: {}",
            if accepted.is_empty() {
                "none".into()
            } else {
                accepted.join(", ")
            }
        );
        if let Some(r) = &self.ranking {
            let _ = writeln!(
                s,
                "ranking ({}; cost the weighted mean of the terms' costs in parentheses, lower is better):",
                r.weights
            );
            for e in &r.ranked {
                let _ = writeln!(
                    s,
                    "{:>4}  {:<30} cost {:.3}  {}",
                    e.rank, e.id, e.cost, e.why
                );
            }
        }
        s
    }
}

/// The settings the options ask for; the library checks them.
fn settings(o: &ScreenOpts) -> Settings {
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

/// A progress bar on a terminal's stderr, nothing otherwise.
fn progress(len: u64) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let pb = indicatif::ProgressBar::new(len);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "screening {bar:40} {pos}/{len} assemblies, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    })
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
    let e = Enumeration::new(cat, &o.layout)?;
    let mut st = settings(o);
    st.count = e.len();
    let cfg = st.config(cat, o.report.is_some())?;
    // The scheduler's environment is read here, in the CLI; the library
    // takes it as a lookup.
    let shard: Option<Shard> = match o.shard {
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
        Some(ShardSpec::Auto) => Some(Shard::from_scheduler(&|k| std::env::var(k).ok(), o.shards)?),
    };
    let range = shard.map_or(0..e.len(), |s| s.range(e.len()));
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
    finish(g, st, results, ranking(o), |doc| match &o.report {
        Some(dir) => write_report(&e, dir, &cfg.task_points, doc),
        None => Ok(()),
    })
}

/// Where `--out` writes a shard, by the file's ending; refused up front
/// when the ending is neither, or Parquet was left out of this build.
enum ShardOut {
    JsonLines(PathBuf),
    Parquet(PathBuf),
}

impl ShardOut {
    fn of(path: &Path) -> Result<ShardOut, Failure> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("jsonl") => Ok(ShardOut::JsonLines(path.to_owned())),
            Some("parquet") if cfg!(feature = "parquet") => Ok(ShardOut::Parquet(path.to_owned())),
            Some("parquet") => Err(anyhow!(
                "--out {}: this mrr was built without Parquet; build it with `--features parquet`, or write `.jsonl`",
                path.display()
            )
            .into()),
            _ => Err(anyhow!(
                "--out {}: the file must end in `.parquet` or `.jsonl`",
                path.display()
            )
            .into()),
        }
    }
}

/// A shard: its header, then its results, as JSON lines on standard output
/// or in a file, or as Parquet. Each row's `verdict` is its own, before
/// duplicates, and it carries its `class_key`.
fn write_shard(
    s: &Shard,
    settings: Settings,
    results: &[AssemblyResult],
    out: Option<&ShardOut>,
) -> Result<(), Failure> {
    let header = Header {
        shard: s.to_string(),
        settings,
    };
    let rows: Vec<AssemblyResult> = results
        .iter()
        .map(|r| AssemblyResult {
            verdict: mrr_screening::shard_verdict(r),
            ..r.clone()
        })
        .collect();
    if let Some(ShardOut::Parquet(path)) = out {
        return write_parquet(path, &header, &rows);
    }
    #[derive(serde::Serialize)]
    struct Row<'a> {
        #[serde(flatten)]
        result: &'a AssemblyResult,
        class_key: String,
    }
    let mut text = serde_json::to_string(&header).map_err(Failure::internal)?;
    text.push('\n');
    for r in &rows {
        let row = Row {
            result: r,
            class_key: mrr_screening::class_key(r),
        };
        text.push_str(&serde_json::to_string(&row).map_err(Failure::internal)?);
        text.push('\n');
    }
    match out {
        Some(ShardOut::JsonLines(path)) => write_file(path, &text),
        _ => stdout(&text),
    }
}

#[cfg(feature = "parquet")]
fn write_parquet(path: &Path, header: &Header, rows: &[AssemblyResult]) -> Result<(), Failure> {
    let file = std::fs::File::create(path)
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    mrr_screening::parquet::write(std::io::BufWriter::new(file), header, rows)
        .with_context(|| format!("cannot write `{}`", path.display()))
        .map_err(Failure::internal)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(path: &Path, _: &Header, _: &[AssemblyResult]) -> Result<(), Failure> {
    // ShardOut::of has refused it already; this is the same answer.
    ShardOut::of(path).map(|_| ())
}

#[cfg(feature = "parquet")]
fn read_parquet(f: &Path) -> Result<ShardFile, Failure> {
    let file = std::fs::File::open(f).with_context(|| format!("cannot read `{}`", f.display()))?;
    Ok(mrr_screening::parquet::read(
        &f.display().to_string(),
        file,
    )?)
}

#[cfg(not(feature = "parquet"))]
fn read_parquet(f: &Path) -> Result<ShardFile, Failure> {
    Err(anyhow!(
        "{}: this mrr was built without Parquet; build it with `--features parquet`",
        f.display()
    )
    .into())
}

/// Classify, rank when asked, let `before` use the complete document (the
/// report), drop the kept samples, and emit: the one path for whole runs
/// and merged shards.
fn finish(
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

/// Read one shard file: Parquet, or JSON lines (its header line and one
/// result per line).
fn read_shard(f: &Path) -> Result<ShardFile, Failure> {
    if f.extension().and_then(|e| e.to_str()) == Some("parquet") {
        return read_parquet(f);
    }
    let text = read_text(f)?;
    let name = f.display().to_string();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines
        .next()
        .ok_or_else(|| anyhow!("{name}:1: empty shard file"))?;
    let header: Header =
        serde_json::from_str(head).with_context(|| format!("{name}:1: not a shard header"))?;
    let mut results = Vec::new();
    for (i, l) in lines {
        results.push(
            serde_json::from_str(l)
                .with_context(|| format!("{name}:{}: not an assembly result", i + 1))?,
        );
    }
    Ok(ShardFile {
        name,
        header,
        results,
    })
}

/// The weights to rank by, when `--rank` asks.
fn ranking(o: &ScreenOpts) -> Option<Weights> {
    o.rank.then(|| o.weights.unwrap_or_default())
}

/// A shard's results as they are read.
type Rows = Box<dyn Iterator<Item = Result<AssemblyResult, Failure>>>;

/// Open one shard file without reading its results: its header and an
/// iterator over them (JSON lines one line at a time, Parquet one row
/// group at a time).
fn open_shard(f: &Path) -> Result<(Header, Rows), Failure> {
    let name = f.display().to_string();
    let file = std::fs::File::open(f).with_context(|| format!("cannot read `{name}`"))?;
    if f.extension().and_then(|e| e.to_str()) == Some("parquet") {
        return open_parquet(&name, file);
    }
    use std::io::BufRead as _;
    let mut lines = std::io::BufReader::new(file)
        .lines()
        .enumerate()
        .filter(|(_, l)| l.as_ref().map_or(true, |l| !l.trim().is_empty()));
    let head = match lines.next() {
        Some((_, l)) => l.with_context(|| format!("cannot read `{name}`"))?,
        None => return Err(anyhow!("{name}:1: empty shard file").into()),
    };
    let header: Header =
        serde_json::from_str(&head).with_context(|| format!("{name}:1: not a shard header"))?;
    let rows = lines.map(move |(i, l)| -> Result<AssemblyResult, Failure> {
        let l = l.with_context(|| format!("cannot read `{name}`"))?;
        Ok(serde_json::from_str(&l)
            .with_context(|| format!("{name}:{}: not an assembly result", i + 1))?)
    });
    Ok((header, Box::new(rows)))
}

#[cfg(feature = "parquet")]
fn open_parquet(name: &str, file: std::fs::File) -> Result<(Header, Rows), Failure> {
    let (header, rows) = mrr_screening::parquet::open(name, file)?;
    Ok((header, Box::new(rows.map(|r| r.map_err(Failure::from)))))
}

#[cfg(not(feature = "parquet"))]
fn open_parquet(name: &str, _: std::fs::File) -> Result<(Header, Rows), Failure> {
    Err(
        anyhow!("{name}: this mrr was built without Parquet; build it with `--features parquet`")
            .into(),
    )
}

/// `screen merge --lines`: the shards streamed in index order through a
/// [`mrr_screening::shard::Merger`], each result written as it comes.
fn merge_lines(rank: Option<Weights>, files: &[PathBuf]) -> Result<(), Failure> {
    use mrr_screening::shard::{MergeError, Merger};
    use std::io::Write as _;
    let mut opened = Vec::with_capacity(files.len());
    for f in files {
        let (header, rows) = open_shard(f)?;
        opened.push((f.display().to_string(), header, rows));
    }
    let Some(first) = opened.first() else {
        return Err(MergeError::NoFiles.into());
    };
    let settings = first.1.settings.clone();
    for (name, h, _) in &opened {
        if h.settings != settings {
            return Err(MergeError::Settings {
                file: name.clone(),
                shard: h.shard.clone(),
            }
            .into());
        }
    }
    // In the order of the ranges the headers name; the merger checks the
    // indices themselves.
    let start = |h: &Header| -> u64 {
        h.shard
            .parse::<Shard>()
            .map_or(0, |s| s.range(settings.count).start)
    };
    opened.sort_by_key(|(_, h, _)| start(h));
    let mut merger = Merger::new(settings.clone(), rank.is_some());
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut line = |v: &dyn erased::Line| -> Result<(), Failure> {
        let text = v.json().map_err(Failure::internal)?;
        match writeln!(out, "{text}") {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure::internal(
                anyhow::Error::new(e).context("cannot write to standard output"),
            )),
            _ => Ok(()),
        }
    };
    line(&serde_json::json!({
        "layout": settings.layout,
        "samples": settings.samples,
        "settings": settings,
    }))?;
    for (_, _, rows) in opened {
        for r in rows {
            let mut r = merger.push(r?)?;
            r.samples.clear();
            line(&r)?;
        }
    }
    let merged = merger.finish()?;
    let ranking = rank.map(|w| mrr_screening::rank_accepted(&merged.accepted, &w));
    let mut tail = serde_json::json!({ "classes": merged.classes });
    if let Some(r) = ranking {
        tail["ranking"] = serde_json::to_value(r).map_err(Failure::internal)?;
    }
    line(&tail)?;
    match out.flush() {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure::internal(
            anyhow::Error::new(e).context("cannot write to standard output"),
        )),
        _ => Ok(()),
    }
}

/// Lines of `merge_lines`: anything serializable, behind one object-safe
/// trait so that one closure writes them all.
mod erased {
    pub trait Line {
        fn json(&self) -> serde_json::Result<String>;
    }
    impl<T: serde::Serialize> Line for T {
        fn json(&self) -> serde_json::Result<String> {
            serde_json::to_string(self)
        }
    }
}

fn merge(g: &Global, rank: Option<Weights>, files: &[PathBuf]) -> Result<(), Failure> {
    let shards = files
        .iter()
        .map(|f| read_shard(f))
        .collect::<Result<Vec<_>, _>>()?;
    let (st, results) = mrr_screening::shard::merge(shards)?;
    finish(g, st, results, rank, |_| Ok(()))
}

fn write_report(
    e: &Enumeration<'_>,
    dir: &Path,
    task_points: &[(String, nalgebra::Vector3<f64>)],
    doc: &Screening,
) -> Result<(), Failure> {
    let results = &doc.assemblies;
    let write = |rel: &str, text: &str| -> Result<(), Failure> {
        let path = dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create `{}`", parent.display()))?;
        }
        write_file(&path, text)
    };
    let mut ours = vec!["index.html", "assemblies", "urdf"];
    ours.extend(mrr_report::screening::THREE_FILES.iter().map(|f| f.0));
    crate::output::fresh_report_dir(dir, &ours)?;
    for (name, text) in mrr_report::screening::THREE_FILES {
        write(name, text)?;
    }
    let tasks: Vec<(String, [f64; 3])> = task_points
        .iter()
        .map(|(n, p)| (n.clone(), [p.x, p.y, p.z]))
        .collect();
    write(
        "index.html",
        &mrr_report::screening::summary(
            &doc.layout,
            doc.samples,
            results,
            &doc.classes,
            doc.ranking.as_ref(),
        ),
    )?;
    for r in results {
        let model = Model::new(&e.get(r.index)?)?;
        let skeleton = model.part_centres(&vec![0.0; model.dof()]);
        let urdf = format!("urdf/{}.urdf", r.index);
        write(
            &urdf,
            &mrr_urdf::to_string(&model, &mrr_urdf::ros_name(&r.id)).map_err(Failure::internal)?,
        )?;
        let page = mrr_report::screening::assembly_page(&mrr_report::screening::PageInput {
            result: r,
            skeleton,
            urdf,
            model: &model,
            tasks: tasks.clone(),
        })
        .map_err(Failure::internal)?;
        write(&mrr_report::screening::page_path(r), &page)?;
    }
    Ok(())
}
