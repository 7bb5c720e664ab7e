//! `mrr.Model`: the kinematic model of one assembly (FK, Jacobians, DH,
//! URDF, IK).

use crate::arrays::{batch, joint_values, pose_array};
use crate::catalog::Catalog;
use crate::errors::{
    ModelError, Problem, assembly_error, error_chain, input_error, model_error, raise,
};
use crate::ik::{ik_target, one_options};
use nalgebra::Matrix6xX;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;

/// The kinematic model of one assembly: a serial chain of revolute joints
/// from the base to the tool centre point, in SI units.
#[pyclass(module = "mrr", frozen)]
pub(crate) struct Model {
    pub(crate) id: String,
    pub(crate) name: Option<String>,
    pub(crate) inner: Arc<mrr_kinematics::Model>,
}

#[pymethods]
impl Model {
    /// The model of `id` in `catalog`: a named assembly (`puma`), an id
    /// (`thesis:AA-RR-RR`) or `LAYOUT#INDEX`.
    #[new]
    fn new(catalog: &Catalog, id: &str) -> PyResult<Model> {
        let asm = mrr_assembly::resolve(&catalog.inner, id).map_err(|e| assembly_error(&e))?;
        let inner = mrr_kinematics::Model::new(&asm).map_err(|e| model_error(&e))?;
        Ok(Model {
            id: asm.id,
            name: asm.name,
            inner: Arc::new(inner),
        })
    }

    /// The assembly's id.
    #[getter]
    fn id(&self) -> &str {
        &self.id
    }

    /// The named assembly's name (`puma`), or `None` for an id.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Joint names, base to tool.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Joint ranges as an n x 2 array of [lower, upper], rad.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l: Vec<(f64, f64)> = self.inner.limits().collect();
        Array2::from_shape_fn((l.len(), 2), |(i, j)| if j == 0 { l[i].0 } else { l[i].1 })
            .into_pyarray(py)
    }

    /// The tool centre point's pose in the root frame at joint values `q`
    /// (rad): a 4 x 4 homogeneous transform, metres.
    #[pyo3(signature = (q, *, ignore_limits = false))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joint_values(&self.inner, "q", &q, ignore_limits)?;
        Ok(pose_array(py, &self.inner.tool_pose(&q)))
    }

    /// The geometric Jacobian at the tool centre point, in the root frame:
    /// 6 x n, rows vx vy vz wx wy wz.
    #[pyo3(signature = (q, *, ignore_limits = false))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joint_values(&self.inner, "q", &q, ignore_limits)?;
        let n = self.inner.dof();
        let mut jac = Matrix6xX::zeros(n);
        self.inner.jacobian(&q, &mut jac);
        Ok(Array2::from_shape_fn((6, n), |(i, j)| jac[(i, j)]).into_pyarray(py))
    }

    /// Tool poses at every row of the N x n array `Q`: an N x 4 x 4 array.
    /// Releases the GIL while it computes.
    #[pyo3(signature = (Q, *, ignore_limits = false))]
    #[allow(non_snake_case, reason = "Q is a matrix, as in the docs")]
    fn fk_many<'py>(
        &self,
        py: Python<'py>,
        Q: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let model = &*self.inner;
        batch(py, model, &Q, ignore_limits, (4, 4), |q, t| {
            let p = model.tool_pose(q);
            for i in 0..3 {
                for j in 0..3 {
                    t[4 * i + j] = p.rot[(i, j)];
                }
                t[4 * i + 3] = p.pos[i];
            }
            t[15] = 1.0;
        })
    }

    /// Jacobians at every row of the N x n array `Q`: an N x 6 x n array.
    /// Releases the GIL while it computes.
    #[pyo3(signature = (Q, *, ignore_limits = false))]
    #[allow(non_snake_case, reason = "Q is a matrix, as in the docs")]
    fn jacobian_many<'py>(
        &self,
        py: Python<'py>,
        Q: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let model = &*self.inner;
        let n = model.dof();
        // One Jacobian buffer per call; the rows are written one by one.
        let jac = std::sync::Mutex::new(Matrix6xX::zeros(n));
        batch(py, model, &Q, ignore_limits, (6, n), |q, t| {
            let mut jac = jac
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            model.jacobian(q, &mut jac);
            for i in 0..6 {
                for j in 0..n {
                    t[n * i + j] = jac[(i, j)];
                }
            }
        })
    }

    /// The DH table (standard, or modified/Craig with `modified=True`):
    /// {"convention", "rows": [{"a", "alpha", "d", "theta_offset"}],
    /// "base", "tool"}; lengths in m, angles in rad, base and tool as 4 x 4
    /// arrays.
    #[pyo3(signature = (modified = false))]
    fn dh<'py>(&self, py: Python<'py>, modified: bool) -> PyResult<Bound<'py, PyDict>> {
        let mut table = mrr_kinematics::DhTable::standard(&self.inner);
        if modified {
            table = table.to_modified();
        }
        let d = PyDict::new(py);
        d.set_item("convention", table.convention.as_str())?;
        let rows = PyList::empty(py);
        for r in &table.rows {
            let row = PyDict::new(py);
            row.set_item("a", r.a)?;
            row.set_item("alpha", r.alpha)?;
            row.set_item("d", r.d)?;
            row.set_item("theta_offset", r.theta_offset)?;
            rows.append(row)?;
        }
        d.set_item("rows", rows)?;
        d.set_item("base", pose_array(py, &table.base))?;
        d.set_item("tool", pose_array(py, &table.tool))?;
        Ok(d)
    }

    /// The URDF text (what `mrr urdf` writes), with the robot named
    /// `name` or, by default, as `mrr urdf` names it: a named assembly
    /// keeps its name, an id is made a valid ROS name.
    #[pyo3(signature = (name = None))]
    fn urdf(&self, name: Option<&str>) -> PyResult<String> {
        let name = name.map_or_else(
            || mrr_urdf::ros_name(self.name.as_deref().unwrap_or(&self.id)),
            str::to_owned,
        );
        mrr_urdf::to_string(&self.inner, &name).map_err(|e| {
            raise::<ModelError>(error_chain(&e), vec![Problem::at(None, e.to_string())])
        })
    }

    /// Every joint solution of a tool target, within the limits and
    /// (unless `collision=False`) free of self-collision and of the floor,
    /// as `mrr ik` finds them (the assembly's decomposition into
    /// subproblems where it has one, else a seeded multi-start search).
    /// Give one of `pose` (a 4 x 4 homogeneous transform, or x, y, z, roll,
    /// pitch, yaw with URDF's R = Rz(yaw) Ry(pitch) Rx(roll)) and `position`
    /// (x, y, z: the tool centre point only). Returns a list of {"q",
    /// "position_error_m", "orientation_error_rad"}, sorted by q, as
    /// `mrr ik`'s `solutions`. Or give `poses`, an (n, 4, 4) array of tool
    /// poses: one such list per pose, in order, by one solver built once
    /// (`mrr ik --poses`). Releases the GIL while it searches.
    #[pyo3(signature = (poses = None, *, pose = None, position = None, starts = 64, seed = 0, tolerance = 1e-9, collision = true))]
    #[allow(clippy::too_many_arguments, reason = "Python keyword arguments")]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        poses: Option<Bound<'py, PyAny>>,
        pose: Option<Bound<'py, PyAny>>,
        position: Option<Bound<'py, PyAny>>,
        starts: i64,
        seed: i64,
        tolerance: f64,
        collision: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        if let Some(poses) = poses {
            if pose.is_some() || position.is_some() {
                return Err(input_error(
                    "poses",
                    "give poses, or one of pose= and position=",
                ));
            }
            return self.ik_many(py, &poses, starts, seed, tolerance, collision);
        }
        let target = ik_target(pose, position)?;
        let opts = one_options(starts, seed, tolerance)?;
        self.ik_one(py, &target, &opts, tolerance, collision)
    }

    fn __repr__(&self) -> String {
        format!("Model({}, {} joints)", self.id, self.inner.dof())
    }
}
