//! The target of `mrr ik`: from `--pose`, `--target` or `--position`,
//! or the poses of a `--poses` file.

use super::Args;
use crate::failure::Failure;
use crate::output::Matrix4;
use anyhow::anyhow;
use mrr_kinematics::{IkTarget, Pose};
use nalgebra::Vector3;

/// The target the arguments name, with every problem at once; `None`
/// when none is given (allowed with `--explain` or `--poses`).
pub(super) fn target(a: &Args) -> Result<Option<IkTarget>, Failure> {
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
pub(super) fn read_poses(path: &std::path::Path) -> Result<Vec<(usize, Pose)>, Failure> {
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
