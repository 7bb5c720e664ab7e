//! `mrr screen` and `mrr screen merge`.

use crate::Failure;
use crate::args::{Global, ScreenOpts, ScreenSub, TaskRows};
use crate::output::{Table, emit};
use anyhow::{Context, anyhow};
use mrr_assembly::Enumeration;
use mrr_catalog::Catalog;
use mrr_kinematics::Model;
use mrr_screening::{AssemblyResult, Class, Config, Task};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::Path;

/// The settings a result depends on; shards must agree on them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub layout: String,
    pub samples: usize,
    pub task: Option<String>,
    pub task_points: String,
    pub collision: bool,
    pub voxel: f64,
    pub near_singular: f64,
    pub count: u64,
}

#[derive(Debug, Serialize)]
pub struct ScreenDoc {
    pub layout: String,
    pub samples: usize,
    pub settings: Settings,
    pub assemblies: Vec<AssemblyResult>,
    pub classes: Vec<Class>,
}

#[derive(Debug, Serialize, Deserialize)]
struct ShardHeader {
    shard: String,
    settings: Settings,
}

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
                "{:>5}  {:<30} {:<9} {:>4} {:>10.4} {:>8.3} {:>7.3} {:>5.0}% {:>4.0}%  {}",
                r.index,
                r.id,
                r.verdict,
                r.task_rank,
                r.manipulability.manipulability.median,
                r.reach,
                r.workspace_volume,
                100.0 * r.collision_free_fraction,
                100.0 * r.task.reachable_fraction,
                r.reasons.join("; ")
            );
        }
        let accepted: Vec<&str> = self
            .assemblies
            .iter()
            .filter(|r| r.verdict == "accept")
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
        s
    }
}

fn config(cat: &Catalog, o: &ScreenOpts, keep_samples: bool) -> Result<Config, Failure> {
    if o.samples == 0 {
        return Err(anyhow!("--samples: at least 1").into());
    }
    if !(o.voxel.is_finite() && o.voxel > 0.0) {
        return Err(anyhow!("--voxel: {} must be a positive length", o.voxel).into());
    }
    let task_points = match o.task_points.as_str() {
        "none" => Vec::new(),
        name => cat
            .tasks
            .get(name)
            .ok_or_else(|| {
                anyhow!(
                    "--task-points: the catalog has no task `{name}` (tasks: {})",
                    cat.tasks.keys().cloned().collect::<Vec<_>>().join(", ")
                )
            })?
            .points
            .iter()
            .map(|p| (p.name.clone(), p.position))
            .collect(),
    };
    Ok(Config {
        samples: o.samples,
        task: o.task.map(|t| match t {
            TaskRows::Position => Task::Position,
            TaskRows::Pose => Task::Pose,
        }),
        near_singular: o.near_singular,
        voxel: o.voxel,
        collision: !o.no_collision,
        task_points,
        keep_samples,
        ..Config::default()
    })
}

fn settings(o: &ScreenOpts, count: u64) -> Settings {
    Settings {
        layout: o.layout.clone(),
        samples: o.samples,
        task: o.task.map(|t| format!("{t:?}").to_lowercase()),
        task_points: o.task_points.clone(),
        collision: !o.no_collision,
        voxel: o.voxel,
        near_singular: o.near_singular,
        count,
    }
}

pub fn run(
    g: &Global,
    cat: &Catalog,
    o: &ScreenOpts,
    sub: Option<&ScreenSub>,
) -> Result<(), Failure> {
    if let Some(ScreenSub::Merge { files }) = sub {
        return merge(g, files);
    }
    let e = Enumeration::new(cat, &o.layout)?;
    let cfg = config(cat, o, o.report.is_some())?;
    let range = match &o.shard {
        Some(s) => {
            let (k, n) = s
                .split_once('/')
                .ok_or_else(|| anyhow!("--shard: `{s}` is not K/N"))?;
            let (k, n): (u64, u64) = (
                k.trim().parse().context("--shard: K")?,
                n.trim().parse().context("--shard: N")?,
            );
            mrr_screening::shard(e.len(), k, n)?
        }
        None => 0..e.len(),
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let pb = indicatif::ProgressBar::new(range.end - range.start);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "screening {bar:40} {pos}/{len} assemblies, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    });
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let results = mrr_screening::screen_range(&e, range.clone(), &cfg, &tick)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let st = settings(o, e.len());
    if let Some(s) = &o.shard {
        let mut out = serde_json::to_string(&ShardHeader {
            shard: s.clone(),
            settings: st,
        })
        .map_err(|e| Failure::Internal(e.into()))?;
        out.push('\n');
        for r in &results {
            out.push_str(&serde_json::to_string(r).map_err(|e| Failure::Internal(e.into()))?);
            out.push('\n');
        }
        crate::output::stdout(&out)?;
        return Ok(());
    }
    finish(g, st, results, |results, classes| match &o.report {
        Some(dir) => write_report(&e, dir, &o.layout, o.samples, results, classes),
        None => Ok(()),
    })
}

/// Classify, let `before` use the complete results (the report), drop the
/// kept samples, and emit: the one path for whole runs and merged shards.
fn finish(
    g: &Global,
    st: Settings,
    mut results: Vec<AssemblyResult>,
    before: impl FnOnce(&[AssemblyResult], &[Class]) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let classes = mrr_screening::classify(&mut results);
    before(&results, &classes)?;
    for r in &mut results {
        r.samples.clear();
    }
    emit(
        g.format,
        &ScreenDoc {
            layout: st.layout.clone(),
            samples: st.samples,
            settings: st,
            assemblies: results,
            classes,
        },
    )
}

fn merge(g: &Global, files: &[std::path::PathBuf]) -> Result<(), Failure> {
    let mut settings: Option<Settings> = None;
    let mut results: Vec<AssemblyResult> = Vec::new();
    for f in files {
        let text =
            std::fs::read_to_string(f).with_context(|| format!("cannot read `{}`", f.display()))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, head) = lines
            .next()
            .ok_or_else(|| anyhow!("{}:1: empty shard file", f.display()))?;
        let h: ShardHeader = serde_json::from_str(head)
            .with_context(|| format!("{}:1: not a shard header", f.display()))?;
        match &settings {
            None => settings = Some(h.settings),
            Some(s) if *s != h.settings => {
                return Err(anyhow!(
                    "{}:1: shard {} was screened with other settings than the first file",
                    f.display(),
                    h.shard
                )
                .into());
            }
            Some(_) => {}
        }
        for (i, l) in lines {
            let r: AssemblyResult = serde_json::from_str(l)
                .with_context(|| format!("{}:{}: not an assembly result", f.display(), i + 1))?;
            results.push(r);
        }
    }
    let st = settings.ok_or_else(|| anyhow!("no shard files"))?;
    results.sort_by_key(|r| r.index);
    for (i, r) in results.iter().enumerate() {
        if r.index != i as u64 {
            let what = if r.index < i as u64 {
                format!("assembly {} appears twice", r.index)
            } else {
                format!("assembly {i} is missing")
            };
            return Err(anyhow!("the shards do not cover the layout once: {what}").into());
        }
    }
    if results.len() as u64 != st.count {
        return Err(anyhow!(
            "the shards hold {} of {} assemblies",
            results.len(),
            st.count
        )
        .into());
    }
    finish(g, st, results, |_, _| Ok(()))
}

fn write_report(
    e: &Enumeration<'_>,
    dir: &Path,
    layout: &str,
    samples: usize,
    results: &[AssemblyResult],
    classes: &[Class],
) -> Result<(), Failure> {
    let write = |rel: &str, text: &str| -> Result<(), Failure> {
        let path = dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create `{}`", parent.display()))?;
        }
        std::fs::write(&path, text)
            .with_context(|| format!("cannot write `{}`", path.display()))?;
        Ok(())
    };
    write(
        "index.html",
        &mrr_report::screening::summary(layout, samples, results, classes),
    )?;
    for r in results {
        let asm = e.get(r.index)?;
        let model = Model::new(&asm)?;
        // The skeleton: the centre of every part at home, base to tool.
        let n = model.dof();
        let (mut frames, mut poses) = (
            vec![mrr_kinematics::Pose::IDENTITY; n],
            vec![mrr_kinematics::Pose::IDENTITY; model.parts.len()],
        );
        model.part_poses(&vec![0.0; n], &mut frames, &mut poses);
        let skeleton = model
            .parts
            .iter()
            .zip(&poses)
            .map(|(p, t)| {
                let c = t.transform_point(
                    &p.geometry
                        .as_ref()
                        .map_or(nalgebra::Vector3::zeros(), |g| g.center),
                );
                [c.x, c.y, c.z]
            })
            .collect();
        let urdf = format!("urdf/{}.urdf", r.index);
        write(
            &urdf,
            &mrr_urdf::to_string(&model, &r.id).map_err(|e| Failure::Internal(e.into()))?,
        )?;
        let page = mrr_report::screening::assembly_page(&mrr_report::screening::PageInput {
            result: r,
            skeleton,
            urdf,
        })
        .map_err(|e| Failure::Internal(e.into()))?;
        write(&mrr_report::screening::page_path(r), &page)?;
    }
    Ok(())
}
