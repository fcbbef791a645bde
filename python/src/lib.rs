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
/// `bound`: also the exact coverage bound with at most this many branch-and-bound nodes.
#[pyfunction]
#[pyo3(signature = (text, bound = None))]
fn solve_json(py: Python<'_>, text: String, bound: Option<u64>) -> PyResult<String> {
    let out = py
        .detach(|| covey::json::solve::solve_json_with(&text, "<problem>", bound))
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

/// Plays `scenario` once in `mode` (`rounds` or `mission`) with `method` (a name, or a Python
/// allocator through `adapter`) and measures it as `covey study sweep` does:
/// `{status, reason, executed, metrics: {name: value or None}}`.
#[pyfunction]
#[pyo3(signature = (scenario, mode, rounds = 30, method = None, adapter = None))]
fn measure_run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    mode: &str,
    rounds: u32,
    method: Option<&Bound<'py, PyAny>>,
    adapter: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use covey::runs::measure::{measure, Outcome, SweepMode};
    let s = scenario::scenario_of(scenario)?;
    let mode = sweep_mode(mode)?;
    if mode == SweepMode::Rounds {
        covey::scenario::limits::check_round_rows(rounds, s.fleet().len(), 1)
            .map_err(|e| errors::bad_argument("rounds", e))?;
    }
    let (by, custom) = run::form_by(method, adapter.as_ref(), s.game().method)?;
    // An allocator that raised or broke its contract stops the sweep, as in `covey.rounds`.
    let outcome = py
        .detach(|| measure(&s, mode, rounds, &by))
        .map_err(|e| run::game_error(py, Some(&e), e.to_string(), custom.as_slice()))?;
    let d = pyo3::types::PyDict::new(py);
    match outcome {
        Outcome::Ok {
            metrics, executed, ..
        } => {
            d.set_item("status", "ok")?;
            d.set_item("reason", py.None())?;
            d.set_item("executed", executed)?;
            d.set_item("metrics", metrics)?;
        }
        Outcome::Failed { reason } => {
            d.set_item("status", "failed")?;
            d.set_item("reason", reason)?;
            d.set_item("executed", py.None())?;
            d.set_item("metrics", pyo3::types::PyDict::new(py))?;
        }
    }
    Ok(d)
}

/// The metrics a run of `mode` (`rounds` or `mission`) is measured by, in output order, each
/// with whether it is a count (a whole number).
#[pyfunction]
fn sweep_metrics(mode: &str) -> PyResult<Vec<(&'static str, bool)>> {
    let metrics = sweep_mode(mode)?.metrics();
    Ok(metrics
        .iter()
        .map(|&m| (m, covey::runs::measure::is_count(m)))
        .collect())
}

/// `rounds` or `mission`.
fn sweep_mode(mode: &str) -> PyResult<covey::runs::measure::SweepMode> {
    covey::runs::measure::SweepMode::from_name(mode).ok_or_else(|| {
        errors::bad_argument(
            "mode",
            format!("expected `rounds` or `mission`, got `{mode}`"),
        )
    })
}

/// Replicate `r`'s scenario seed in a sweep seeded `seed` (`covey study sweep --seed`).
#[pyfunction]
fn replicate_seed(seed: u64, r: usize) -> u64 {
    covey::runs::measure::replicate_seed(seed, r)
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
    m.add_function(wrap_pyfunction!(measure_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(replicate_seed, m)?)?;
    Ok(())
}
