//! `mrr screen`'s text: the summary first (counts by verdict, the top of
//! the ranking, the accepted), then the rows when they are few; its
//! progress bar; its HTML report.

use crate::failure::Failure;
use crate::output::Table;
use crate::output::folder::Folder;
use mrr_assembly::Enumeration;
use mrr_kinematics::Model;
use mrr_screening::{Screening, Verdict};
use std::fmt::Write as _;
use std::io::IsTerminal;

/// `mrr screen`'s document: the library's [`Screening`].
pub type ScreenDoc = Screening;

/// A screening of at most this many assemblies prints every row; a larger
/// one prints its summary and its accepted rows, and says where the rest is.
pub const FULL_ROWS: usize = 100;
/// The ranks and accepted rows a large screening prints.
pub const TOP: usize = 20;

impl Table for ScreenDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "layout {}: {} port assemblies, {} samples each, {} kinematic classes\n",
            self.layout,
            self.assemblies.len(),
            self.samples,
            self.classes.len()
        );
        let count = |v: Verdict| self.assemblies.iter().filter(|r| r.verdict == v).count();
        let _ = writeln!(
            s,
            "verdicts: {} accept, {} duplicate, {} reject",
            count(Verdict::Accept),
            count(Verdict::Duplicate),
            count(Verdict::Reject)
        );
        let _ = writeln!(s, "{}", self.ik_summary());
        let few = self.assemblies.len() <= FULL_ROWS;
        if let Some(r) = &self.ranking {
            let shown = if few {
                r.ranked.len()
            } else {
                TOP.min(r.ranked.len())
            };
            let _ = writeln!(
                s,
                "ranking ({}; cost the weighted mean of the terms' costs in parentheses, lower is better), {shown} of {}:",
                r.weights,
                r.ranked.len()
            );
            for e in r.ranked.iter().take(shown) {
                let _ = writeln!(
                    s,
                    "{:>4}  {:<30} cost {:.3}  {}",
                    e.rank, e.id, e.cost, e.why
                );
            }
        }
        // Accepted rows first, marked; the others after them when few.
        let accepted = self
            .assemblies
            .iter()
            .filter(|r| r.verdict == Verdict::Accept);
        let others = self
            .assemblies
            .iter()
            .filter(|r| r.verdict != Verdict::Accept);
        let rows: Vec<&mrr_screening::AssemblyResult> = if few {
            accepted.chain(others).collect()
        } else {
            accepted.take(TOP).collect()
        };
        let _ = writeln!(
            s,
            "  {:>5}  {:<30} {:<9} {:>4} {:>10} {:>8} {:>7} {:>6} {:>5}  reasons",
            "index", "id", "verdict", "rank", "manip med", "reach m", "vol m3", "free", "task"
        );
        for r in &rows {
            row(&mut s, r);
        }
        if !few {
            let _ = writeln!(
                s,
                "{} of {} rows shown (the accepted first, marked *); every row and field: --format json (or yaml), to a file with > FILE",
                rows.len(),
                self.assemblies.len()
            );
        }
        s
    }
}

/// One assembly's row, `*` before an accepted one.
fn row(s: &mut String, r: &mrr_screening::AssemblyResult) {
    let pct = |f: Option<f64>| f.map_or("-".to_owned(), |f| format!("{:.0}%", 100.0 * f));
    let _ = writeln!(
        s,
        "{} {:>5}  {:<30} {:<9} {:>4} {:>10.4} {:>8.3} {:>7.3} {:>6} {:>5}  {}",
        if r.verdict == Verdict::Accept {
            '*'
        } else {
            ' '
        },
        r.index,
        r.id,
        r.verdict,
        r.task_rank,
        r.manipulability.manipulability.median,
        r.reach,
        r.workspace_volume,
        pct(r.collision_free_fraction),
        pct(r.task.as_ref().map(|t| t.reachable_fraction)),
        r.reasons_and_warnings()
    );
}

/// A progress bar on a terminal's stderr, nothing otherwise.
pub fn progress(len: u64) -> Option<indicatif::ProgressBar> {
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

pub fn write_report(
    e: &Enumeration<'_>,
    out: &mut Folder,
    task_points: &[(String, nalgebra::Vector3<f64>)],
    doc: &Screening,
) -> Result<(), Failure> {
    let results = &doc.assemblies;
    for (name, text) in mrr_report::screening::THREE_FILES {
        out.write(name, text)?;
    }
    let tasks: Vec<(String, [f64; 3])> = task_points
        .iter()
        .map(|(n, p)| (n.clone(), [p.x, p.y, p.z]))
        .collect();
    out.write(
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
        out.write(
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
        out.write(&mrr_report::screening::page_path(r), &page)?;
    }
    Ok(())
}
