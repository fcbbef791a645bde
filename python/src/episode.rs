//! `covey._native.Episode`: the paper's operation rounds with the followers' answers chosen from
//! Python, the core of `covey.env.CoalitionEnv`.

use crate::errors::bad_argument;
use crate::run::form_by;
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
    /// The Python allocator the leaders use, if one was given (for its exception).
    custom: Option<std::sync::Arc<crate::allocator::PyAllocator>>,
}

#[pymethods]
impl PyEpisode {
    #[new]
    #[pyo3(signature = (scenario, rounds = 30, method = None, reward = "credit", adapter = None))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        rounds: u32,
        method: Option<&Bound<'_, PyAny>>,
        reward: &str,
        adapter: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        let s = scenario_of(scenario)?;
        covey::scenario::limits::check_rounds(rounds).map_err(|e| bad_argument("rounds", e))?;
        let (method, custom) = form_by(method, adapter.as_ref(), s.game().method)?;
        let reward = Reward::from_name(reward).ok_or_else(|| {
            bad_argument(
                "reward",
                format!("expected `credit` or `utility`, got `{reward}`"),
            )
        })?;
        Ok(PyEpisode {
            inner: Episode::new(&s, method, rounds, reward),
            custom,
        })
    }

    /// The round about to be played: `{round, uavs: [(id, (x,y,z), speed, [amounts], credit,
    /// trust)], tasks: [(id, leader, (x,y,z), [requirement])], proposals: {uav: [(task, leader,
    /// [requirement], distance_m, travel_s, pay, share)]}}`: `pay` the credit serving with the
    /// leader alone would give (`covey::game::pair_terms`), `share` its part of the task's value.
    fn offer<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = self.inner.offer();
        let game = &self.inner.scenario().game();
        let d = PyDict::new(py);
        d.set_item("round", o.round)?;
        let uavs = PyList::empty(py);
        for u in &o.uavs {
            uavs.append((
                u.id.get(),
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
                t.id.get(),
                t.leader.get(),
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
                    p.task.get(),
                    p.leader.get(),
                    p.requirement.clone(),
                    p.distance_m,
                    p.travel_s,
                    p.pay,
                    p.share,
                ))?;
            }
            proposals.set_item(u.get(), l)?;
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
        answers: BTreeMap<u32, u32>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let answers: BTreeMap<UavId, TaskId> = answers
            .into_iter()
            .map(|(u, t)| (UavId(u), TaskId(t)))
            .collect();
        let custom = self.custom.clone();
        let r = py
            .detach(|| self.inner.step(&answers))
            .map_err(|e| match e {
                covey::game::GameError::Allocator { .. } => {
                    crate::run::game_error(py, Some(&e), e.to_string(), custom.as_slice())
                }
                e => bad_argument("answers", e.to_string()),
            })?;
        let d = PyDict::new(py);
        d.set_item("round", r.round)?;
        d.set_item("rewards", by_number(&r.rewards))?;
        d.set_item("credit_gain", by_number(&r.credit_gain))?;
        d.set_item("done", r.done)?;
        let cs = PyList::empty(py);
        for c in &r.coalitions {
            cs.append((
                c.coalition.task.get(),
                c.coalition.leader.get(),
                c.coalition
                    .members
                    .iter()
                    .map(|m| m.get())
                    .collect::<Vec<u32>>(),
                c.coalition.formed,
                c.outcome.as_ref().is_some_and(|o| o.completed()),
            ))?;
        }
        d.set_item("coalitions", cs)?;
        Ok(d)
    }

    /// The last round played (before the first step, the round about to be played) drawn
    /// offscreen: `(rgba bytes, width, height)`. Needs the `render` feature.
    #[pyo3(signature = (width = 960, height = 540))]
    fn render_rgba<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<(Bound<'py, pyo3::types::PyBytes>, u32, u32)> {
        let scene = self
            .inner
            .scene()
            .map_err(|e| crate::CoveyError::new_err(e.to_string()))?;
        crate::render::scene_rgba(py, scene, width, height)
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
    fn uav_ids(&self) -> Vec<u32> {
        self.inner.standings().keys().map(|u| u.get()).collect()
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
    fn standings(&self) -> BTreeMap<u32, (f64, f64)> {
        let game = &self.inner.scenario().game();
        self.inner
            .standings()
            .iter()
            .map(|(u, s)| (u.get(), (s.credit, game.trust_of(s.trust))))
            .collect()
    }
}

/// A map keyed by UAV id as Python sees it: keyed by the number.
fn by_number(m: &BTreeMap<UavId, f64>) -> BTreeMap<u32, f64> {
    m.iter().map(|(u, &v)| (u.get(), v)).collect()
}
