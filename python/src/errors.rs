//! covey's errors as Python exceptions, with the located messages the command line prints and
//! the location as attributes.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

create_exception!(
    covey,
    CoveyError,
    PyException,
    "A covey run stopped on an error (a solver failure, an inconsistent problem)."
);
create_exception!(
    covey,
    ScenarioError,
    PyValueError,
    "A scenario that could not be read or is invalid: `path`, `line`, `column` and `field` say \
     where (None where unknown), `issues` lists every problem found."
);
create_exception!(
    covey,
    InputError,
    PyValueError,
    "A JSON problem (covey.solve, covey.beamform) or an argument that is out of range: `field`, \
     `line` and `column` say where where known."
);
create_exception!(
    covey,
    AllocatorError,
    CoveyError,
    "A Python allocator failed, or returned members that did not bid; its own exception is the \
     `__cause__`, and `task` and `leader` name the formation it failed on."
);

/// Sets `name = value` on the exception `err`'s instance.
fn with_attrs(py: Python<'_>, err: PyErr, attrs: &[(&str, Py<PyAny>)]) -> PyErr {
    let v = err.value(py);
    for (k, val) in attrs {
        // Setting an attribute on a fresh exception instance cannot fail.
        let _ = v.setattr(*k, val.bind(py));
    }
    err
}

fn obj<'py, T>(py: Python<'py>, v: T) -> Py<PyAny>
where
    T: IntoPyObject<'py>,
{
    v.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// A scenario error as `covey.ScenarioError`.
pub fn scenario_error(e: covey::scenario::ScenarioError) -> PyErr {
    use covey::scenario::ScenarioError as E;
    Python::attach(|py| {
        let message = e.to_string();
        let (path, issues): (Option<String>, Vec<covey::scenario::Issue>) = match &e {
            E::Read(r) | E::NotFound { source: r, .. } => (Some(r.name().to_string()), Vec::new()),
            E::Invalid { file, issues } => (Some(file.clone()), issues.clone()),
        };
        let first = issues.first();
        let line = first.and_then(|i| i.location.as_ref()).map(|l| l.line);
        let column = first.and_then(|i| i.location.as_ref()).map(|l| l.column);
        let field = first.map(|i| i.field.clone()).filter(|f| !f.is_empty());
        let all: Vec<(String, String, Option<usize>, Option<usize>)> = issues
            .iter()
            .map(|i| {
                (
                    i.field.clone(),
                    i.message.clone(),
                    i.location.as_ref().map(|l| l.line),
                    i.location.as_ref().map(|l| l.column),
                )
            })
            .collect();
        with_attrs(
            py,
            ScenarioError::new_err(message),
            &[
                ("path", obj(py, path)),
                ("line", obj(py, line)),
                ("column", obj(py, column)),
                ("field", obj(py, field)),
                ("issues", obj(py, all)),
            ],
        )
    })
}

/// An argument out of range as `covey.InputError` naming it.
pub fn bad_argument(field: &str, message: impl std::fmt::Display) -> PyErr {
    Python::attach(|py| {
        with_attrs(
            py,
            InputError::new_err(format!("{field}: {message}")),
            &[
                ("field", obj(py, field)),
                ("line", py.None()),
                ("column", py.None()),
            ],
        )
    })
}

/// `covey solve`'s errors.
pub fn solve_error(e: covey::json::solve::SolveError) -> PyErr {
    use covey::json::solve::SolveError as E;
    Python::attach(|py| match &e {
        E::Json { error, .. } => with_attrs(
            py,
            InputError::new_err(e.to_string()),
            &[
                ("field", py.None()),
                ("line", obj(py, error.line())),
                ("column", obj(py, error.column())),
            ],
        ),
        E::Invalid { field, at, .. } => with_attrs(
            py,
            InputError::new_err(e.to_string()),
            &[
                ("field", obj(py, field.clone())),
                ("line", obj(py, at.map(|a| a.0))),
                ("column", obj(py, at.map(|a| a.1))),
            ],
        ),
        E::Game { .. } => CoveyError::new_err(e.to_string()),
    })
}

/// `covey beamform`'s errors.
pub fn beamform_error(e: covey::json::beamform::BeamformInputError) -> PyErr {
    use covey::json::beamform::BeamformInputError as E;
    Python::attach(|py| match &e {
        E::Parse(error) => with_attrs(
            py,
            InputError::new_err(e.to_string()),
            &[
                ("field", py.None()),
                ("line", obj(py, error.line())),
                ("column", obj(py, error.column())),
            ],
        ),
        E::Field { field, at, .. } => with_attrs(
            py,
            InputError::new_err(e.to_string()),
            &[
                ("field", obj(py, field.clone())),
                ("line", obj(py, at.map(|a| a.0))),
                ("column", obj(py, at.map(|a| a.1))),
            ],
        ),
        _ => CoveyError::new_err(e.to_string()),
    })
}
