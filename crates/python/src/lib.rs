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

mod arrays;
mod bounds;
mod catalog;
mod dynamics;
mod errors;
mod ik;
mod model;
mod screen;

use catalog::Catalog;
use dynamics::Dynamics;
use errors::{
    AssemblyError, BoundsError, CatalogError, Error, InputError, ModelError, ScreenError,
};
use model::Model;
use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Catalog>()?;
    m.add_class::<Model>()?;
    m.add_class::<Dynamics>()?;
    m.add_function(wrap_pyfunction!(bounds::bounds, m)?)?;
    m.add_function(wrap_pyfunction!(screen::screen_json, m)?)?;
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
