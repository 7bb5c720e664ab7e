//! `mrr.Dynamics`: rigid-body dynamics of a model, with a payload.

use crate::arrays::joint_values;
use crate::errors::input_error;
use crate::model::Model;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use std::sync::Arc;

/// Rigid-body dynamics of a model (gravity along -z of the root frame),
/// with an optional point-mass payload at the tool centre point.
#[pyclass(module = "mrr")]
pub(crate) struct Dynamics {
    pub(crate) inner: mrr_dynamics::Rigid,
    pub(crate) n: usize,
    pub(crate) payload: f64,
    pub(crate) limits: Arc<mrr_kinematics::Model>,
}

#[pymethods]
impl Dynamics {
    /// The dynamics of `model` with `payload` kg at the tool centre point.
    #[new]
    #[pyo3(signature = (model, payload = 0.0))]
    fn new(model: &Model, payload: f64) -> PyResult<Dynamics> {
        if !(payload.is_finite() && payload >= 0.0) {
            return Err(input_error(
                "payload",
                format!("{payload} must be a finite mass >= 0 kg"),
            ));
        }
        let p = (payload > 0.0).then(|| mrr_dynamics::Payload::point(payload));
        Ok(Dynamics {
            inner: mrr_dynamics::Rigid::new(&model.inner, p.as_ref()),
            n: model.inner.dof(),
            payload,
            limits: Arc::clone(&model.inner),
        })
    }

    /// The payload, kg.
    #[getter]
    fn payload(&self) -> f64 {
        self.payload
    }

    /// Inverse dynamics (recursive Newton-Euler): the joint torques, N m,
    /// that give accelerations `qdd` at `q`, `qd`.
    #[pyo3(signature = (q, qd, qdd, *, ignore_limits = false))]
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        qd: Bound<'py, PyAny>,
        qdd: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joint_values(&self.limits, "q", &q, ignore_limits)?;
        let qd = joint_values(&self.limits, "qd", &qd, true)?;
        let qdd = joint_values(&self.limits, "qdd", &qdd, true)?;
        let mut tau = vec![0.0; self.n];
        self.inner.rnea(&q, &qd, &qdd, &mut tau);
        Ok(Array1::from(tau).into_pyarray(py))
    }

    /// The joint-space mass matrix at `q`, n x n, kg m^2.
    #[pyo3(signature = (q, *, ignore_limits = false))]
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joint_values(&self.limits, "q", &q, ignore_limits)?;
        let n = self.n;
        let m = self.inner.mass_matrix(&q);
        Ok(Array2::from_shape_fn((n, n), |(i, j)| m[(i, j)]).into_pyarray(py))
    }

    /// The gravity (and payload) torques at `q`, N m.
    #[pyo3(signature = (q, *, ignore_limits = false))]
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joint_values(&self.limits, "q", &q, ignore_limits)?;
        let mut tau = vec![0.0; self.n];
        self.inner.gravity_torques(&q, &mut tau);
        Ok(Array1::from(tau).into_pyarray(py))
    }

    /// The Coriolis and centrifugal torques at `q`, `qd`, N m.
    #[pyo3(signature = (q, qd, *, ignore_limits = false))]
    fn coriolis<'py>(
        &mut self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        qd: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joint_values(&self.limits, "q", &q, ignore_limits)?;
        let qd = joint_values(&self.limits, "qd", &qd, true)?;
        let mut tau = vec![0.0; self.n];
        self.inner.coriolis(&q, &qd, &mut tau);
        Ok(Array1::from(tau).into_pyarray(py))
    }

    /// Forward dynamics (articulated-body algorithm): the joint
    /// accelerations, rad/s^2, that torques `tau` give at `q`, `qd`.
    #[pyo3(signature = (q, qd, tau, *, ignore_limits = false))]
    fn forward<'py>(
        &mut self,
        py: Python<'py>,
        q: Bound<'py, PyAny>,
        qd: Bound<'py, PyAny>,
        tau: Bound<'py, PyAny>,
        ignore_limits: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joint_values(&self.limits, "q", &q, ignore_limits)?;
        let qd = joint_values(&self.limits, "qd", &qd, true)?;
        let tau = joint_values(&self.limits, "tau", &tau, true)?;
        let mut qdd = vec![0.0; self.n];
        if !self.inner.forward(&q, &qd, &tau, &mut qdd) {
            return Err(input_error("q", "the mass matrix is singular here"));
        }
        Ok(Array1::from(qdd).into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        format!("Dynamics({} joints, payload {} kg)", self.n, self.payload)
    }
}
