//! `covey.run` and `covey.rounds`: a mission flown in memory and operation rounds, with the GIL
//! released while they simulate.

use crate::allocator::PyAllocator;
use crate::errors::{bad_argument, AllocatorError, CoveyError};
use crate::scenario::scenario_of;
use covey::game::{CustomAllocator, CustomMethod, FormBy, Method, MethodLabel};
use covey::mission::{EventLog, Mission, MissionError};
use covey::runs::{MemoryRunError, Request, RequestError};
use covey::scenario::provenance::Invocation;
use covey::scenario::Overrides;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// A refused request: the argument it names, or the scenario's error.
pub fn request_error(e: RequestError) -> PyErr {
    match e.given() {
        Some(given) => bad_argument(given, e.reason()),
        None => CoveyError::new_err(e.to_string()),
    }
}

/// A method given by name: one of covey's.
pub fn method_named(name: &str) -> PyResult<Method> {
    Method::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        bad_argument(
            "method",
            format!(
                "unknown method `{name}`; expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// The formation method `method` names: a method's name, or a callable run through `adapter`
/// (`covey._allocator.invoke`) under its `__name__`; `None` is `default`. The Python allocator,
/// when there is one, is returned too, for its exception.
pub fn form_by(
    method: Option<&Bound<'_, PyAny>>,
    adapter: Option<&Py<PyAny>>,
    default: Method,
) -> PyResult<(FormBy, Option<Arc<PyAllocator>>)> {
    let Some(m) = method else {
        return Ok((FormBy::Covey(default), None));
    };
    if !m.is_callable() {
        let name: String = m
            .extract()
            .map_err(|_| PyTypeError::new_err("method: expected a method's name or a callable"))?;
        return Ok((FormBy::Covey(method_named(&name)?), None));
    }
    let adapter = adapter.ok_or_else(|| {
        PyTypeError::new_err(
            "a callable method needs covey's Python wrapper (covey.run, covey.rounds)",
        )
    })?;
    let name = m
        .getattr("__name__")
        .and_then(|n| n.extract::<String>())
        .unwrap_or_else(|_| "python".into());
    // `covey.joint(f)` marks a joint allocator: it is called through its own adapter.
    let joint = m
        .getattr("__covey_joint__")
        .and_then(|j| j.extract::<bool>())
        .unwrap_or(false);
    let adapter = if joint {
        m.py()
            .import("covey._allocator")?
            .getattr("invoke_joint")?
            .unbind()
    } else {
        adapter.clone_ref(m.py())
    };
    let custom = Arc::new(PyAllocator {
        func: m.clone().unbind(),
        adapter,
        name: name.clone(),
        failure: Mutex::new(None),
    });
    let allocator = if joint {
        CustomAllocator::Joint(Arc::clone(&custom) as Arc<_>)
    } else {
        CustomAllocator::Each(Arc::clone(&custom) as Arc<_>)
    };
    let by = FormBy::Custom(CustomMethod { name, allocator });
    Ok((by, Some(custom)))
}

/// `message` as a Python exception: an `AllocatorError` naming the task and leader, with the
/// first Python allocator's exception as its cause, when `e` is an allocator's failure; a
/// `KeyboardInterrupt` or `SystemExit` the allocator raised is raised unchanged.
pub fn game_error(
    py: Python<'_>,
    e: Option<&covey::game::GameError>,
    message: String,
    custom: &[Arc<PyAllocator>],
) -> PyErr {
    if let Some(covey::game::GameError::Allocator { task, leader, .. }) = e {
        let cause = custom.iter().find_map(|c| c.take_failure());
        // Ctrl-C and sys.exit() in an allocator are not its failure: they pass through as
        // raised, so that `except Exception` cannot swallow them (issue 48).
        if let Some(c) = cause.as_ref() {
            if c.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)
                || c.is_instance_of::<pyo3::exceptions::PySystemExit>(py)
            {
                return cause.expect("checked just above");
            }
        }
        let err = AllocatorError::new_err(message);
        let v = err.value(py);
        let _ = v.setattr("task", task.get());
        let _ = v.setattr("leader", leader.get());
        err.set_cause(py, cause);
        return err;
    }
    CoveyError::new_err(message)
}

/// Flies `scenario` as a physics mission and returns its outputs in memory: `files`, each file
/// `covey run` writes but `run.json` by name (bytes; `trajectories.csv` only when asked).
/// `method` is a method's name, None (the scenario's `game.method`) or a callable, which
/// `adapter` calls. `progress(t_s, end_s, completed, collisions)` is called about every
/// simulated second.
#[pyfunction]
#[pyo3(signature = (scenario, until = None, method = None, seed = None, trajectories = false, threads = 1, progress = None, adapter = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_mission<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    until: Option<f64>,
    method: Option<&Bound<'py, PyAny>>,
    seed: Option<u64>,
    trajectories: bool,
    threads: usize,
    progress: Option<Py<PyAny>>,
    adapter: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_of(scenario)?;
    let (by, custom) = form_by(method, adapter.as_ref(), s.game().method)?;
    let overrides = Overrides {
        seed,
        method: match &by {
            FormBy::Covey(m) => Some(*m),
            FormBy::Custom(_) => None,
        },
        ..Overrides::default()
    };
    let request = Request::new(s, &overrides)
        .and_then(|r| r.until(until, "until"))
        .and_then(|r| r.threads(threads, "threads"))
        .map_err(request_error)?;
    let s = request.scenario();
    let mut record = request.record(
        Invocation::Run {
            until_s: request.until_s(),
            trajectories,
        },
        orig_argv(py),
    );
    if matches!(by, FormBy::Custom(_)) {
        // A Python function is no method a `run.json` can name or `covey rerun` replay.
        record.method = None;
    }
    let m = Mission::new(s, request.options().clone(), EventLog::discard());
    let m = match by {
        FormBy::Custom(c) => m.with_method(c),
        FormBy::Covey(_) => m,
    };
    let end_s = request.end_s();
    let interrupted: Mutex<Option<PyErr>> = Mutex::new(None);
    let stop = AtomicBool::new(false);
    let (interrupted_ref, stop_ref, progress_ref) = (&interrupted, &stop, &progress);
    let on_second = move |m: &Mission| {
        Python::attach(|py| {
            let t = m.totals();
            let called = match progress_ref {
                Some(cb) => cb
                    .call1(py, (m.time_s(), end_s, t.completed, t.collisions))
                    .map(|_| ()),
                None => Ok(()),
            };
            if let Err(e) = called.and_then(|_| py.check_signals()) {
                if let Ok(mut i) = interrupted_ref.lock() {
                    i.get_or_insert(e);
                }
                stop_ref.store(true, Ordering::Relaxed);
            }
        })
    };
    let result = py.detach(move || {
        covey::runs::run_in_memory(
            m,
            until,
            trajectories,
            || stop_ref.load(Ordering::Relaxed),
            on_second,
        )
    });
    if let Some(e) = interrupted.lock().ok().and_then(|mut i| i.take()) {
        return Err(e);
    }
    let run = match result {
        Ok(run) => run,
        Err(e) => {
            let game = match &e {
                MemoryRunError::Mission(MissionError::Game { source, .. }) => Some(source),
                _ => None,
            };
            let message = format!("{e}; nothing was kept of the run");
            return Err(game_error(py, game, message, custom.as_slice()));
        }
    };
    let out = PyDict::new(py);
    out.set_item("files", files(py, &run.files)?)?;
    out.set_item("run_json", record.json())?;
    Ok(out)
}

/// The Python process's command line, interpreter first (`sys.orig_argv`): `run.json`'s `argv`
/// for a run made from Python. Empty where the interpreter has none (embedded).
fn orig_argv(py: Python<'_>) -> Vec<String> {
    py.import("sys")
        .and_then(|sys| sys.getattr("orig_argv"))
        .and_then(|a| a.extract::<Vec<String>>())
        .unwrap_or_default()
}

/// `files` as a dict of file name to bytes.
fn files<'py>(
    py: Python<'py>,
    files: &std::collections::BTreeMap<&'static str, Vec<u8>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, bytes) in files {
        d.set_item(name, PyBytes::new(py, bytes))?;
    }
    Ok(d)
}

/// Plays `rounds` operation rounds with each of `methods` (names or Python allocators run
/// through `adapter`; the scenario's `game.method` when empty) and returns `files` (the
/// tables `covey rounds` writes, by name, as bytes) and the summary `text`.
#[pyfunction]
#[pyo3(signature = (scenario, rounds = 30, methods = Vec::new(), adapter = None))]
pub fn play_rounds<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    rounds: u32,
    methods: Vec<Bound<'py, PyAny>>,
    adapter: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_of(scenario)?;
    let mut by: Vec<FormBy> = Vec::new();
    let mut custom: Vec<Arc<PyAllocator>> = Vec::new();
    for m in &methods {
        let (b, c) = form_by(Some(m), adapter.as_ref(), s.game().method)?;
        if by.iter().any(|x| x.label() == b.label()) {
            return Err(bad_argument(
                "compare",
                format!("`{}` is given twice", b.label()),
            ));
        }
        by.push(b);
        custom.extend(c);
    }
    if by.is_empty() {
        by.push(FormBy::Covey(s.game().method));
    }
    covey::scenario::limits::check_round_rows(rounds, s.fleet().len(), by.len())
        .map_err(|e| bad_argument("rounds", e))?;
    let ms: Vec<MethodLabel> = by.iter().map(FormBy::label).collect();
    let result = py
        .detach(|| covey::rounds::run_by(&s, rounds, &by, || false))
        .map_err(|e| game_error(py, Some(&e), format!("{e}"), &custom))?;
    let out = PyDict::new(py);
    out.set_item("files", files(py, &covey::runs::rounds_in_memory(&result))?)?;
    out.set_item("text", result.summary_text(&s, rounds, &ms))?;
    Ok(out)
}
