//! The exceptions of `mrr` and each library error's way to one: the
//! located message, and its problems as `.problems`.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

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
pub(crate) struct Problem {
    pub(crate) file: Option<String>,
    pub(crate) line: Option<usize>,
    pub(crate) column: Option<usize>,
    pub(crate) field: Option<String>,
    pub(crate) message: String,
}

impl Problem {
    pub(crate) fn at(field: Option<&str>, message: impl Into<String>) -> Problem {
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
pub(crate) fn raise<T: pyo3::PyTypeInfo>(message: String, problems: Vec<Problem>) -> PyErr {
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

pub(crate) fn input_error(field: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    raise::<InputError>(
        format!("{field}: {message}"),
        vec![Problem::at(Some(field), message)],
    )
}

pub(crate) fn catalog_error(e: &mrr_catalog::Error) -> PyErr {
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
pub(crate) fn error_chain(e: &dyn std::error::Error) -> String {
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
pub(crate) fn located(s: &mrr_catalog::Source, message: String) -> Problem {
    Problem {
        file: Some(s.file.display().to_string()),
        line: (s.line > 0).then_some(s.line),
        column: (s.column > 0).then_some(s.column),
        field: (!s.field.is_empty()).then(|| s.field.clone()),
        message,
    }
}

pub(crate) fn assembly_problems(e: &mrr_assembly::Error) -> Vec<Problem> {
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

pub(crate) fn assembly_error(e: &mrr_assembly::Error) -> PyErr {
    raise::<AssemblyError>(error_chain(e), assembly_problems(e))
}

pub(crate) fn model_error(e: &mrr_kinematics::Error) -> PyErr {
    let m = error_chain(e);
    raise::<ModelError>(m.clone(), vec![Problem::at(None, m)])
}

pub(crate) fn screen_error(e: &mrr_screening::Error) -> PyErr {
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

pub(crate) fn bounds_error(e: &mrr_nodes::Error) -> PyErr {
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
