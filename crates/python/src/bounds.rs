//! `mrr.bounds`: the proven joint bounds and the controller on them.

use crate::catalog::Catalog;
use crate::errors::{BoundsError, Error, Problem, bounds_error, raise};
use crate::model::Model;
use pyo3::prelude::*;

/// A JSON document as Python objects (dicts, lists, floats), through the
/// standard library's parser: the same values the CLI's JSON gives.
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    doc: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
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
pub(crate) fn bounds<'py>(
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
    let law = law_kind(law, &mut problems);
    let thesis = thesis_params(params, &mut problems);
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

/// `law=`: `pid` or `robust`.
fn law_kind(law: &str, problems: &mut Vec<Problem>) -> Option<mrr_control::LawKind> {
    match law {
        "pid" => Some(mrr_control::LawKind::Pid),
        "robust" => Some(mrr_control::LawKind::Robust),
        other => {
            problems.push(Problem::at(
                Some("law"),
                format!("`{other}` is not `pid` or `robust`"),
            ));
            None
        }
    }
}

/// `params=`: whether the robust law's parameters come from the thesis's
/// table 5.7 (`thesis-5.7`) rather than from the bounds (`bounds`).
fn thesis_params(params: &str, problems: &mut Vec<Problem>) -> Option<bool> {
    match params {
        "bounds" => Some(false),
        "thesis-5.7" => Some(true),
        other => {
            problems.push(Problem::at(
                Some("params"),
                format!("`{other}` is not `bounds` or `thesis-5.7`"),
            ));
            None
        }
    }
}
