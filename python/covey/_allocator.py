"""Your own allocation method: covey calls `invoke` for every coalition a leader forms with a
Python function, which receives plain dataclasses and returns the members' ids."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Mapping, Sequence, Tuple

Vec3 = Tuple[float, float, float]


@dataclass(frozen=True)
class Uav:
    """A UAV as a leader's allocator sees it (the leader itself, or one bidder)."""

    id: int
    """The UAV's id."""
    position: Vec3
    """Where it is now, metres (x, y, z; z up)."""
    speed_mps: float
    """Its maximum speed, m/s."""
    resources: Dict[str, float]
    """What it holds, by resource type name."""
    credit: float
    """Its cooperation credit `C_i`."""
    trust: float
    """Its trust `(s + 1) / (s + f + 2)` (0.5 with no evidence)."""
    distance_m: float
    """Its distance to the task's target, metres (covey's, bit for bit)."""


@dataclass(frozen=True)
class Task:
    """The task a leader is forming a coalition for.

    `snr`, `covers` and `value` evaluate any candidate set (ids of bidders; the leader is always
    counted) with covey's own functions; they work only during the allocator call.
    """

    id: int
    """The task's id."""
    leader: int
    """The leader's id."""
    position: Vec3
    """The target's position, metres."""
    requirement: Dict[str, float]
    """What it needs, by resource type name (0: not required)."""
    fixed: Tuple[int, ...]
    """Bidders that already said Yes to this leader in an earlier request round: they stay in
    the coalition whatever the allocator returns."""
    time_s: float = 0.0
    """When the negotiation happens: the mission's sim time, seconds (in `covey.rounds` and the
    env, the round number)."""
    deadline_s: float = 0.0
    """`f_δ(ρ) = κ ρ / v̄`, seconds (MODEL.md §3): the value's deadline term is
    `−max δ_i / deadline_s` while every member's travel time `δ_i ≤ deadline_s`, and the
    penalty `−L` beyond."""
    open_tasks: Tuple["OpenTask", ...] = ()
    """The other tasks negotiated at the same time (their leaders compete for the same
    bidders)."""
    _oracle: Any = field(repr=False, compare=False, default=None)

    def snr(self, member_ids: Iterable[int]) -> float:
        """The optimal relay SNR at the base station (linear) of the leader with `member_ids`."""
        return self._oracle.snr(list(member_ids))

    def covers(self, member_ids: Iterable[int]) -> bool:
        """Whether the leader with `member_ids` holds every required type (MODEL.md §3's test)."""
        return self._oracle.covers(list(member_ids))

    def value(self, member_ids: Iterable[int]) -> "Value":
        """`v(S)` of the leader with `member_ids`, with its terms."""
        total, feasible, snr, terms = self._oracle.value(list(member_ids))
        return Value(total=total, feasible=feasible, snr=snr, terms=dict(terms))


@dataclass(frozen=True)
class OpenTask:
    """Another task of the same negotiation."""

    id: int
    leader: int
    position: Vec3
    requirement: Dict[str, float]


@dataclass(frozen=True)
class Value:
    """`v(S)` as covey computes it."""

    total: float
    feasible: bool
    """No term is at its penalty: resources cover, SNR meets the threshold, deadline met."""
    snr: float
    terms: Dict[str, float]
    """The weighted terms: credit, snr, resources, deadline, collision."""


Allocator = Callable[[Uav, Task, List[Uav]], Sequence[int]]


def _uav(names: List[str], t: tuple) -> Uav:
    uid, pos, speed, amounts, credit, trust, distance = t
    return Uav(
        id=uid,
        position=tuple(pos),
        speed_mps=speed,
        resources=dict(zip(names, amounts)),
        credit=credit,
        trust=trust,
        distance_m=distance,
    )


def _task(names: List[str], task: tuple, oracle: Any) -> Task:
    tid, lid, pos, requirement, fixed, (time_s, deadline_s), open_tasks = task
    return Task(
        id=tid,
        leader=lid,
        position=tuple(pos),
        requirement=dict(zip(names, requirement)),
        fixed=tuple(fixed),
        time_s=time_s,
        deadline_s=deadline_s,
        open_tasks=tuple(
            OpenTask(id=o[0], leader=o[1], position=tuple(o[2]), requirement=dict(zip(names, o[3])))
            for o in open_tasks
        ),
        _oracle=oracle,
    )


def _ids(got: Any) -> List[int]:
    if got is None or isinstance(got, (str, bytes, dict)):
        raise TypeError(f"an allocator returns a list of UAV ids, not {type(got).__name__}")
    ids = []
    for x in got:
        if isinstance(x, bool) or not hasattr(x, "__index__"):
            raise TypeError(f"an allocator returns UAV ids (ints), got {x!r}")
        i = int(x.__index__())
        if not 0 <= i < 2**32:
            raise ValueError(f"an allocator returns UAV ids (ints from 0 to 2**32 - 1), got {i}")
        ids.append(i)
    return ids


def invoke(func: Allocator, names: List[str], leader: tuple, task: tuple, bidders: List[tuple], oracle: Any) -> List[int]:
    """Calls `func(leader, task, bidders)` with dataclasses and returns its ids as ints."""
    return _ids(func(_uav(names, leader), _task(names, task, oracle), [_uav(names, b) for b in bidders]))


@dataclass(frozen=True)
class Offer:
    """One pending task as a joint allocator sees it: its leader, the task (with `snr`, `covers`
    and `value` for any set of its leader and bidders) and the UAVs that bid for it."""

    leader: Uav
    task: Task
    bidders: Tuple[Uav, ...]


# Mapping, not Dict: Dict is invariant in its values, so a function annotated
# `-> dict[int, list[int]]`, as the docs write it, would not type-check against Dict[int, Sequence].
JointAllocatorFn = Callable[[List[Offer]], Mapping[int, Sequence[int]]]


def joint(func: JointAllocatorFn) -> JointAllocatorFn:
    """Marks `func(offers) -> {task_id: [uav ids]}` as a *joint* allocator: it sees every task
    negotiated together at once (a list of `covey.Offer`, by task id) and returns each task's
    members (the leader is added where absent; a task left out is its leader alone), like
    covey's `switch` and `matching`. covey checks the answer: an id that did not bid for that
    task, an id given twice, or a UAV in two tasks' coalitions is an `AllocatorError`. Use it
    wherever a method is taken (`run`, `rounds`, `sweep`, the env): `method=covey.joint(f)`, or
    `@covey.joint` above `def f`."""
    if not callable(func):
        raise TypeError(f"covey.joint takes a function, got {type(func).__name__}")
    func.__covey_joint__ = True  # type: ignore[attr-defined]
    return func


def invoke_joint(func: JointAllocatorFn, names: List[str], items: List[tuple]) -> Dict[int, List[int]]:
    """Calls the joint allocator `func` with one `Offer` per `(leader, task, bidders, oracle)` and
    returns `{task id: [ids]}` with ints."""
    offers = [
        Offer(leader=_uav(names, leader), task=_task(names, task, oracle), bidders=tuple(_uav(names, b) for b in bidders))
        for leader, task, bidders, oracle in items
    ]
    got = func(offers)
    if not isinstance(got, Mapping):
        raise TypeError(f"a joint allocator returns a dict {{task id: [UAV ids]}}, not {type(got).__name__}")
    out: Dict[int, List[int]] = {}
    for k, v in got.items():
        if isinstance(k, bool) or not hasattr(k, "__index__"):
            raise TypeError(f"a joint allocator's keys are task ids (ints), got {k!r}")
        t = int(k.__index__())
        if not 0 <= t < 2**32:
            raise ValueError(f"a joint allocator's keys are task ids (ints from 0 to 2**32 - 1), got {t}")
        out[t] = _ids(v)
    return out
