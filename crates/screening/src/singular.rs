//! Singular values of the task Jacobian without allocation: the square
//! roots of the eigenvalues of the k x k Gram matrix (k = min(rows, n) <= 6),
//! `J J^T` when rows <= n and `J^T J` otherwise, padded into a fixed 6 x 6.

use nalgebra::{Matrix3, Matrix6, Matrix6xX};

/// The task: which rows of the geometric Jacobian count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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

/// The `min(rows, n)` singular values of the task Jacobian, largest first,
/// into `out` (which is resized by the caller to that length).
pub fn singular_values(j: &Matrix6xX<f64>, task: Task, out: &mut [f64]) {
    let rows = task.rows();
    let n = j.ncols();
    let k = rows.min(n);
    if k <= 3 {
        // Small Gram matrices take the 3 x 3 path: several times cheaper.
        let mut g = Matrix3::<f64>::zeros();
        for a in 0..k {
            for b in a..k {
                let mut s = 0.0;
                if rows <= n {
                    for c in 0..n {
                        s += j[(a, c)] * j[(b, c)];
                    }
                } else {
                    for r in 0..rows {
                        s += j[(r, a)] * j[(r, b)];
                    }
                }
                g[(a, b)] = s;
                g[(b, a)] = s;
            }
        }
        let mut e = g.symmetric_eigenvalues();
        let ev = e.as_mut_slice();
        ev.sort_by(|a, b| b.total_cmp(a));
        for (o, l) in out.iter_mut().zip(&ev[..k]) {
            *o = l.max(0.0).sqrt();
        }
        return;
    }
    let mut g = Matrix6::<f64>::zeros();
    if rows <= n {
        for a in 0..rows {
            for b in a..rows {
                let mut s = 0.0;
                for c in 0..n {
                    s += j[(a, c)] * j[(b, c)];
                }
                g[(a, b)] = s;
                g[(b, a)] = s;
            }
        }
    } else {
        for a in 0..n {
            for b in a..n {
                let mut s = 0.0;
                for r in 0..rows {
                    s += j[(r, a)] * j[(r, b)];
                }
                g[(a, b)] = s;
                g[(b, a)] = s;
            }
        }
    }
    let mut e = g.symmetric_eigenvalues();
    let ev = e.as_mut_slice();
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
