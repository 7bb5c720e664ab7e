//! Singular values of the task Jacobian without allocation: the square
//! roots of the eigenvalues of the k x k Gram matrix (k = min(rows, n) <= 6),
//! `J J^T` when rows <= n and `J^T J` otherwise, padded into a fixed 6 x 6.

use nalgebra::{Matrix3, Matrix6, Matrix6xX};

/// The task: which rows of the geometric Jacobian count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Task {
    /// Tool position: the 3 linear rows.
    Position,
    /// Tool pose: all 6 rows (metres and radians mixed, as is usual).
    Pose,
}

impl Task {
    /// Number of rows.
    pub fn rows(self) -> usize {
        match self {
            Task::Position => 3,
            Task::Pose => 6,
        }
    }
    /// The default of the issue: position for n <= 3, pose otherwise.
    pub fn default_for(n: usize) -> Self {
        if n <= 3 { Task::Position } else { Task::Pose }
    }
    /// `position` or `pose`.
    pub fn as_str(self) -> &'static str {
        match self {
            Task::Position => "position",
            Task::Pose => "pose",
        }
    }
}

impl std::fmt::Display for Task {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The `min(rows, n)` singular values of the task Jacobian, largest first,
/// into `out` (which is resized by the caller to that length).
pub fn singular_values(j: &Matrix6xX<f64>, task: Task, out: &mut [f64]) {
    let rows = task.rows();
    let n = j.ncols();
    let k = rows.min(n);
    // Entry (a, b) of the k x k Gram matrix.
    let gram = |a: usize, b: usize| -> f64 {
        if rows <= n {
            (0..n).map(|c| j[(a, c)] * j[(b, c)]).sum()
        } else {
            (0..rows).map(|r| j[(r, a)] * j[(r, b)]).sum()
        }
    };
    let mut ev = [0.0; 6];
    if k <= 3 {
        // Small Gram matrices take the 3 x 3 path: several times cheaper.
        let g = Matrix3::from_fn(|a, b| if a < k && b < k { gram(a, b) } else { 0.0 });
        ev[..3].copy_from_slice(g.symmetric_eigenvalues().as_slice());
    } else {
        let g = Matrix6::from_fn(|a, b| if a < k && b < k { gram(a, b) } else { 0.0 });
        ev.copy_from_slice(g.symmetric_eigenvalues().as_slice());
    }
    let ev = &mut ev[..if k <= 3 { 3 } else { 6 }];
    ev.sort_by(|a, b| b.total_cmp(a));
    for (o, l) in out.iter_mut().zip(&ev[..k]) {
        *o = l.max(0.0).sqrt();
    }
}

/// Numerical rank of singular values: those above `rel` times the largest
/// (and above an absolute floor of 1e-12).
pub fn rank(sv: &[f64], rel: f64) -> usize {
    let top = sv.first().copied().unwrap_or(0.0);
    sv.iter().filter(|&&s| s > (rel * top).max(1e-12)).count()
}
