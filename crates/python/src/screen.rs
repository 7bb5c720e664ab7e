//! `mrr.screen`'s native half: the settings checked, the screening run,
//! its JSON text returned.

use crate::catalog::Catalog;
use crate::errors::{Error, Problem, ScreenError, raise, screen_error};
use pyo3::prelude::*;

/// A screening count given as a Python int: a `ScreenError` naming the
/// setting for one too large for 64 bits (pyo3's own conversion raises a
/// bare `OverflowError`), a `TypeError` for what is not an int.
pub(crate) fn screen_int(v: &Bound<'_, PyAny>, name: &str) -> PyResult<i64> {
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
pub(crate) fn screen_json(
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
