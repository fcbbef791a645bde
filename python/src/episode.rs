//! `covey._native.Episode`: the paper's operation rounds with the followers' answers chosen from
//! Python, the core of `covey.env.CoalitionEnv`.

use crate::errors::bad_argument;
use crate::run::method_named;
use crate::scenario::scenario_of;
use covey::model::{TaskId, UavId};
use covey::rounds::{Episode, Reward};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::BTreeMap;

/// Operation rounds whose followers answer as told.
#[pyclass(module = "covey", name = "Episode")]
pub struct PyEpisode {
    inner: Episode,
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (scenario, rounds = 30, method = None, reward = "credit"))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        rounds: u32,
        method: Option<String>,
        reward: &str,
    ) -> PyResult<Self> {
        let s = scenario_of(scenario)?;
        if rounds == 0 {
            return Err(bad_argument("rounds", "expected at least 1 round".into()));
        }
        let method = match method {
            Some(m) => method_named(&m)?,
            None => s.game().method,
        };
        let reward = Reward::from_name(reward).ok_or_else(|| {
            bad_argument(
                "reward",
                format!("expected `credit` or `utility`, got `{reward}`"),
            )
        })?;
        Ok(PyEpisode {
            inner: Episode::new(&s, method, rounds, reward),
        })
    }

    /// The round about to be played: `{round, uavs: [(id, (x,y,z), speed, [amounts], credit,
    /// trust)], tasks: [(id, leader, (x,y,z), [requirement])], proposals: {uav: [(task, leader,
    /// [requirement], distance_m, travel_s)]}}`.
    fn offer<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = self.inner.offer();
        let game = &self.inner.scenario().game();
        let d = PyDict::new(py);
        d.set_item("round", o.round)?;
        let uavs = PyList::empty(py);
        for u in &o.uavs {
            uavs.append((
                u.id,
                (u.position.x, u.position.y, u.position.z),
                u.speed_mps,
                u.resources.clone(),
                u.credit,
                game.trust_of(u.trust),
            ))?;
        }
        d.set_item("uavs", uavs)?;
        let tasks = PyList::empty(py);
        for t in &o.tasks {
            tasks.append((
                t.id,
                t.leader,
                (t.position.x, t.position.y, t.position.z),
                t.requirement.clone(),
            ))?;
        }
        d.set_item("tasks", tasks)?;
        let proposals = PyDict::new(py);
        for (u, ps) in &o.proposals {
            let l = PyList::empty(py);
            for p in ps {
                l.append((
                    p.task,
                    p.leader,
                    p.requirement.clone(),
                    p.distance_m,
                    p.travel_s,
                ))?;
            }
            proposals.set_item(*u, l)?;
        }
        d.set_item("proposals", proposals)?;
        Ok(d)
    }

    /// Plays the offered round with `answers` (`{uav: task}`; UAVs not in it answer nothing):
    /// `{round, rewards: {uav: r}, credit_gain: {uav: ΔC}, done, coalitions: [(task, leader,
    /// [members], formed, completed)]}`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        answers: BTreeMap<UavId, TaskId>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let r = py
            .detach(|| self.inner.step(&answers))
            .map_err(|e| bad_argument("answers", e.to_string()))?;
        let d = PyDict::new(py);
        d.set_item("round", r.round)?;
        d.set_item("rewards", r.rewards)?;
        d.set_item("credit_gain", r.credit_gain)?;
        d.set_item("done", r.done)?;
        let cs = PyList::empty(py);
        for c in &r.coalitions {
            cs.append((
                c.coalition.task,
                c.coalition.leader,
                c.coalition.members.clone(),
                c.coalition.formed,
                c.outcome.as_ref().is_some_and(|o| o.completed()),
            ))?;
        }
        d.set_item("coalitions", cs)?;
        Ok(d)
    }

    /// Rounds in the episode.
    #[getter]
    fn rounds(&self) -> u32 {
        self.inner.rounds()
    }

    /// The resource types' names.
    #[getter]
    fn resources(&self) -> Vec<String> {
        self.inner
            .scenario()
            .resources()
            .iter()
            .map(|r| r.name.clone())
            .collect()
    }

    /// Every UAV's id, ascending.
    #[getter]
    fn uav_ids(&self) -> Vec<UavId> {
        self.inner.standings().keys().copied().collect()
    }

    /// The most tasks one round can hold (the scenario's targets).
    #[getter]
    fn max_tasks(&self) -> usize {
        self.inner.scenario().targets().len()
    }

    /// The field's horizontal radius, metres.
    #[getter]
    fn field_radius_m(&self) -> f64 {
        self.inner.scenario().field().radius_m
    }

    /// `{uav: (credit, trust)}` now.
    fn standings(&self) -> BTreeMap<UavId, (f64, f64)> {
        let game = &self.inner.scenario().game();
        self.inner
            .standings()
            .iter()
            .map(|(&u, s)| (u, (s.credit, game.trust_of(s.trust))))
            .collect()
    }
}
