//! `covey.Scenario`: a validated scenario, loaded from a file, TOML text or the embedded paper
//! scenario, with settings changed by dotted key.

use crate::errors::{bad_argument, scenario_error};
use covey::scenario::Scenario;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;

/// A validated covey scenario (immutable: every change returns a new one).
#[pyclass(module = "covey", name = "Scenario", frozen)]
pub struct PyScenario {
    pub inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// Reads and validates the scenario file at `path`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        covey::scenario::load(&path)
            .map(|inner| PyScenario { inner })
            .map_err(scenario_error)
    }

    /// Parses and validates scenario TOML text; `name` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: &str, name: &str) -> PyResult<Self> {
        covey::scenario::parse(text, name)
            .map(|inner| PyScenario { inner })
            .map_err(scenario_error)
    }

    /// A scenario by name: one built into covey (`paper`, `demo:trust`, …; `covey.scenarios()`)
    /// or a path.
    #[staticmethod]
    fn resolve(name: &str) -> PyResult<Self> {
        covey::scenario::resolve(name)
            .map(|inner| PyScenario { inner })
            .map_err(scenario_error)
    }

    /// The embedded paper scenario (`scenarios/paper.toml`).
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        covey::scenario::resolve("paper")
            .map(|inner| PyScenario { inner })
            .map_err(scenario_error)
    }

    /// This scenario with settings changed by dotted key, e.g.
    /// `with_settings(**{"game.alpha1": 0.5, "mission.avoidance": "orca"})`.
    #[pyo3(signature = (**settings))]
    fn with_settings(&self, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut pairs = Vec::new();
        if let Some(d) = settings {
            for (k, v) in d.iter() {
                let key: String = k.extract()?;
                let value = toml_value(&v).map_err(|m| bad_argument(&key, m))?;
                pairs.push((key, value));
            }
        }
        self.inner
            .with_settings(&pairs)
            .map(|inner| PyScenario { inner })
            .map_err(scenario_error)
    }

    /// This scenario with `scenario.seed` set to `seed`.
    fn with_seed(&self, seed: u64) -> Self {
        PyScenario {
            inner: self.inner.with_seed(seed),
        }
    }

    /// The scenario as TOML text (every setting written out); `from_toml` reads it back.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// The scenario's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed()
    }

    /// The formation method the scenario names (`game.method`).
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.game().method.name()
    }

    /// UAVs in the fleet.
    #[getter]
    fn uavs(&self) -> usize {
        self.inner.fleet().len()
    }

    /// Targets.
    #[getter]
    fn targets(&self) -> usize {
        self.inner.targets().len()
    }

    /// The resource types' names, in order.
    #[getter]
    fn resources(&self) -> Vec<String> {
        self.inner
            .resources()
            .iter()
            .map(|r| r.name.clone())
            .collect()
    }

    /// `mission.duration_s`.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner.mission().duration_s
    }

    /// What the scenario shows (`[scenario] description`).
    #[getter]
    fn description(&self) -> String {
        self.inner.file().scenario.description.clone()
    }

    /// What validation found allowed but probably not meant, one message each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner
            .warnings()
            .iter()
            .map(|w| w.to_string())
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, seed={}, uavs={}, targets={}, method={:?})",
            self.inner.name(),
            self.inner.seed(),
            self.inner.fleet().len(),
            self.inner.targets().len(),
            self.inner.game().method.name()
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScenario>()
            .is_ok_and(|o| o.get().inner.file() == self.inner.file())
    }
}

/// A Python value as a TOML value: bool, int, float, str, and lists or dicts of them.
fn toml_value(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(
            v.extract::<bool>().map_err(|e| e.to_string())?,
        ));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| "an integer within ±2^63".to_string());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(
            v.extract::<f64>().map_err(|e| e.to_string())?,
        ));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(
            v.extract::<String>().map_err(|e| e.to_string())?,
        ));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v
            .try_iter()
            .map_err(|e| e.to_string())?
            .collect::<PyResult<_>>()
            .map_err(|e| e.to_string())?;
        return items
            .iter()
            .map(toml_value)
            .collect::<Result<_, _>>()
            .map(toml::Value::Array);
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, val) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| "dict keys must be str".to_string())?;
            t.insert(key, toml_value(&val)?);
        }
        return Ok(toml::Value::Table(t));
    }
    let kind = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "expected a bool, int, float, str, list or dict, got {kind}"
    ))
}

/// `scenario` as covey's scenario, or a TypeError.
pub fn scenario_of(scenario: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    scenario
        .cast::<PyScenario>()
        .map(|s| s.get().inner.clone())
        .map_err(|_| PyTypeError::new_err("expected a covey.Scenario"))
}
