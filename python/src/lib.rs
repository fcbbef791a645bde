//! `covey._native`: the Rust side of the Python package `covey` (PyO3). It turns covey's library
//! calls into Python calls and nothing more: scenarios ([`scenario`]), a mission kept in memory
//! and operation rounds ([`run`]), a Python function as the leaders' allocator ([`allocator`]),
//! the learning followers' episode ([`episode`]), one-problem JSON and rendering. The pure-Python
//! half (`covey/`) builds dataclasses and DataFrames on top.
//!
//! Errors cross as Python exceptions carrying covey's located messages: [`ScenarioError`] (a
//! `ValueError` with `path`, `line`, `column` and `field`), [`InputError`] for the JSON problems,
//! [`AllocatorError`] for a Python allocator that failed (its exception as `__cause__`), and
//! [`CoveyError`] for a run that stopped on an error.

mod allocator;
mod episode;
mod errors;
mod render;
mod run;
mod scenario;

use pyo3::prelude::*;

pub use errors::{AllocatorError, CoveyError, InputError, ScenarioError};

/// Solves one formation problem given as JSON text (`covey solve`'s schema); returns its JSON.
#[pyfunction]
fn solve_json(py: Python<'_>, text: String) -> PyResult<String> {
    let out = py
        .detach(|| covey::json::solve::solve_json(&text, "<problem>"))
        .map_err(errors::solve_error)?;
    serde_json::to_string(&out).map_err(|e| CoveyError::new_err(e.to_string()))
}

/// Solves one relay-beamforming problem given as JSON text (`covey beamform`'s schema).
#[pyfunction]
fn beamform_json(py: Python<'_>, text: String) -> PyResult<String> {
    py.detach(|| covey::json::beamform::run_json(&text))
        .map_err(errors::beamform_error)
}

/// The scenarios built into covey: `(name, repository file)`, the paper's first.
#[pyfunction]
fn scenarios() -> Vec<(&'static str, &'static str)> {
    covey::scenario::EMBEDDED
        .iter()
        .map(|e| (e.name, e.file))
        .collect()
}

/// The names of covey's formation methods, in their fixed order.
#[pyfunction]
fn methods() -> Vec<&'static str> {
    covey::game::Method::ALL.iter().map(|m| m.name()).collect()
}

/// Every `kind` of event covey writes to `events.jsonl` (docs/events.schema.json's order).
#[pyfunction]
fn event_kinds() -> Vec<&'static str> {
    covey::mission::EVENT_KINDS.to_vec()
}

/// As the `covey` binary does: where `XDG_RUNTIME_DIR` is not set, Mesa's device-select layer
/// (loaded with lavapipe) would try Wayland and print "XDG_RUNTIME_DIR is invalid or not set"
/// at the first `covey.render`; with no runtime folder there is no compositor to ask, so the layer
/// is switched off unless the caller chose otherwise. Done at import, before any GPU use.
fn quiet_device_select_without_runtime_dir() {
    let set = |v: &str| std::env::var_os(v).is_some_and(|x| !x.is_empty());
    if !set("XDG_RUNTIME_DIR") && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    quiet_device_select_without_runtime_dir();
    let py = m.py();
    m.add("CoveyError", py.get_type::<CoveyError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("AllocatorError", py.get_type::<AllocatorError>())?;
    m.add("RENDER", cfg!(feature = "render"))?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<allocator::TaskOracle>()?;
    m.add_class::<episode::PyEpisode>()?;
    m.add_function(wrap_pyfunction!(run::run_mission, m)?)?;
    m.add_function(wrap_pyfunction!(run::play_rounds, m)?)?;
    m.add_function(wrap_pyfunction!(solve_json, m)?)?;
    m.add_function(wrap_pyfunction!(beamform_json, m)?)?;
    m.add_function(wrap_pyfunction!(methods, m)?)?;
    m.add_function(wrap_pyfunction!(event_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(render::render_rgba, m)?)?;
    Ok(())
}
