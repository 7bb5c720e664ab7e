//! `mrr.Catalog`: the module catalog, its layouts, named assemblies and
//! tasks.

use crate::arrays::pose_array;
use crate::errors::{CatalogError, assembly_error, assembly_problems, catalog_error, raise};
use mrr_kinematics::Pose;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// A module catalog: joint modules, link tubes and flanges, layouts, named
/// assemblies and tasks.
#[pyclass(module = "mrr", frozen)]
pub(crate) struct Catalog {
    pub(crate) inner: Arc<mrr_catalog::Catalog>,
    pub(crate) origin: String,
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

/// A loaded catalog whose layouts and named assemblies are valid too
/// (what `mrr catalog validate` checks), or a `CatalogError` with every
/// problem.
pub(crate) fn validated(cat: mrr_catalog::Catalog) -> PyResult<mrr_catalog::Catalog> {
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
