//! `Model.ik`: targets and settings from Python, checked, and the
//! solutions back as dicts.

use crate::arrays::vector;
use crate::errors::{InputError, Problem, input_error, raise};
use crate::model::Model;
use mrr_kinematics::{IkTarget, Pose, PoseIkOptions};
use nalgebra::Vector3;
use numpy::ndarray::Array1;
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

impl Model {
    /// `ik(pose=...)` or `ik(position=...)`: the solutions of one target,
    /// without the GIL.
    pub(crate) fn ik_one<'py>(
        &self,
        py: Python<'py>,
        target: &IkTarget,
        opts: &PoseIkOptions,
        tolerance: f64,
        collision: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        let model = &*self.inner;
        let (sols, _colliding, _method) =
            py.detach(|| mrr_screening::ik_free(model, target, opts, tolerance, collision));
        let out = PyList::empty(py);
        for s in sols {
            out.append(solution(
                py,
                s.q,
                s.position_error_m,
                s.orientation_error_rad,
            )?)?;
        }
        Ok(out)
    }

    /// `ik(poses)`: one list of solutions per pose of an (n, 4, 4) array.
    pub(crate) fn ik_many<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        starts: i64,
        seed: i64,
        tolerance: f64,
        collision: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        let targets = pose_targets(poses)?;
        let opts = many_options(starts, seed, tolerance)?;
        let model = &*self.inner;
        let all = py.detach(|| solve_all(model, &targets, &opts, tolerance, collision));
        let out = PyList::empty(py);
        for sols in all {
            let list = PyList::empty(py);
            for (q, pe, oe) in sols {
                list.append(solution(py, q, pe, oe)?)?;
            }
            out.append(list)?;
        }
        Ok(out)
    }
}

/// One solution as Python sees it: {"q", "position_error_m",
/// "orientation_error_rad"}.
fn solution(
    py: Python<'_>,
    q: Vec<f64>,
    position_error_m: f64,
    orientation_error_rad: f64,
) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q", Array1::from(q).into_pyarray(py))?;
    d.set_item("position_error_m", position_error_m)?;
    d.set_item("orientation_error_rad", orientation_error_rad)?;
    Ok(d)
}

/// The target of `ik(pose=...)` or `ik(position=...)`: exactly one given.
pub(crate) fn ik_target(
    pose: Option<Bound<'_, PyAny>>,
    position: Option<Bound<'_, PyAny>>,
) -> PyResult<IkTarget> {
    match (pose, position) {
        (Some(p), None) => Ok(IkTarget::Pose(target_pose(&p)?)),
        (None, Some(p)) => {
            let v = vector("position", &p)?;
            let [x, y, z] = v[..] else {
                return Err(input_error(
                    "position",
                    format!("{} values, expected x, y, z", v.len()),
                ));
            };
            if v.iter().any(|x| !x.is_finite()) {
                return Err(input_error("position", "a value is not finite"));
            }
            Ok(IkTarget::Position(Vector3::new(x, y, z)))
        }
        _ => Err(input_error(
            "pose",
            "give exactly one of pose= and position=",
        )),
    }
}

/// The search settings of a one-target `ik`, each refused on its own.
pub(crate) fn one_options(starts: i64, seed: i64, tolerance: f64) -> PyResult<PoseIkOptions> {
    let Some(starts) = usize::try_from(starts)
        .ok()
        .filter(|s| (1..=MAX_STARTS).contains(s))
    else {
        return Err(input_error(
            "starts",
            format!("{starts}: must be 1 to {MAX_STARTS}"),
        ));
    };
    let Ok(seed) = u64::try_from(seed) else {
        return Err(input_error("seed", format!("{seed}: must not be negative")));
    };
    tolerance_ok(tolerance)?;
    Ok(PoseIkOptions {
        starts,
        seed,
        ..PoseIkOptions::default()
    })
}

/// The search settings of `ik(poses)`: starts and seed refused together.
fn many_options(starts: i64, seed: i64, tolerance: f64) -> PyResult<PoseIkOptions> {
    let (Some(starts), Ok(seed)) = (
        usize::try_from(starts)
            .ok()
            .filter(|s| (1..=MAX_STARTS).contains(s)),
        u64::try_from(seed),
    ) else {
        return Err(input_error(
            "starts",
            format!("starts {starts} must be 1 to {MAX_STARTS}, seed {seed} not negative"),
        ));
    };
    tolerance_ok(tolerance)?;
    Ok(PoseIkOptions {
        starts,
        seed,
        ..PoseIkOptions::default()
    })
}

fn tolerance_ok(tolerance: f64) -> PyResult<()> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(input_error(
            "tolerance",
            format!("{tolerance}: must be positive"),
        ));
    }
    Ok(())
}

/// The poses of an (n, 4, 4) array-like as targets, or an `InputError`
/// with a problem per pose that is not a rigid transform.
fn pose_targets(poses: &Bound<'_, PyAny>) -> PyResult<Vec<IkTarget>> {
    let arr = poses
        .extract::<numpy::PyArrayLike3<'_, f64, AllowTypeChange>>()
        .map_err(|_| input_error("poses", "an (n, 4, 4) array of numbers is needed"))?;
    let a = arr.as_array();
    let (n, r, c) = a.dim();
    if (r, c) != (4, 4) {
        return Err(input_error(
            "poses",
            format!("an (n, 4, 4) array is needed, ({n}, {r}, {c}) given"),
        ));
    }
    let mut targets = Vec::with_capacity(n);
    let (mut problems, mut texts) = (Vec::new(), Vec::new());
    for k in 0..n {
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = a[(k, i, j)];
            }
        }
        match Pose::try_from_rows(&m) {
            Ok(p) => targets.push(IkTarget::Pose(p)),
            Err(e) => {
                let field = format!("poses[{k}]");
                texts.push(format!("{field}: {}", e.join("; ")));
                problems.push(Problem::at(Some(field.as_str()), e.join("; ")));
            }
        }
    }
    if !problems.is_empty() {
        return Err(raise::<InputError>(texts.join("; "), problems));
    }
    Ok(targets)
}

/// Every target's solutions by one solver (and one collider) built once:
/// (q, position error, orientation error) each.
fn solve_all(
    model: &mrr_kinematics::Model,
    targets: &[IkTarget],
    opts: &PoseIkOptions,
    tolerance: f64,
    collision: bool,
) -> Vec<Vec<(Vec<f64>, f64, f64)>> {
    let mut solver = mrr_kinematics::IkSolver::new(model, opts, tolerance);
    let mut collider =
        collision.then(|| mrr_screening::Collider::new(model, mrr_screening::DEFAULT_MARGIN));
    targets
        .iter()
        .map(|t| {
            let r = solver.solve(t, &mut |q| {
                collider
                    .as_mut()
                    .is_none_or(|c| c.check(model, q).is_none())
            });
            (0..r.solutions)
                .map(|i| {
                    let (q, info) = solver.solution(i);
                    (
                        q.to_vec(),
                        info.position_error_m,
                        info.orientation_error_rad,
                    )
                })
                .collect()
        })
        .collect()
}

/// Starts above which an IK search is refused (each start is up to 300
/// Jacobians): `mrr ik`'s limit.
const MAX_STARTS: usize = 1_000_000;

/// A 4 x 4 array-like or a 6-vector as a pose.
fn target_pose(p: &Bound<'_, PyAny>) -> PyResult<Pose> {
    if let Ok(m) = p.extract::<PyArrayLike2<'_, f64, AllowTypeChange>>() {
        let a = m.as_array();
        if a.dim() != (4, 4) {
            return Err(input_error(
                "pose",
                format!(
                    "a 4 x 4 matrix is needed, {} x {} given",
                    a.nrows(),
                    a.ncols()
                ),
            ));
        }
        let rows: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
        return Pose::try_from_rows(&rows).map_err(|problems| {
            raise::<InputError>(
                format!("pose: {}", problems.join("; ")),
                problems
                    .iter()
                    .map(|m| Problem::at(Some("pose"), m.clone()))
                    .collect(),
            )
        });
    }
    let v = vector("pose", p).map_err(|_| {
        input_error(
            "pose",
            "a 4 x 4 matrix or x, y, z, roll, pitch, yaw is needed",
        )
    })?;
    let [x, y, z, roll, pitch, yaw] = v[..] else {
        return Err(input_error(
            "pose",
            format!("{} values, expected x, y, z, roll, pitch, yaw", v.len()),
        ));
    };
    if v.iter().any(|x| !x.is_finite()) {
        return Err(input_error("pose", "a value is not finite"));
    }
    Ok(Pose::from_xyz_rpy([x, y, z], [roll, pitch, yaw]))
}
