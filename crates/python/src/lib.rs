//! `mrr._native`: the Python bindings of mrr's library crates. The Python
//! package `mrr` (`python/mrr/__init__.py`) re-exports everything here and
//! adds the pure-Python helpers (the screening result and its `to_pandas`).
//!
//! Arrays cross the boundary as numpy arrays of float64 (other numeric
//! inputs are converted); long calls (bounds, screening, IK, batch FK)
//! release the GIL. Every library error becomes a subclass of
//! `mrr.Error` (itself a `ValueError`) that carries the library's located
//! message and its problems as a list of dicts with `file`, `line`,
//! `column`, `field` and `message` (`None` where a problem has no such
//! place).

use mrr_kinematics::{IkTarget, Pose, PoseIkOptions};
use nalgebra::{Matrix6xX, Vector3};
use numpy::ndarray::{Array1, Array2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLike1, PyArrayLike2,
    PyArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;

create_exception!(
    // `mrr`, not the extension's own module: tracebacks and `repr` name
    // the public `mrr.Error`, where users import it from.
    mrr,
    Error,
    PyValueError,
    "Every error of mrr: a ValueError with the located message and `.problems`."
);
create_exception!(
    mrr,
    CatalogError,
    Error,
    "A catalog that cannot be loaded: each problem names its file, line, column and field."
);
create_exception!(
    mrr,
    AssemblyError,
    Error,
    "An assembly id, layout or index that the catalog does not have, or that does not parse."
);
create_exception!(
    mrr,
    ModelError,
    Error,
    "An assembly whose kinematic model cannot be built (not a serial chain, say)."
);
create_exception!(
    mrr,
    InputError,
    Error,
    "An argument out of range: a wrong array shape, a value that is not finite, a joint value outside its range."
);
create_exception!(
    mrr,
    BoundsError,
    Error,
    "A bounds request out of range, or bounds that cannot be proven for the assembly."
);
create_exception!(
    mrr,
    ScreenError,
    Error,
    "A screening setting out of range, or an assembly that cannot be screened."
);

/// One problem of an error, as Python sees it.
struct Problem {
    file: Option<String>,
    line: Option<usize>,
    column: Option<usize>,
    field: Option<String>,
    message: String,
}

impl Problem {
    fn at(field: Option<&str>, message: impl Into<String>) -> Problem {
        Problem {
            file: None,
            line: None,
            column: None,
            field: field.map(str::to_owned),
            message: message.into(),
        }
    }
}

/// An exception of type `T` with `message` and `problems`.
fn raise<T: pyo3::PyTypeInfo>(message: String, problems: Vec<Problem>) -> PyErr {
    let err = PyErr::new::<T, _>(message);
    Python::attach(|py| {
        let list = PyList::empty(py);
        for p in problems {
            let d = PyDict::new(py);
            let _ = d.set_item("file", p.file);
            let _ = d.set_item("line", p.line);
            let _ = d.set_item("column", p.column);
            let _ = d.set_item("field", p.field);
            let _ = d.set_item("message", p.message);
            let _ = list.append(d);
        }
        let _ = err.value(py).setattr("problems", list);
    });
    err
}

fn input_error(field: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    raise::<InputError>(
        format!("{field}: {message}"),
        vec![Problem::at(Some(field), message)],
    )
}

fn catalog_error(e: &mrr_catalog::Error) -> PyErr {
    let problems = match e {
        mrr_catalog::Error::Invalid { diagnostics } => diagnostics
            .iter()
            .map(|d| located(&d.source, d.problem.to_string()))
            .collect(),
        other => vec![Problem::at(None, error_chain(other))],
    };
    raise::<CatalogError>(error_chain(e), problems)
}

/// An error's message with its causes, as the CLI prints them.
fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// A catalog source as a problem's place.
fn located(s: &mrr_catalog::Source, message: String) -> Problem {
    Problem {
        file: Some(s.file.display().to_string()),
        line: (s.line > 0).then_some(s.line),
        column: (s.column > 0).then_some(s.column),
        field: (!s.field.is_empty()).then(|| s.field.clone()),
        message,
    }
}

fn assembly_problems(e: &mrr_assembly::Error) -> Vec<Problem> {
    match e {
        mrr_assembly::Error::Invalid { diagnostics } => diagnostics
            .iter()
            .map(|d| match &d.source {
                Some(s) => located(s, d.problem.to_string()),
                None => Problem::at(None, d.problem.to_string()),
            })
            .collect(),
        other => vec![Problem::at(None, error_chain(other))],
    }
}

fn assembly_error(e: &mrr_assembly::Error) -> PyErr {
    raise::<AssemblyError>(error_chain(e), assembly_problems(e))
}

/// A loaded catalog whose layouts and named assemblies are valid too
/// (what `mrr catalog validate` checks), or a `CatalogError` with every
/// problem.
fn validated(cat: mrr_catalog::Catalog) -> PyResult<mrr_catalog::Catalog> {
    let errors = mrr_assembly::validate_catalog(&cat);
    if errors.is_empty() {
        return Ok(cat);
    }
    let message = errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n");
    Err(raise::<CatalogError>(
        message,
        errors.iter().flat_map(assembly_problems).collect(),
    ))
}

fn model_error(e: &mrr_kinematics::Error) -> PyErr {
    let m = error_chain(e);
    raise::<ModelError>(m.clone(), vec![Problem::at(None, m)])
}

fn screen_error(e: &mrr_screening::Error) -> PyErr {
    match e {
        mrr_screening::Error::Assembly(a) => assembly_error(a),
        mrr_screening::Error::Model(m) => model_error(m),
        mrr_screening::Error::Config { name, why } => {
            raise::<ScreenError>(error_chain(e), vec![Problem::at(Some(name), why.clone())])
        }
        other => {
            let m = error_chain(other);
            raise::<ScreenError>(m.clone(), vec![Problem::at(None, m)])
        }
    }
}

fn bounds_error(e: &mrr_nodes::Error) -> PyErr {
    let m = error_chain(e);
    let problems = match e {
        mrr_nodes::Error::Request { problems } => problems
            .iter()
            .map(|(n, w)| Problem::at(Some(n), w.clone()))
            .collect(),
        _ => vec![Problem::at(None, m.clone())],
    };
    raise::<BoundsError>(m, problems)
}

/// A module catalog: joint modules, link tubes and flanges, layouts, named
/// assemblies and tasks.
#[pyclass(module = "mrr", frozen)]
struct Catalog {
    inner: Arc<mrr_catalog::Catalog>,
    origin: String,
}

#[pymethods]
impl Catalog {
    /// The catalog shipped inside mrr (`modules-catalog/` of the
    /// repository, the thesis's modules and layouts).
    #[staticmethod]
    fn embedded() -> PyResult<Catalog> {
        let inner = mrr_catalog::embedded().map_err(|e| catalog_error(&e))?;
        Ok(Catalog {
            inner: Arc::new(inner),
            origin: "embedded".to_owned(),
        })
    }

    /// A catalog from a YAML file or a folder of them, with its layouts and
    /// named assemblies checked (`mrr catalog validate`). Raises
    /// `CatalogError` with every problem, each with its file, line, column
    /// and field.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Catalog> {
        let inner = validated(mrr_catalog::load_path(&path).map_err(|e| catalog_error(&e))?)?;
        Ok(Catalog {
            inner: Arc::new(inner),
            origin: path.display().to_string(),
        })
    }

    /// Names of the modules (joints, tubes, flanges), sorted.
    #[getter]
    fn modules(&self) -> Vec<String> {
        self.inner.modules.keys().cloned().collect()
    }

    /// Names of the layouts, sorted.
    #[getter]
    fn layouts(&self) -> Vec<String> {
        self.inner.layouts.keys().cloned().collect()
    }

    /// Names of the named assemblies, sorted.
    #[getter]
    fn assemblies(&self) -> Vec<String> {
        self.inner.assemblies.keys().cloned().collect()
    }

    /// The tasks: name -> {"description": str, "payload_kg": float or
    /// None, "points": {name: (x, y, z)}, "axes": {name: the tool z
    /// direction (x, y, z) or None}, "tolerances": {name: (position m,
    /// angle rad)}, "bases": {name: 4 x 4 array},
    /// "obstacles": {name: {"shape": {"box": (x, y, z)} or {"cylinder":
    /// (radius, length)} or {"tube": (outer radius, inner radius,
    /// length)}, "pose": 4 x 4 array}}}; metres, in the task's frame
    /// (whose z = 0 is the floor): bases the robot's root frame in it,
    /// obstacles their centred frames (cylinders along z).
    #[getter]
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (name, t) in &self.inner.tasks {
            let d = PyDict::new(py);
            d.set_item("description", &t.description)?;
            let points = PyDict::new(py);
            for p in &t.points {
                points.set_item(&p.name, (p.position.x, p.position.y, p.position.z))?;
            }
            d.set_item("points", points)?;
            let axes = PyDict::new(py);
            let tolerances = PyDict::new(py);
            for p in &t.points {
                axes.set_item(&p.name, p.axis.map(|a| (a.x, a.y, a.z)))?;
                tolerances.set_item(&p.name, (p.tolerance.position, p.tolerance.angle))?;
            }
            d.set_item("axes", axes)?;
            d.set_item("tolerances", tolerances)?;
            d.set_item("payload_kg", t.payload_kg)?;
            let bases = PyDict::new(py);
            for b in &t.bases {
                bases.set_item(&b.name, pose_array(py, &Pose::from_isometry(&b.pose)))?;
            }
            d.set_item("bases", bases)?;
            let obstacles = PyDict::new(py);
            for o in &t.obstacles {
                let shape = PyDict::new(py);
                match o.shape {
                    mrr_catalog::Shape::Box { size } => {
                        shape.set_item("box", (size.x, size.y, size.z))?
                    }
                    mrr_catalog::Shape::Cylinder { radius, length } => {
                        shape.set_item("cylinder", (radius, length))?
                    }
                    mrr_catalog::Shape::Tube {
                        outer_radius,
                        inner_radius,
                        length,
                    } => shape.set_item("tube", (outer_radius, inner_radius, length))?,
                }
                let entry = PyDict::new(py);
                entry.set_item("shape", shape)?;
                entry.set_item("pose", pose_array(py, &Pose::from_isometry(&o.pose)))?;
                obstacles.set_item(&o.name, entry)?;
            }
            d.set_item("obstacles", obstacles)?;
            out.set_item(name, d)?;
        }
        Ok(out)
    }

    /// The ids of every port assembly of `layout`, in index order
    /// (`LAYOUT:PORTS`; index k is also `LAYOUT#k`).
    fn enumerate(&self, layout: &str) -> PyResult<Vec<String>> {
        let e =
            mrr_assembly::Enumeration::new(&self.inner, layout).map_err(|e| assembly_error(&e))?;
        (0..e.len())
            .map(|i| e.id(i).map_err(|e| assembly_error(&e)))
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Catalog({}: {} modules, {} layouts, {} assemblies, {} tasks)",
            self.origin,
            self.inner.modules.len(),
            self.inner.layouts.len(),
            self.inner.assemblies.len(),
            self.inner.tasks.len()
        )
    }
}

/// The values of a 1-D numeric array-like (a list, a tuple, any numpy
/// array of numbers), or an `InputError` naming the argument.
fn vector(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a: PyArrayLike1<'_, f64, AllowTypeChange> = v
        .extract()
        .map_err(|e| input_error(name, format!("a 1-D array of numbers is needed ({e})")))?;
    Ok(a.as_array().iter().copied().collect())
}

/// Joint values from any 1-D numeric array-like, checked: n finite values,
/// within the ranges unless `ignore_limits`.
fn joint_values(
    model: &mrr_kinematics::Model,
    name: &str,
    q: &Bound<'_, PyAny>,
    ignore_limits: bool,
) -> PyResult<Vec<f64>> {
    let v = vector(name, q)?;
    values_ok(model, name, &v, ignore_limits)?;
    Ok(v)
}

fn values_ok(
    model: &mrr_kinematics::Model,
    name: &str,
    v: &[f64],
    ignore_limits: bool,
) -> PyResult<()> {
    let n = model.dof();
    if v.len() != n {
        return Err(input_error(
            name,
            format!("{} values given, the assembly has {n} joints", v.len()),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(input_error(name, format!("value {} is not finite", i + 1)));
    }
    if !ignore_limits {
        model
            .check_limits(v)
            .map_err(|e| input_error(name, format!("{e}; pass ignore_limits=True to accept")))?;
    }
    Ok(())
}

/// `per_row` applied to every row of the N x n array-like `q`, each
/// writing one `shape` block of the N x shape result; rows are checked as
/// [`values_ok`] checks one (finite, within the ranges unless
/// `ignore_limits`) in the same pass, without the GIL. A contiguous float64
/// input is read in place. (A model has at least one joint.)
fn batch<'py>(
    py: Python<'py>,
    model: &mrr_kinematics::Model,
    q: &Bound<'py, PyAny>,
    ignore_limits: bool,
    shape: (usize, usize),
    mut per_row: impl FnMut(&[f64], &mut [f64]) + Send,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let q: PyArrayLike2<'_, f64, AllowTypeChange> = q
        .extract()
        .map_err(|e| input_error("Q", format!("an N x n array of numbers is needed ({e})")))?;
    let a = q.as_array();
    let (rows, n) = (a.nrows(), model.dof());
    if a.ncols() != n {
        return Err(input_error(
            "Q",
            format!("an N x {n} array is needed, {rows} x {} given", a.ncols()),
        ));
    }
    let owned: Vec<f64>;
    let flat: &[f64] = match a.as_slice() {
        Some(s) => s,
        None => {
            owned = a.iter().copied().collect();
            &owned
        }
    };
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let w = shape.0 * shape.1;
    // numpy allocates the result (with its huge-page advice for large
    // arrays: a third faster for 1e6 poses than a Rust Vec handed over).
    let result = PyArray3::<f64>::zeros(py, (rows, shape.0, shape.1), false);
    let mut view = result.readwrite();
    let out = view
        .as_slice_mut()
        .map_err(|e| input_error("Q", e.to_string()))?;
    let done = py.detach(|| {
        for (k, (q, t)) in flat
            .chunks_exact(n)
            .zip(out.chunks_exact_mut(w))
            .enumerate()
        {
            let ok = q
                .iter()
                .zip(&limits)
                .all(|(x, (lo, hi))| x.is_finite() && (ignore_limits || (lo <= x && x <= hi)));
            if !ok {
                return Err(k);
            }
            per_row(q, t);
        }
        Ok(())
    });
    drop(view);
    done.map_err(|k| {
        let row = &flat[k * n..(k + 1) * n];
        match row.iter().position(|x| !x.is_finite()) {
            Some(i) => input_error("Q", format!("row {k}, value {} is not finite", i + 1)),
            None => input_error(
                "Q",
                format!(
                    "row {k}: {}; pass ignore_limits=True to accept",
                    model
                        .check_limits(row)
                        .err()
                        .map_or_else(|| "out of range".to_owned(), |e| e.to_string())
                ),
            ),
        }
    })?;
    Ok(result)
}

fn pose_array<'py>(py: Python<'py>, p: &Pose) -> Bound<'py, PyArray2<f64>> {
    let rows = p.to_rows();
    Array2::from_shape_fn((4, 4), |(i, j)| rows[i][j]).into_pyarray(py)
}

/// The kinematic model of one assembly: a serial chain of revolute joints
/// from the base to the tool centre point, in SI units.
#[pyclass(module = "mrr", frozen)]
struct Model {
    id: String,
    name: Option<String>,
    inner: Arc<mrr_kinematics::Model>,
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
        let target = match (pose, position) {
            (Some(p), None) => IkTarget::Pose(target_pose(&p)?),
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
                IkTarget::Position(Vector3::new(x, y, z))
            }
            _ => {
                return Err(input_error(
                    "pose",
                    "give exactly one of pose= and position=",
                ));
            }
        };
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
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(input_error(
                "tolerance",
                format!("{tolerance}: must be positive"),
            ));
        }
        let opts = PoseIkOptions {
            starts,
            seed,
            ..PoseIkOptions::default()
        };
        let model = &*self.inner;
        let (sols, _colliding, _method) =
            py.detach(|| mrr_screening::ik_free(model, &target, &opts, tolerance, collision));
        let out = PyList::empty(py);
        for s in sols {
            let d = PyDict::new(py);
            d.set_item("q", Array1::from(s.q).into_pyarray(py))?;
            d.set_item("position_error_m", s.position_error_m)?;
            d.set_item("orientation_error_rad", s.orientation_error_rad)?;
            out.append(d)?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("Model({}, {} joints)", self.id, self.inner.dof())
    }
}

impl Model {
    /// `ik(poses)`: one list of solutions per pose of an (n, 4, 4) array.
    fn ik_many<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        starts: i64,
        seed: i64,
        tolerance: f64,
        collision: bool,
    ) -> PyResult<Bound<'py, PyList>> {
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
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(input_error(
                "tolerance",
                format!("{tolerance}: must be positive"),
            ));
        }
        let opts = PoseIkOptions {
            starts,
            seed,
            ..PoseIkOptions::default()
        };
        let model = &*self.inner;
        let all: Vec<Vec<(Vec<f64>, f64, f64)>> = py.detach(|| {
            let mut solver = mrr_kinematics::IkSolver::new(model, &opts, tolerance);
            let mut collider = collision
                .then(|| mrr_screening::Collider::new(model, mrr_screening::DEFAULT_MARGIN));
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
        });
        let out = PyList::empty(py);
        for sols in all {
            let list = PyList::empty(py);
            for (q, pe, oe) in sols {
                let d = PyDict::new(py);
                d.set_item("q", Array1::from(q).into_pyarray(py))?;
                d.set_item("position_error_m", pe)?;
                d.set_item("orientation_error_rad", oe)?;
                list.append(d)?;
            }
            out.append(list)?;
        }
        Ok(out)
    }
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

/// Rigid-body dynamics of a model (gravity along -z of the root frame),
/// with an optional point-mass payload at the tool centre point.
#[pyclass(module = "mrr")]
struct Dynamics {
    inner: mrr_dynamics::Rigid,
    n: usize,
    payload: f64,
    limits: Arc<mrr_kinematics::Model>,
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

/// A JSON document as Python objects (dicts, lists, floats), through the
/// standard library's parser: the same values the CLI's JSON gives.
fn json_to_py<'py>(py: Python<'py>, doc: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text =
        serde_json::to_string(doc).map_err(|e| PyErr::new::<Error, _>(format!("internal: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The joint bounds proven over the joint ranges, the motion box of
/// `trajectory` and payloads 0 to `payload` kg, and the controller
/// configured on them: the fields of `mrr bounds --format json`. Releases
/// the GIL while it proves (a few seconds for 6 joints).
#[pyfunction]
#[pyo3(signature = (model, catalog, trajectory = "sine:90,10", payload = 13.6, *, law = "pid", rate = 500.0, link_gain = 1.0, tolerance = mrr_control::Config::TOLERANCE, work = 40_000_000, params = "bounds", delta_f = "printed"))]
#[allow(clippy::too_many_arguments, reason = "Python keyword arguments")]
fn bounds<'py>(
    py: Python<'py>,
    model: &Model,
    catalog: &Catalog,
    trajectory: &str,
    payload: f64,
    law: &str,
    rate: f64,
    link_gain: f64,
    tolerance: f64,
    work: i64,
    params: &str,
    delta_f: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let mut problems: Vec<Problem> = Vec::new();
    let traj = trajectory
        .parse::<mrr_control::SineSpec>()
        .map_err(|e| problems.push(Problem::at(Some("trajectory"), e.to_string())))
        .ok();
    let law = match law {
        "pid" => Some(mrr_control::LawKind::Pid),
        "robust" => Some(mrr_control::LawKind::Robust),
        other => {
            problems.push(Problem::at(
                Some("law"),
                format!("`{other}` is not `pid` or `robust`"),
            ));
            None
        }
    };
    let thesis = match params {
        "bounds" => Some(false),
        "thesis-5.7" => Some(true),
        other => {
            problems.push(Problem::at(
                Some("params"),
                format!("`{other}` is not `bounds` or `thesis-5.7`"),
            ));
            None
        }
    };
    let df = delta_f
        .parse::<mrr_control::DeltaF>()
        .map_err(|e| problems.push(Problem::at(Some("delta_f"), e.to_string())))
        .ok();
    let mut request = mrr_nodes::BoundsRequest {
        payload_kg: payload,
        link_gain,
        tolerance,
        // A negative count is refused as 0 is: "must be positive".
        work: usize::try_from(work).unwrap_or(0),
        rate_hz: rate,
        ..mrr_nodes::BoundsRequest::default()
    };
    for (name, why) in request.problems() {
        let field = match name {
            "payload_kg" => "payload",
            "rate_hz" => "rate",
            other => other,
        };
        problems.push(Problem::at(Some(field), why));
    }
    let (Some(traj), Some(law), Some(thesis), Some(df), true) =
        (traj, law, thesis, df, problems.is_empty())
    else {
        let message = problems
            .iter()
            .map(|p| format!("{}: {}", p.field.as_deref().unwrap_or(""), p.message))
            .collect::<Vec<_>>()
            .join("; ");
        return Err(raise::<BoundsError>(message, problems));
    };
    request.trajectory = traj;
    request.law = law;
    request.thesis_5_7 = thesis;
    request.delta_f = df;
    let (id, m, cat) = (&model.id, &*model.inner, &*catalog.inner);
    let file = py
        .detach(|| mrr_nodes::bounds_file(id, m, cat, &request))
        .map_err(|e| bounds_error(&e))?;
    json_to_py(py, &file)
}

/// A screening count given as a Python int: a `ScreenError` naming the
/// setting for one too large for 64 bits (pyo3's own conversion raises a
/// bare `OverflowError`), a `TypeError` for what is not an int.
fn screen_int(v: &Bound<'_, PyAny>, name: &str) -> PyResult<i64> {
    match v.extract::<i64>() {
        Ok(n) => Ok(n),
        Err(_) if v.is_instance_of::<pyo3::types::PyInt>() => {
            let why = format!("{v} is too large for a count (at most {})", i64::MAX);
            Err(raise::<ScreenError>(
                format!("screening setting `{name}`: {why}"),
                vec![Problem::at(Some(name), why)],
            ))
        }
        Err(e) => Err(e),
    }
}

/// Screen every port assembly of `layout`, ranking the accepted ones when
/// `rank` (by `weights`, `NAME=W,...`): the JSON text of `mrr screen
/// --format json` (the Python wrapper `mrr.screen` parses it). Releases
/// the GIL while it screens.
#[pyfunction]
#[pyo3(signature = (catalog, layout, samples, task, task_points, collision, voxel, near_singular, payload, coarse, rank, weights, twist_search))]
#[allow(clippy::too_many_arguments, reason = "Python keyword arguments")]
fn screen_json(
    py: Python<'_>,
    catalog: &Catalog,
    layout: &str,
    samples: &Bound<'_, PyAny>,
    task: Option<String>,
    task_points: &str,
    collision: bool,
    voxel: f64,
    near_singular: f64,
    payload: Option<f64>,
    coarse: &Bound<'_, PyAny>,
    rank: bool,
    weights: Option<&str>,
    twist_search: bool,
) -> PyResult<String> {
    let samples = screen_int(samples, "samples")?;
    let coarse = screen_int(coarse, "coarse")?;
    let weights = match weights {
        None => None,
        Some(w) => Some(w.parse::<mrr_screening::Weights>().map_err(|e| {
            raise::<ScreenError>(
                e.to_string(),
                e.problems
                    .iter()
                    .map(|p| Problem::at(Some("weights"), p.clone()))
                    .collect(),
            )
        })?),
    };
    if weights.is_some() && !rank {
        return Err(raise::<ScreenError>(
            "weights: given without rank=True".to_owned(),
            vec![Problem::at(Some("weights"), "given without rank=True")],
        ));
    }
    let samples = usize::try_from(samples).map_err(|_| {
        raise::<ScreenError>(
            format!("screening setting `samples`: {samples} is not a count"),
            vec![Problem::at(
                Some("samples"),
                format!("{samples} is not a count"),
            )],
        )
    })?;
    let coarse = usize::try_from(coarse).map_err(|_| {
        raise::<ScreenError>(
            format!("screening setting `coarse`: {coarse} is not a count"),
            vec![Problem::at(
                Some("coarse"),
                format!("{coarse} is not a count"),
            )],
        )
    })?;
    let settings = mrr_screening::Settings {
        layout: layout.to_owned(),
        samples,
        task,
        task_points: task_points.to_owned(),
        collision,
        voxel,
        near_singular,
        payload_kg: payload,
        coarse,
        twist_search,
        count: 0,
    };
    let cat = &*catalog.inner;
    let mut doc = py
        .detach(|| mrr_screening::screen(cat, settings, &|| {}))
        .map_err(|e| screen_error(&e))?;
    if rank {
        doc.rank(&weights.unwrap_or_default());
    }
    serde_json::to_string(&doc).map_err(|e| PyErr::new::<Error, _>(format!("internal: {e}")))
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Catalog>()?;
    m.add_class::<Model>()?;
    m.add_class::<Dynamics>()?;
    m.add_function(wrap_pyfunction!(bounds, m)?)?;
    m.add_function(wrap_pyfunction!(screen_json, m)?)?;
    m.add("Error", py.get_type::<Error>())?;
    m.add("CatalogError", py.get_type::<CatalogError>())?;
    m.add("AssemblyError", py.get_type::<AssemblyError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("BoundsError", py.get_type::<BoundsError>())?;
    m.add("ScreenError", py.get_type::<ScreenError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
