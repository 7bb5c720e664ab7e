//! `mrr ik`: every distinct joint solution a seeded multi-start search
//! finds for a tool pose or position, within limits and free of collision.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, NumberList};
use crate::output::{Matrix4, Table, emit};
use anyhow::anyhow;
use mrr_catalog::Catalog;
use mrr_kinematics::{IkTarget, PoseIkOptions};
use nalgebra::Vector3;
use serde::Serialize;
use std::fmt::Write as _;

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
}

#[derive(Debug, Serialize)]
pub struct Solution {
    pub q: Vec<f64>,
    pub position_error_m: f64,
    pub orientation_error_rad: f64,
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
    /// `spherical-wrist` (the wrist in closed form) or `numeric`.
    pub method: &'static str,
    pub solutions: Vec<Solution>,
}

impl Table for IkDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{}: {} solution(s) of the {} target ({}) from {} starts (seed {}){}\n",
            self.assembly,
            self.solutions.len(),
            self.kind,
            self.method,
            self.starts,
            self.seed,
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
                .map(|v| format!("{:8.3}", v.to_degrees()))
                .collect();
            let _ = writeln!(
                s,
                "{:>3}  q = [{}] deg   errors {:.1e} m, {:.1e} rad",
                k + 1,
                deg.join(" "),
                sol.position_error_m,
                sol.orientation_error_rad
            );
        }
        s
    }
}

/// The target the arguments name, with every problem at once.
fn target(a: &Args) -> Result<IkTarget, Failure> {
    let given = [a.pose.is_some(), a.target.is_some(), a.position.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(anyhow!("give exactly one of --pose, --target and --position").into());
    }
    if let Some(p) = &a.position {
        let [x, y, z] = p.0[..] else {
            return Err(anyhow!("--position: {} values, expected x,y,z", p.0.len()).into());
        };
        return Ok(IkTarget::Position(Vector3::new(x, y, z)));
    }
    if let Some(p) = &a.pose {
        let [x, y, z, roll, pitch, yaw] = p.0[..] else {
            return Err(anyhow!(
                "--pose: {} values, expected x,y,z,roll,pitch,yaw",
                p.0.len()
            )
            .into());
        };
        return Ok(IkTarget::Pose(mrr_kinematics::Pose::from_xyz_rpy(
            [x, y, z],
            [roll, pitch, yaw],
        )));
    }
    let text = a.target.as_deref().unwrap_or_default();
    let m: Matrix4 = serde_json::from_str(text)
        .map_err(|e| anyhow!("--target: not a 4x4 matrix of numbers in JSON ({e})"))?;
    let pose = mrr_kinematics::Pose::try_from_rows(&m)
        .map_err(|problems| anyhow!("--target: {}", problems.join("; ")))?;
    Ok(IkTarget::Pose(pose))
}

/// Starts above which the search is refused (each start is up to 300
/// Jacobians).
const MAX_STARTS: usize = 1_000_000;

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    let (asm, model) = a.assembly.model(cat)?;
    let t = target(a)?;
    if a.starts == 0 || a.starts > MAX_STARTS {
        return Err(anyhow!("--starts {}: must be 1 to {MAX_STARTS}", a.starts).into());
    }
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        return Err(anyhow!("--tolerance {}: must be positive", a.tolerance).into());
    }
    let opts = PoseIkOptions {
        starts: a.starts,
        seed: a.seed,
        ..PoseIkOptions::default()
    };
    let (sols, colliding, method) =
        mrr_screening::ik_free(&model, &t, &opts, a.tolerance, !a.no_collision);
    let (kind, target) = match t {
        IkTarget::Pose(p) => ("pose", serde_json::json!(p.to_rows())),
        IkTarget::Position(p) => ("position", serde_json::json!([p.x, p.y, p.z])),
    };
    let doc = IkDoc {
        assembly: asm.id.clone(),
        kind,
        target,
        starts: a.starts,
        seed: a.seed,
        tolerance: a.tolerance,
        colliding,
        method: method.as_str(),
        solutions: sols
            .into_iter()
            .map(|s| Solution {
                q: s.q,
                position_error_m: s.position_error_m,
                orientation_error_rad: s.orientation_error_rad,
            })
            .collect(),
    };
    emit(g.format, &doc)?;
    if doc.solutions.is_empty() {
        return Err(Failure::NotFound(anyhow!(
            "no solution within {:e} from {} starts{}",
            a.tolerance,
            a.starts,
            if colliding > 0 {
                format!(" ({colliding} found collide)")
            } else {
                String::new()
            }
        )));
    }
    Ok(())
}
