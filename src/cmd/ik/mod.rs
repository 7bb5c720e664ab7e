//! `mrr ik`: every joint solution of a tool pose or position within the
//! limits and free of collision, by the assembly's decomposition into
//! subproblems where it has one (`--explain` shows it), else by a seeded
//! multi-start search; one target, or a file of poses (`--poses`).
//!
//! `doc.rs` holds the reports and their tables, `target.rs` reads the
//! target and the `--poses` file.

mod doc;
mod target;

pub use doc::{ExplainDoc, IkDoc, Nearest, Solution};

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, NumberList};
use crate::output::{Table, emit};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_kinematics::{IkSolver, IkTarget, Model, PoseIkOptions};
use std::path::PathBuf;
use target::{read_poses, target};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Tool pose in the root frame: x,y,z (m), roll,pitch,yaw (rad; URDF's
    /// R = Rz(yaw) Ry(pitch) Rx(roll)).
    #[arg(long, value_name = "X,Y,Z,R,P,Y", allow_hyphen_values = true)]
    pub pose: Option<NumberList>,
    /// Tool pose as a 4x4 homogeneous matrix in JSON (rows).
    #[arg(long, value_name = "JSON")]
    pub target: Option<String>,
    /// Tool centre point position only: x,y,z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub position: Option<NumberList>,
    /// Starts of the multi-start search (Halton samples of the joint box),
    /// 1 to 10^6.
    #[arg(long, default_value_t = 64, value_parser = crate::args::count(1, MAX_STARTS as u64))]
    pub starts: usize,
    /// Seed: the starts begin at Halton index seed x starts.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// A solution's largest error, m and rad.
    #[arg(long, default_value_t = 1e-9)]
    pub tolerance: f64,
    /// Keep solutions that collide (parts meeting or a part below the floor).
    #[arg(long)]
    pub no_collision: bool,
    /// A file of tool poses, one a line, CSV: 16 numbers (the 4x4 matrix,
    /// row-major) or 6 (x,y,z,roll,pitch,yaw as --pose takes them); blank
    /// lines and lines from `#` are skipped. One report per pose, in order
    /// (with --format json, one JSON object a line).
    #[arg(long, value_name = "FILE")]
    pub poses: Option<PathBuf>,
    /// Say how the assembly's IK is solved: its family (by which axes
    /// meet or are parallel) and the subproblems, in order; without a
    /// target, only that.
    #[arg(long)]
    pub explain: bool,
}

/// Starts above which the search is refused (each start is up to 300
/// Jacobians).
const MAX_STARTS: usize = 1_000_000;

/// One target's report, by the solver built once for the assembly.
fn solve_one(
    id: &str,
    a: &Args,
    model: &Model,
    solver: &mut IkSolver<'_>,
    collider: &mut Option<mrr_screening::Collider>,
    t: &IkTarget,
    line: Option<usize>,
) -> IkDoc {
    let mut colliding = 0;
    let report = solver.solve(t, &mut |q| {
        let ok = collider
            .as_mut()
            .is_none_or(|c| c.check(model, q).is_none());
        colliding += usize::from(!ok);
        ok
    });
    let (kind, target) = match t {
        IkTarget::Pose(p) => ("pose", serde_json::json!(p.to_rows())),
        IkTarget::Position(p) => ("position", serde_json::json!([p.x, p.y, p.z])),
    };
    IkDoc {
        assembly: id.to_owned(),
        kind,
        target,
        starts: a.starts,
        seed: a.seed,
        tolerance: a.tolerance,
        colliding,
        method: report.method.as_str(),
        family: solver.decomposition().family.as_str(),
        solutions: (0..report.solutions)
            .map(|i| {
                let (q, info) = solver.solution(i);
                Solution {
                    q: q.to_vec(),
                    position_error_m: info.position_error_m,
                    orientation_error_rad: info.orientation_error_rad,
                    singular: info.singular,
                }
            })
            .collect(),
        nearest: solver.nearest().map(|(q, info)| Nearest {
            q: q.to_vec(),
            position_error_m: info.position_error_m,
            orientation_error_rad: info.orientation_error_rad,
            least_squares: true,
        }),
        line,
        decomposition: a
            .explain
            .then(|| ExplainDoc::new(id, solver.decomposition())),
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (asm, model) = a.assembly.model(cat)?;
    let t = target(a)?;
    if a.starts == 0 || a.starts > MAX_STARTS {
        return Err(anyhow!("--starts {}: must be 1 to {MAX_STARTS}", a.starts).into());
    }
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        return Err(anyhow!("--tolerance {}: must be positive", a.tolerance).into());
    }
    let poses = a.poses.as_deref().map(read_poses).transpose()?;
    let opts = PoseIkOptions {
        starts: a.starts,
        seed: a.seed,
        ..PoseIkOptions::default()
    };
    let mut solver = IkSolver::new(&model, &opts, a.tolerance);
    if a.explain && t.is_none() && poses.is_none() {
        return emit(g.format, &ExplainDoc::new(&asm.id, solver.decomposition()));
    }
    let mut collider = (!a.no_collision)
        .then(|| mrr_screening::Collider::new(&model, mrr_screening::DEFAULT_MARGIN));
    if let Some(poses) = poses {
        // One report per pose, as it is solved: JSON one object a line.
        let mut missed = 0;
        let mut out = String::new();
        for (k, (line, pose)) in poses.iter().enumerate() {
            let doc = solve_one(
                &asm.id,
                a,
                &model,
                &mut solver,
                &mut collider,
                &IkTarget::Pose(*pose),
                Some(*line),
            );
            missed += usize::from(doc.solutions.is_empty());
            match g.format {
                crate::args::Format::Json => {
                    out.push_str(&serde_json::to_string(&doc).map_err(Failure::internal)?);
                    out.push('\n');
                }
                crate::args::Format::Yaml => {
                    out.push_str("---\n");
                    out.push_str(&serde_yaml::to_string(&doc).map_err(Failure::internal)?);
                }
                crate::args::Format::Table => out.push_str(&doc.table()),
            }
            if out.len() > 1 << 16 || k + 1 == poses.len() {
                crate::output::stdout(&out)?;
                out.clear();
            }
        }
        if missed > 0 {
            return Err(Failure::NotFound(anyhow!(
                "{missed} of {} pose(s) have no solution within {:e}",
                poses.len(),
                a.tolerance
            )));
        }
        return Ok(());
    }
    let t = t.expect("a target or --poses, checked above");
    let doc = solve_one(&asm.id, a, &model, &mut solver, &mut collider, &t, None);
    emit(g.format, &doc)?;
    if doc.solutions.is_empty() {
        return Err(Failure::NotFound(anyhow!(
            "no solution within {:e}{}",
            a.tolerance,
            if doc.colliding > 0 {
                format!(" ({} found collide)", doc.colliding)
            } else {
                String::new()
            }
        )));
    }
    Ok(())
}
