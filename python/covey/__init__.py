"""covey: coalition formation for heterogeneous UAV networks, from Python.

The paper's leader-follower game, merge-and-split and the other allocators, relay beamforming
and Rapier physics, as covey's command line runs them (the same bytes for the same scenario and
seed), with results as DataFrames (pandas or polars, whichever is installed), your own
allocation method as a Python function, and a PettingZoo environment (`covey.env`).

>>> import covey
>>> result = covey.run(covey.Scenario.paper())
>>> result.tasks[["task", "leader", "members", "completed"]]
"""

from __future__ import annotations

import copyreg
import json
import os
from functools import cached_property
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

from . import _frames
from ._allocator import (
    Allocator,
    JointAllocatorFn,
    Offer,
    OpenTask,
    Task,
    Uav,
    Value,
    invoke as _invoke,
    joint,
)
from ._native import (
    RENDER as _RENDER,
    VERSION as __version__,
    AllocatorError,
    CoveyError,
    InputError,
    Scenario,
    ScenarioError,
)
from . import _native

__all__ = [
    "__version__",
    "Scenario",
    "run",
    "rounds",
    "sweep",
    "solve",
    "beamform",
    "render",
    "methods",
    "scenarios",
    "MissionResult",
    "RoundsResult",
    "Uav",
    "Task",
    "OpenTask",
    "Value",
    "Allocator",
    "JointAllocatorFn",
    "Method",
    "joint",
    "Offer",
    "CoveyError",
    "ScenarioError",
    "InputError",
    "AllocatorError",
]

# What `method=` takes: a method's name, a per-leader allocator, a `@covey.joint` function, or
# None (the scenario's `game.method`).
Method = Union[str, Allocator, JointAllocatorFn, None]


def _scenario_from(toml: str, name: str) -> Scenario:
    return Scenario.from_toml(toml, name)


# A Scenario pickles as its TOML (which holds every edit: `with_settings`, `with_seed`) and its
# name, so process pools and joblib can pass one.
copyreg.pickle(Scenario, lambda s: (_scenario_from, (s.to_toml(), s.name)))


def _scenario(scenario: Union[Scenario, str, "os.PathLike[str]"]) -> Scenario:
    """A Scenario, a built-in one by name (`"paper"`, `"demo:trust"`, …) or a path to one."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, str):
        return Scenario.resolve(scenario)
    if isinstance(scenario, os.PathLike):
        return Scenario.load(scenario)
    raise TypeError(f"expected a covey.Scenario or a path to one, got {type(scenario).__name__}")


def methods() -> List[str]:
    """The names of covey's formation methods."""
    return list(_native.methods())


def scenarios() -> List[str]:
    """The names of the scenarios built into covey: `paper` and the demos (`demo:trust`, …)."""
    return [name for name, _ in _native.scenarios()]


class _Progress:
    """A tqdm bar over simulated seconds when tqdm is installed and asked for; nothing otherwise."""

    def __init__(self, enabled: Optional[bool], desc: str):
        self.bar = None
        if enabled is False:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            if enabled:
                raise ImportError("progress=True needs tqdm: pip install tqdm") from None
            return
        self.tqdm = tqdm
        self.desc = desc
        self.done = 0.0

    def __call__(self, t_s: float, end_s: float, completed: int, collisions: int) -> None:
        if not hasattr(self, "tqdm"):
            return
        if self.bar is None:
            self.bar = self.tqdm(total=round(end_s), desc=self.desc, unit="sim-s", leave=False)
        step = round(t_s) - self.done
        if step > 0:
            self.bar.update(step)
            self.done += step
        self.bar.set_postfix(done=completed, collisions=collisions, refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _table(files: Dict[str, bytes], name: str, frames: Optional[str]) -> Any:
    """File `name` of `files` as a DataFrame: JSON lines or CSV, by its extension."""
    if name not in files:
        raise KeyError(f"no table {name!r}; this run wrote {', '.join(sorted(files))}")
    if name.endswith(".jsonl"):
        return _frames.frame(_frames.jsonl_columns(files[name]), frames)
    if not name.endswith(".csv"):
        raise ValueError(f"{name} is not a table (read its bytes from .files, or .summary)")
    return _frames.frame(_frames.csv_columns(files[name].decode()), frames)


class MissionResult:
    """A physics mission's outputs: the tables `covey run` writes, as DataFrames (each built on
    first use and kept)."""

    def __init__(self, raw: Dict[str, Any], frames: Optional[str]):
        self._raw = raw
        self._frames = frames
        self.summary: Dict[str, Any] = json.loads(raw["files"]["summary.json"])
        """`summary.json` as a dict."""
        self.provenance: Dict[str, Any] = json.loads(raw["run_json"])
        """What `covey run` writes as `run.json` for the same run, as a dict: covey's version and
        commit, the resolved scenario and its SHA-256, the seed, the method (None for your own
        allocator, which `covey rerun` cannot replay), the invocation (`until_s`,
        `trajectories`) and `argv`, here the Python process's command line. Written to a file,
        `covey rerun` repeats the run."""

    def events_jsonl(self) -> bytes:
        """The event log, byte for byte what `covey run` writes to `events.jsonl`."""
        return self._raw["files"]["events.jsonl"]

    @property
    def files(self) -> Dict[str, bytes]:
        """Every file `covey run` would write but `run.json`, by name, as bytes."""
        return dict(self._raw["files"])

    def table(self, name: str) -> Any:
        """The table `name` (`tasks.csv`, `events.jsonl`, …: a file of `files`) as a DataFrame; a
        name the run did not write is a `KeyError` listing those it did."""
        return _table(self._raw["files"], name, self._frames)

    @cached_property
    def events(self) -> Any:
        """`events.jsonl` as a table: one row per event, `t` and `kind` first, None where an event
        has no such field, one type per column. A field that kinds use with different meanings
        is one column per meaning: `members` (ids) beside `members_credit_update` and
        `members_trust_update` (lists of records; in polars lists of structs), `completed`
        (`execution`'s bool) beside `completed_end` (`end`'s count)."""
        return self.table("events.jsonl")

    def events_of(self, kind: str) -> Any:
        """The events of one kind (`formation`, `execution`, `collision`, …; docs/events.schema.json)
        with only that kind's columns, each of one type. A kind covey never writes is a
        `KeyError` listing the kinds."""
        kinds = list(_native.event_kinds())
        if kind not in kinds:
            raise KeyError(f"no event kind {kind!r}; the kinds are {', '.join(kinds)}")
        return _frames.frame(
            _frames.jsonl_columns(self._raw["files"]["events.jsonl"], kind), self._frames
        )

    @cached_property
    def timeseries(self) -> Any:
        """`timeseries.csv`: fleet activity and counts once per `mission.timeseries_interval_s`."""
        return self.table("timeseries.csv")

    @cached_property
    def tasks(self) -> Any:
        """`tasks.csv`: one row per executed task."""
        return self.table("tasks.csv")

    @cached_property
    def targets(self) -> Any:
        """`targets.csv`: every target's outcome (`completed`, `never_detected`, `infeasible`,
        `abandoned`, `in_progress`) and, for each one not completed, the reason with its numbers."""
        return self.table("targets.csv")

    @cached_property
    def members(self) -> Any:
        """`members.csv`: one row per coalition member of each executed task."""
        return self.table("members.csv")

    @cached_property
    def trajectories(self) -> Any:
        """`trajectories.csv` (run with `trajectories=True`)."""
        if "trajectories.csv" not in self._raw["files"]:
            raise ValueError("no trajectories were recorded: run with trajectories=True")
        return self.table("trajectories.csv")

    @cached_property
    def messages(self) -> Any:
        """`messages.csv`: every frame of the negotiation over the radio (a scenario with
        `[network] model = "radio"`; docs/network.md): time, kind, task, sender, receiver, bytes,
        airtime, attempts, receivers, delay and outcome. `summary["network"]` holds its totals."""
        if "messages.csv" not in self._raw["files"]:
            raise ValueError(
                'no messages: the negotiation went over the ideal network; set [network] '
                'model = "radio" in the scenario'
            )
        return self.table("messages.csv")

    @cached_property
    def credits(self) -> Any:
        """Every UAV's final credit and trust: uav, credit, trust, s, f, selfish."""
        s = self.summary
        trust = {t["uav"]: t for t in s["final_trust"]}
        selfish = set(s["selfish"])
        cols: _frames.Columns = {"uav": [], "credit": [], "trust": [], "s": [], "f": [], "selfish": []}
        for c in s["final_credits"]:
            uav, credit = c["uav"], c["credit"]
            t = trust.get(uav, {"trust": 0.5, "s": 0.0, "f": 0.0})
            cols["uav"].append(uav)
            cols["credit"].append(float(credit))
            cols["trust"].append(float(t["trust"]))
            cols["s"].append(float(t["s"]))
            cols["f"].append(float(t["f"]))
            cols["selfish"].append(uav in selfish)
        return _frames.frame(cols, self._frames)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"MissionResult(scenario={s['scenario']!r}, method={s['method']!r}, "
            f"sim_time_s={s['sim_time_s']:.1f}, completed={s['completed']}, failed={s['failed']}, "
            f"collisions={s['collisions']})"
        )


def run(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    until: Optional[float] = None,
    method: Method = None,
    seed: Optional[int] = None,
    trajectories: bool = False,
    threads: int = 1,
    progress: Optional[bool] = None,
    frames: Optional[str] = None,
) -> MissionResult:
    """Flies `scenario` (a Scenario, a path, or `"paper"`) as a physics mission, as `covey run`
    does, and returns its outputs.

    `until` stops at that sim time (default: `mission.duration_s`); `method` is a method's name
    (`covey.methods()`), None for the scenario's `game.method`, or your own allocator
    `f(leader: Uav, task: Task, bidders: list[Uav]) -> list[int]`. `progress`: a tqdm bar when
    tqdm is installed (None: if installed; False: never). `frames`: `auto` (pandas, else
    polars, else dicts), `pandas`, `polars` or `dict`. The GIL is released while it simulates.

    A Python allocator that raises stops the run: `covey.AllocatorError` names the task and the
    leader, with the allocator's exception (and traceback) as its `__cause__`; nothing of the run
    is kept.
    """
    _frames.backend(frames)
    scenario = _scenario(scenario)
    bar = _Progress(progress, f"covey run {scenario.name}")
    try:
        raw = _native.run_mission(
            scenario,
            until=until,
            method=method,
            seed=seed,
            trajectories=trajectories,
            threads=threads,
            progress=bar,
            adapter=_invoke,
        )
    finally:
        bar.close()
    return MissionResult(raw, frames)


class RoundsResult:
    """Operation rounds' outputs: the tables `covey rounds` writes, as DataFrames."""

    def __init__(self, raw: Dict[str, Any], frames: Optional[str]):
        self._raw = raw
        self._frames = frames
        self.text: str = raw["text"]
        """The summary `covey rounds` prints."""

    @property
    def files(self) -> Dict[str, bytes]:
        """Every file `covey rounds` would write but `run.json`, by name, as bytes."""
        return dict(self._raw["files"])

    def table(self, name: str) -> Any:
        """The table `name` (`rounds.csv`, `members.csv`, `credits.csv`) as a DataFrame; a name
        the run did not write is a `KeyError` listing those it did."""
        return _table(self._raw["files"], name, self._frames)

    @cached_property
    def rounds(self) -> Any:
        """`rounds.csv`: one row per coalition per round per method."""
        return self.table("rounds.csv")

    @cached_property
    def members(self) -> Any:
        """`members.csv`: one row per coalition member."""
        return self.table("members.csv")

    @cached_property
    def credits(self) -> Any:
        """`credits.csv`: every UAV's credit and trust after every round, per method."""
        return self.table("credits.csv")

    def __repr__(self) -> str:
        return "RoundsResult(\n" + self.text + ")"


def rounds(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    rounds: int = 30,
    method: Method = None,
    compare: Union[Method, Sequence[Method], None] = None,
    seed: Optional[int] = None,
    frames: Optional[str] = None,
) -> RoundsResult:
    """Plays the paper's operation rounds without physics, as `covey rounds` does.

    `method`: a method's name or your own allocator (as in `covey.run`; None: the scenario's
    `game.method`); `compare`: further methods, names or allocators, each with its own credits
    over the same draws and recorded under its name (an allocator's `__name__`); `seed`
    replaces the scenario's seed. An allocator that raises stops the rounds with
    `covey.AllocatorError`, its exception as `__cause__`.
    """
    _frames.backend(frames)
    scenario = _scenario(scenario)
    if seed is not None:
        scenario = scenario.with_seed(int(seed))
    # One method or allocator given alone is a list of one: a string is not iterated letter by
    # letter (issue 48: `compare="closest"` asked for the methods `c`, `l`, …).
    if compare is not None and (isinstance(compare, str) or callable(compare)):
        compare = [compare]
    methods: List[Any] = []
    if method is not None:
        methods.append(method)
    elif compare:
        methods.append(scenario.method)
    methods.extend(compare or [])
    raw = _native.play_rounds(scenario, rounds=rounds, methods=methods, adapter=_invoke)
    return RoundsResult(raw, frames)


def sweep(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    vary: Optional[Dict[str, Sequence[Any]]] = None,
    seeds: int = 10,
    methods: Optional[Sequence[Method]] = None,
    mode: str = "rounds",
    rounds: int = 30,
    seed: int = 1,
    threads: Optional[int] = None,
    frames: Optional[str] = None,
) -> Any:
    """`covey study sweep` from Python, with methods as a further axis (names or your own
    allocators): every point of the grid `vary` (`{"game.alpha1": [0.5, 1, 2], ...}`, keys as in
    `Scenario.with_settings`, first key slowest) × `seeds` replicates × `methods`, each run
    measured as the study measures it.

    Replicate `r` plays the scenario seed the study's replicate `r` plays (`seed`: the study's
    seed, 1 as in the CLI), the same at every point and for every method, so the comparisons are paired.
    `mode`: `"rounds"` (`rounds` operation rounds, no physics) or `"mission"` (the physics
    mission to `mission.duration_s`). `methods`: None for the scenario's `game.method`; a
    Python allocator is recorded under its `__name__`. `threads`: runs played at once (the GIL
    is released while covey plays; a Python allocator takes it for each call). Default: the
    machine's cores.

    One row per run: `point`, the keys of `vary`, `replicate`, `scenario_seed`, `method`,
    `status` (`ok`, or `failed` with `reason`: a point whose scenario does not validate, or a
    run that fails), `executed`, then the mode's metrics (`covey study sweep`'s raw.csv columns;
    None where undefined). A Python allocator that raises stops the sweep with
    `covey.AllocatorError`, as in `covey.rounds`.
    """
    import itertools
    from concurrent.futures import ThreadPoolExecutor

    _frames.backend(frames)
    base = _scenario(scenario)
    if mode not in ("rounds", "mission"):
        raise ValueError(f"mode: expected 'rounds' or 'mission', got {mode!r}")
    if seeds < 1:
        raise ValueError(f"seeds: expected at least 1 replicate, got {seeds}")
    vary = dict(vary or {})
    for key, values in vary.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
            raise ValueError(f"vary[{key!r}]: expected a non-empty list of values, got {values!r}")
    chosen: List[Any] = list(methods) if methods else [base.method]
    labels = [m if isinstance(m, str) else getattr(m, "__name__", "python") for m in chosen]
    if len(set(labels)) != len(labels):
        raise ValueError(f"methods: a method is given twice ({', '.join(labels)})")
    keys = list(vary)
    points = list(itertools.product(*(vary[k] for k in keys))) if keys else [()]
    metrics = _native.sweep_metrics(mode)
    metric_names = [name for name, _ in metrics]
    counts = {name for name, count in metrics if count}
    runs: List[tuple] = []
    for p, values in enumerate(points):
        try:
            point_scenario: Optional[Scenario] = base.with_settings(**dict(zip(keys, values)))
            reason = None
        except (ScenarioError, ValueError, TypeError) as e:
            point_scenario, reason = None, str(e).replace("\n", "; ")
        for r in range(seeds):
            s_seed = _native.replicate_seed(seed, r)
            for m, label in zip(chosen, labels):
                runs.append((p, values, r, s_seed, m, label, point_scenario, reason))

    def play(run: tuple) -> Dict[str, Any]:
        p, values, r, s_seed, m, label, s, reason = run
        row: Dict[str, Any] = {"point": p}
        row.update(zip(keys, values))
        row.update(replicate=r, scenario_seed=s_seed, method=label)
        if s is None:
            out: Dict[str, Any] = {"status": "failed", "reason": reason, "executed": None, "metrics": {}}
        else:
            out = _native.measure_run(s.with_seed(s_seed), mode, rounds, m, adapter=_invoke)
        row.update(status=out["status"], reason=out["reason"], executed=out["executed"])
        for k in metric_names:
            v = out["metrics"].get(k)
            # Counts cross as floats: whole numbers, handed back as ints.
            row[k] = int(v) if k in counts and v is not None else v
        return row

    workers = threads if threads is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"threads: expected at least 1, got {workers}")
    if workers == 1:
        rows = [play(run) for run in runs]
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            rows = list(pool.map(play, runs))
    cols: _frames.Columns = {}
    for name in ["point", *keys, "replicate", "scenario_seed", "method", "status", "reason", "executed", *metric_names]:
        cols[name] = [row[name] for row in rows]
    return _frames.frame(cols, frames, ints=counts)


def solve(problem: Dict[str, Any], bound: bool = False, bound_nodes: int = 20_000) -> Dict[str, Any]:
    """One formation problem (`covey solve`'s JSON schema, as a dict) and its coalitions; with
    `bound=True` also `bound`, the exact coverage bound (`covey solve --bound`: the most tasks
    any assignment covers, one task per UAV, leaders fixed, solved by HiGHS: `optimal` with
    `incumbent` = `dual_bound` the proven optimum; `optimal` False when `bound_nodes`
    branch-and-bound nodes stopped the search first, `incumbent` and `dual_bound` bracketing it)."""
    nodes = int(bound_nodes) if bound else None
    return json.loads(_native.solve_json(json.dumps(problem), bound=nodes))


def beamform(problem: Dict[str, Any]) -> Dict[str, Any]:
    """One relay-beamforming problem (`covey beamform`'s JSON schema, as a dict) solved."""
    return json.loads(_native.beamform_json(json.dumps(problem)))


def render(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    at: float,
    size: tuple = (960, 540),
    method: Optional[str] = None,
    camera: str = "orbit",
) -> Any:
    """The mission of `scenario` at `at` seconds drawn offscreen (wgpu; Mesa's lavapipe where
    there is no GPU): a NumPy `uint8` array of shape (height, width, 4), RGBA."""
    if not _RENDER:
        raise CoveyError(
            "covey.render needs the package built with its `render` feature: "
            'MATURIN_PEP517_ARGS="--features render" pip install ./python'
        )
    try:
        import numpy as np
    except ImportError:
        raise ImportError("covey.render returns a NumPy array: pip install numpy") from None
    scenario = _scenario(scenario)
    w, h = size
    px, w, h = _native.render_rgba(scenario, at, width=w, height=h, method=method, camera=camera)
    return np.frombuffer(px, dtype=np.uint8).reshape(h, w, 4).copy()
