"""The exact coverage bound (`covey.solve(..., bound=True)`, HiGHS inside covey) against an
independent MILP: the same coverage problem written here from the problem's JSON alone and solved
by scipy's `milp`, on 20 instances of 50 UAVs x 20 tasks that need coalitions (every UAV holds
1-10 of each of three types, every task needs 6-14 of each, as in `covey study baselines`), and
on three where tasks need 8-18 of each so that the fleet cannot cover them all (optima 18, 18,
17 of 20: the LP relaxation is not the answer). covey must prove every optimum and agree with
scipy's on each."""

import numpy as np
import pytest
from scipy.optimize import Bounds, LinearConstraint, milp

import covey


def instance(seed, uavs=50, tasks=20, need=(6, 14)):
    """A 50 x 20 problem: leaders are each task's nearest UAV not already leading."""
    rng = np.random.default_rng(seed)
    fleet = []
    for i in range(1, uavs + 1):
        x, y = rng.uniform(-500, 500, 2)
        fleet.append({
            "id": i,
            "position": [float(x), float(y), float(rng.uniform(50, 150))],
            "resources": [float(r) for r in rng.uniform(1, 10, 3)],
            "credit": 1.0,
        })
    leading, out = set(), []
    for k in range(1, tasks + 1):
        p = np.array([*rng.uniform(-400, 400, 2), 0.0])
        free = [u for u in fleet if u["id"] not in leading]
        leader = min(free, key=lambda u: (float(np.linalg.norm(np.array(u["position"]) - p)), u["id"]))
        leading.add(leader["id"])
        out.append({
            "id": k,
            "leader": leader["id"],
            "position": [float(v) for v in p],
            "requirement": [float(r) for r in rng.uniform(*need, 3)],
        })
    return {
        "resources": [{"name": f"r{j}", "consumable": True} for j in (1, 2, 3)],
        "uavs": fleet,
        "tasks": out,
        "seed": seed,
    }


def scipy_optimum(problem):
    """max Σ y_k: each task's leader plus its chosen followers cover every required amount,
    each follower in at most one coalition (followers: every UAV that leads no task and holds
    a required type)."""
    uavs = {u["id"]: u for u in problem["uavs"]}
    leaders = {t["leader"] for t in problem["tasks"]}
    columns, rows, lo, hi = [], [], [], []
    index = {}

    def column(key):
        index[key] = len(columns)
        columns.append(key)
        return index[key]

    for t in problem["tasks"]:
        column(("y", t["id"]))
        for i, u in uavs.items():
            if i not in leaders and any(u["resources"][j] > 0 for j, need in enumerate(t["requirement"]) if need > 0):
                column(("x", i, t["id"]))
    n = len(columns)
    for t in problem["tasks"]:
        lead = uavs[t["leader"]]["resources"]
        for j, need in enumerate(t["requirement"]):
            if need <= 0:
                continue
            row = np.zeros(n)
            for key, c in index.items():
                if key[0] == "x" and key[2] == t["id"]:
                    row[c] = uavs[key[1]]["resources"][j]
            row[index[("y", t["id"])]] = -need
            rows.append(row), lo.append(-lead[j]), hi.append(np.inf)
    for i in uavs:
        cs = [c for key, c in index.items() if key[0] == "x" and key[1] == i]
        if len(cs) > 1:
            row = np.zeros(n)
            row[cs] = 1
            rows.append(row), lo.append(-np.inf), hi.append(1)
    cost = np.array([-1.0 if key[0] == "y" else 0.0 for key in columns])
    res = milp(cost, constraints=LinearConstraint(np.array(rows), lo, hi),
               integrality=np.ones(n), bounds=Bounds(0, 1))
    assert res.status == 0, res.message
    return round(-res.fun)


@pytest.mark.parametrize("seed,need", [(s, (6, 14)) for s in range(20)] + [(s, (8, 18)) for s in range(3)])
def test_the_bound_is_proven_and_equals_scipys_milp(seed, need):
    problem = instance(seed, need=need)
    b = covey.solve(problem, bound=True)["bound"]
    assert b["optimal"], b
    assert b["incumbent"] == b["dual_bound"] and b["gap"] == 0, b
    assert b["incumbent"] == scipy_optimum(problem), (seed, b)
