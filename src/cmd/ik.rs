//! `mrr ik`: every joint solution of a tool pose or position within the
//! limits and free of collision, by the assembly's decomposition into
//! subproblems where it has one (`--explain` shows it), else by a seeded
//! multi-start search; one target, or a file of poses (`--poses`).

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, NumberList};
use crate::output::{Matrix4, Table, emit};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_kinematics::{Decomposition, IkSolver, IkTarget, Model, Pose, PoseIkOptions};
use mrr_report::Rounded;
use nalgebra::Vector3;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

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

#[derive(Debug, Serialize)]
pub struct Solution {
    pub q: Vec<f64>,
    pub position_error_m: f64,
    pub orientation_error_rad: f64,
    /// One of a continuum: an angle that does not matter here was set.
    pub singular: bool,
}

/// Where no solution was found: the least-squares answer of the
/// decomposition (for a target just out of reach).
#[derive(Debug, Serialize)]
pub struct Nearest {
    pub q: Vec<f64>,
    pub position_error_m: f64,
    pub orientation_error_rad: f64,
    pub least_squares: bool,
}

/// How the assembly's IK is solved (`--explain`).
#[derive(Debug, Serialize)]
pub struct ExplainDoc {
    pub assembly: String,
    /// `spherical-wrist`, `two-intersecting`, `position-3r` or `general`.
    pub family: &'static str,
    /// Solved from the tool towards the base.
    pub mirrored: bool,
    pub subproblems: Vec<String>,
    /// Neighbouring axes at q = 0: `[i, j, "meet" | "parallel" | "same" | "skew"]`.
    pub axes: Vec<(usize, usize, &'static str)>,
    /// The most solutions a target can have (0: no bound known).
    pub max_solutions: usize,
}

impl ExplainDoc {
    fn new(id: &str, d: &Decomposition) -> ExplainDoc {
        ExplainDoc {
            assembly: id.to_owned(),
            family: d.family.as_str(),
            mirrored: d.mirrored,
            subproblems: d.steps.clone(),
            axes: d.axes.clone(),
            max_solutions: d.max_solutions,
        }
    }
}

impl Table for ExplainDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{}: family {}{} (at most {} solutions)\naxes:",
            self.assembly,
            self.family,
            if self.mirrored {
                ", solved from the tool"
            } else {
                ""
            },
            if self.max_solutions > 0 {
                self.max_solutions.to_string()
            } else {
                "?".into()
            }
        );
        for (i, j, how) in &self.axes {
            let _ = write!(s, " {i}-{j} {how};");
        }
        s.push('\n');
        for (k, step) in self.subproblems.iter().enumerate() {
            let _ = writeln!(s, "{:>3}. {step}", k + 1);
        }
        s
    }
}

#[derive(Debug, Serialize)]
pub struct IkDoc {
    pub assembly: String,
    /// `pose` or `position`.
    pub kind: &'static str,
    /// The target: the 4x4 pose, or the position.
    pub target: serde_json::Value,
    pub starts: usize,
    pub seed: u64,
    pub tolerance: f64,
    /// Solutions left out because they collide.
    pub colliding: usize,
    /// `closed-form`, `search-1d`, `numeric` or `numeric-fallback`.
    pub method: &'static str,
    /// The decomposition's family (see `--explain`).
    pub family: &'static str,
    pub solutions: Vec<Solution>,
    /// With no solution: the decomposition's nearest answer, if any.
    pub nearest: Option<Nearest>,
    /// With `--poses`: the pose's line in the file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// With `--explain`: how the assembly's IK is solved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decomposition: Option<ExplainDoc>,
}

impl Table for IkDoc {
    fn table(&self) -> String {
        let mut s = self
            .decomposition
            .as_ref()
            .map(Table::table)
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{}{}: {} solution(s) of the {} target ({}, family {}{}){}",
            self.assembly,
            self.line.map(|l| format!(" line {l}")).unwrap_or_default(),
            self.solutions.len(),
            self.kind,
            self.method,
            self.family,
            if self.method.starts_with("numeric") {
                format!(", {} starts, seed {}", self.starts, self.seed)
            } else {
                String::new()
            },
            if self.colliding > 0 {
                format!(", {} colliding left out", self.colliding)
            } else {
                String::new()
            }
        );
        for (k, sol) in self.solutions.iter().enumerate() {
            let deg: Vec<String> = sol
                .q
                .iter()
                .map(|v| format!("{:8.3}", Rounded(v.to_degrees())))
                .collect();
            let _ = writeln!(
                s,
                "{:>3}  q = [{}] deg   errors {:.1e} m, {:.1e} rad{}",
                k + 1,
                deg.join(" "),
                sol.position_error_m,
                sol.orientation_error_rad,
                if sol.singular { "  (singular)" } else { "" }
            );
        }
        if let Some(n) = &self.nearest {
            let deg: Vec<String> =
                n.q.iter()
                    .map(|v| format!("{:8.3}", Rounded(v.to_degrees())))
                    .collect();
            let _ = writeln!(
                s,
                "nearest (least squares): q = [{}] deg   errors {:.1e} m, {:.1e} rad",
                deg.join(" "),
                n.position_error_m,
                n.orientation_error_rad
            );
        }
        s
    }
}

/// The target the arguments name, with every problem at once; `None`
/// when none is given (allowed with `--explain` or `--poses`).
fn target(a: &Args) -> Result<Option<IkTarget>, Failure> {
    let given = [
        a.pose.is_some(),
        a.target.is_some(),
        a.position.is_some(),
        a.poses.is_some(),
    ];
    let count = given.iter().filter(|&&g| g).count();
    if count > 1 || (count == 0 && !a.explain) {
        return Err(anyhow!("give exactly one of --pose, --target, --position and --poses").into());
    }
    if let Some(p) = &a.position {
        let [x, y, z] = p.0[..] else {
            return Err(anyhow!("--position: {} values, expected x,y,z", p.0.len()).into());
        };
        return Ok(Some(IkTarget::Position(Vector3::new(x, y, z))));
    }
    if let Some(p) = &a.pose {
        let [x, y, z, roll, pitch, yaw] = p.0[..] else {
            return Err(anyhow!(
                "--pose: {} values, expected x,y,z,roll,pitch,yaw",
                p.0.len()
            )
            .into());
        };
        return Ok(Some(IkTarget::Pose(Pose::from_xyz_rpy(
            [x, y, z],
            [roll, pitch, yaw],
        ))));
    }
    let Some(text) = a.target.as_deref() else {
        return Ok(None);
    };
    let m: Matrix4 = serde_json::from_str(text)
        .map_err(|e| anyhow!("--target: not a 4x4 matrix of numbers in JSON ({e})"))?;
    let pose =
        Pose::try_from_rows(&m).map_err(|problems| anyhow!("--target: {}", problems.join("; ")))?;
    Ok(Some(IkTarget::Pose(pose)))
}

/// The poses of a `--poses` file with their line numbers, or every bad
/// line's problem at once (file, line and field).
fn read_poses(path: &std::path::Path) -> Result<Vec<(usize, Pose)>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow!("--poses {}: cannot read it ({e})", path.display()))?;
    let (mut poses, mut problems) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let at = format!("{}:{}", path.display(), i + 1);
        let body = line.split('#').next().unwrap_or_default().trim();
        if body.is_empty() {
            continue;
        }
        let mut values = Vec::new();
        let mut bad = false;
        for (k, field) in body.split(',').enumerate() {
            match field.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => values.push(x),
                _ => {
                    problems.push(format!(
                        "{at}: field {} (`{}`) is not a finite number",
                        k + 1,
                        field.trim()
                    ));
                    bad = true;
                }
            }
        }
        if bad {
            continue;
        }
        match values.len() {
            6 => poses.push((
                i + 1,
                Pose::from_xyz_rpy(
                    [values[0], values[1], values[2]],
                    [values[3], values[4], values[5]],
                ),
            )),
            16 => {
                let mut m = [[0.0; 4]; 4];
                for (r, row) in m.iter_mut().enumerate() {
                    row.copy_from_slice(&values[4 * r..4 * r + 4]);
                }
                match Pose::try_from_rows(&m) {
                    Ok(p) => poses.push((i + 1, p)),
                    Err(e) => problems.push(format!("{at}: {}", e.join("; "))),
                }
            }
            n => problems.push(format!(
                "{at}: {n} fields, expected 16 (a 4x4 matrix, row-major) or 6 (x,y,z,roll,pitch,yaw)"
            )),
        }
    }
    if !problems.is_empty() {
        return Err(anyhow!(
            "--poses: {} bad line(s):\n  {}",
            problems.len(),
            problems.join("\n  ")
        )
        .into());
    }
    Ok(poses)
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
