//! A Python function as the leaders' allocator: `covey.run(..., method=f)`.
//!
//! covey's game calls [`PyAllocator::allocate`] with the task's context; it takes the GIL, hands
//! the Python adapter (`covey._allocator.invoke`) the leader, the task and the bidders as plain
//! tuples and a [`TaskOracle`] for `task.snr`, `task.covers` and `task.value`, and turns the ids
//! returned into the coalition (`formed_from_ids`: the leader and the members that already said
//! Yes added, an id that did not bid an error naming it). The first Python exception is kept, so
//! that `covey.run` raises it as the `__cause__` of its `AllocatorError`. A function marked with
//! `covey.joint` is a [`JointAllocator`] instead: it is handed every pending task at once
//! (`covey._allocator.invoke_joint`) and returns each task's members.

use covey::game::{formed_from_ids, Allocator, Formed, GameError, JointAllocator, TaskContext};
use covey::model::UavId;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};

/// A Python callable `f(leader, task, bidders) -> list[int]` as an [`Allocator`].
pub struct PyAllocator {
    /// The user's function.
    pub func: Py<PyAny>,
    /// `covey._allocator.invoke`, which builds the dataclasses and calls `func`.
    pub adapter: Py<PyAny>,
    /// The name the outputs record.
    pub name: String,
    /// The first exception the function raised.
    pub failure: Mutex<Option<PyErr>>,
}

impl PyAllocator {
    /// The exception the function raised, if it did.
    pub fn take_failure(&self) -> Option<PyErr> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }

    fn fail(&self, ctx: &TaskContext<'_>, err: PyErr, py: Python<'_>) -> GameError {
        let reason = match err.value(py).repr() {
            Ok(r) => format!("it raised {r}"),
            Err(_) => "it raised an exception".into(),
        };
        if let Ok(mut f) = self.failure.lock() {
            f.get_or_insert(err);
        }
        GameError::Allocator {
            name: self.name.clone(),
            task: ctx.task.id,
            leader: ctx.task.leader,
            reason,
        }
    }
}

/// `(id, (x, y, z), speed_mps, [amounts by type], credit, trust, distance_m)` of candidate `i`.
// Ids cross into Python as plain integers.
type UavTuple = (u32, (f64, f64, f64), f64, Vec<f64>, f64, f64, f64);
// Another task of the negotiation: id, leader, position, requirement.
type OpenTuple = (u32, u32, (f64, f64, f64), Vec<f64>);

fn uav_tuple(ctx: &TaskContext<'_>, i: usize) -> UavTuple {
    let u = ctx.uavs[i];
    let c = &ctx.candidates[i];
    (
        u.id.get(),
        (u.position.x, u.position.y, u.position.z),
        u.speed_mps,
        u.resources.clone(),
        u.credit,
        ctx.game().trust_of(u.trust),
        c.distance_m,
    )
}

/// The task as Python's `covey.Task` is built from it: id, leader, position, requirement, the
/// ids of `fixed`, (time, deadline), the other open tasks.
type TaskTuple = (
    u32,
    u32,
    (f64, f64, f64),
    Vec<f64>,
    Vec<u32>,
    (f64, f64),
    Vec<OpenTuple>,
);

fn task_tuple(ctx: &TaskContext<'_>, fixed: &[usize]) -> TaskTuple {
    let t = ctx.task;
    let open: Vec<OpenTuple> = ctx
        .tasks
        .iter()
        .filter(|o| o.id != t.id)
        .map(|o| {
            (
                o.id.get(),
                o.leader.get(),
                (o.position.x, o.position.y, o.position.z),
                o.requirement.clone(),
            )
        })
        .collect();
    (
        t.id.get(),
        t.leader.get(),
        (t.position.x, t.position.y, t.position.z),
        t.requirement.clone(),
        fixed.iter().map(|&i| ctx.candidates[i].id.get()).collect(),
        (ctx.time_s, ctx.f_delta_s),
        open,
    )
}

/// The context an oracle reads, while its allocator call lasts (`None` after).
#[derive(Clone)]
struct Live(Arc<Mutex<Option<CtxPtr>>>);

/// A `TaskContext` borrowed by the allocator call in progress.
struct CtxPtr(*const TaskContext<'static>);

// SAFETY: the pointer is only dereferenced under `Live`'s lock, and `Live::end` clears it (under
// the same lock) before the call that made it returns, while the `TaskContext` is still
// borrowed. The lock serialises every read of the context, from whichever thread, and the thread
// that owns it is blocked in the Python call meanwhile, so no two threads touch it at once.
unsafe impl Send for CtxPtr {}

impl Live {
    fn new(ctx: &TaskContext<'_>) -> Self {
        let ptr = ctx as *const TaskContext<'_> as *const TaskContext<'static>;
        Live(Arc::new(Mutex::new(Some(CtxPtr(ptr)))))
    }

    fn lock(&self) -> MutexGuard<'_, Option<CtxPtr>> {
        // A panic while the lock was held leaves nothing half-written: the guarded value is
        // only ever replaced whole.
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Ends the call: every oracle made from it refuses from now on.
    fn end(&self) {
        *self.lock() = None;
    }
}

/// The oracle of the call `live` stands for.
fn oracle(live: &Live) -> TaskOracle {
    TaskOracle { live: live.clone() }
}

impl Allocator for PyAllocator {
    fn allocate(&self, ctx: &TaskContext<'_>, fixed: &[usize]) -> Result<Formed, GameError> {
        Python::attach(|py| {
            let live = Live::new(ctx);
            let names: Vec<String> = ctx.resources.iter().map(|r| r.name.clone()).collect();
            let task = task_tuple(ctx, fixed);
            let leader = uav_tuple(ctx, 0);
            let bidders: Vec<UavTuple> = (1..ctx.len()).map(|i| uav_tuple(ctx, i)).collect();
            let called = Py::new(py, oracle(&live)).and_then(|o| {
                self.adapter.call1(
                    py,
                    (self.func.clone_ref(py), names, leader, task, bidders, o),
                )
            });
            live.end();
            let ids: Vec<UavId> = match called.and_then(|r| r.extract::<Vec<u32>>(py)) {
                Ok(ids) => ids.into_iter().map(UavId).collect(),
                Err(e) => return Err(self.fail(ctx, e, py)),
            };
            formed_from_ids(ctx, fixed, &ids, &self.name)
        })
    }
}

/// A Python callable `f(offers) -> {task: [ids]}` marked with `covey.joint` (its adapter is
/// `covey._allocator.invoke_joint`) as a [`JointAllocator`]: every pending task at once.
impl JointAllocator for PyAllocator {
    fn assign(&self, tasks: &[TaskContext<'_>]) -> Result<Vec<Vec<usize>>, GameError> {
        let Some(first) = tasks.first() else {
            return Ok(Vec::new());
        };
        Python::attach(|py| {
            let lives: Vec<Live> = tasks.iter().map(Live::new).collect();
            let names: Vec<String> = first.resources.iter().map(|r| r.name.clone()).collect();
            let items: PyResult<Vec<_>> = tasks
                .iter()
                .zip(&lives)
                .map(|(ctx, live)| {
                    let bidders: Vec<UavTuple> =
                        (1..ctx.len()).map(|i| uav_tuple(ctx, i)).collect();
                    Py::new(py, oracle(live))
                        .map(|o| (uav_tuple(ctx, 0), task_tuple(ctx, &[]), bidders, o))
                })
                .collect();
            let called = items.and_then(|items| {
                self.adapter
                    .call1(py, (self.func.clone_ref(py), names, items))
            });
            lives.iter().for_each(Live::end);
            let mut chosen: BTreeMap<u32, Vec<u32>> =
                match called.and_then(|r| r.extract::<BTreeMap<u32, Vec<u32>>>(py)) {
                    Ok(m) => m,
                    Err(e) => return Err(self.fail(first, e, py)),
                };
            let bad = |ctx: &TaskContext<'_>, reason: String| GameError::Allocator {
                name: self.name.clone(),
                task: ctx.task.id,
                leader: ctx.task.leader,
                reason,
            };
            let mut owner: BTreeMap<UavId, u32> = BTreeMap::new();
            let mut out = Vec::with_capacity(tasks.len());
            for ctx in tasks {
                let ids: Vec<UavId> = chosen
                    .remove(&ctx.task.id.get())
                    .unwrap_or_default()
                    .into_iter()
                    .map(UavId)
                    .collect();
                let formed = formed_from_ids(ctx, &[], &ids, &self.name)?;
                for &i in &formed.members[1..] {
                    let id = ctx.candidates[i].id;
                    if let Some(other) = owner.insert(id, ctx.task.id.get()) {
                        return Err(bad(
                            ctx,
                            format!(
                                "it put UAV {id} in the coalitions of tasks {other} and {}",
                                ctx.task.id
                            ),
                        ));
                    }
                }
                out.push(formed.members);
            }
            if let Some((&task, _)) = chosen.iter().next() {
                return Err(bad(
                    first,
                    format!("it returned task {task}, which is not among the tasks offered"),
                ));
            }
            Ok(out)
        })
    }
}

/// What `covey.Task.snr`, `.covers` and `.value` ask of the task being formed; valid only
/// during the allocator call it was made for. Any thread may hold, ask or drop it: after the
/// call it answers with a `RuntimeError`, never a panic.
#[pyclass(module = "covey", frozen)]
pub struct TaskOracle {
    live: Live,
}

impl TaskOracle {
    fn with<R>(
        &self,
        ids: Vec<u32>,
        f: impl FnOnce(&TaskContext<'_>, &[usize]) -> PyResult<R>,
    ) -> PyResult<R> {
        let guard = self.live.lock();
        let Some(CtxPtr(ptr)) = guard.as_ref() else {
            return Err(PyRuntimeError::new_err(
                "this covey.Task can only be asked during the allocator call it was given to",
            ));
        };
        // SAFETY: see `CtxPtr`: the pointer is set only while the context is borrowed, and the
        // guard held until `f` returns keeps `Live::end` from clearing it meanwhile.
        let ctx = unsafe { &**ptr };
        let mut idx = Vec::with_capacity(ids.len() + 1);
        idx.push(0);
        for id in ids {
            match ctx.candidates.iter().position(|c| c.id == id) {
                Some(i) => idx.push(i),
                None => {
                    return Err(PyValueError::new_err(format!(
                        "UAV {id} is neither the leader nor a bidder of task {}",
                        ctx.task.id
                    )))
                }
            }
        }
        idx.sort_unstable();
        idx.dedup();
        f(ctx, &idx)
    }
}

#[pymethods]
impl TaskOracle {
    /// The relay SNR at the base (linear) of the leader with `ids`.
    fn snr(&self, ids: Vec<u32>) -> PyResult<f64> {
        self.with(ids, |ctx, idx| {
            ctx.value(idx)
                .map(|v| v.snr)
                .map_err(|e| crate::CoveyError::new_err(e.to_string()))
        })
    }

    /// Whether the leader with `ids` covers every required type.
    fn covers(&self, ids: Vec<u32>) -> PyResult<bool> {
        self.with(ids, |ctx, idx| Ok(ctx.covers(idx)))
    }

    /// `v(S)` of the leader with `ids`: `(total, feasible, snr, {term: value})`.
    fn value(&self, ids: Vec<u32>) -> PyResult<(f64, bool, f64, Vec<(&'static str, f64)>)> {
        self.with(ids, |ctx, idx| {
            let v = ctx
                .value(idx)
                .map_err(|e| crate::CoveyError::new_err(e.to_string()))?;
            let t = v.terms;
            Ok((
                v.total,
                v.feasible,
                v.snr,
                vec![
                    ("credit", t.credit),
                    ("snr", t.snr),
                    ("resources", t.resources),
                    ("deadline", t.deadline),
                    ("collision", t.collision),
                ],
            ))
        })
    }
}
