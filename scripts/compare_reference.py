"""Runs the 2024 methods' reference code (houhuawei23/swarm-uav-task-assignment, `solvers/`) on
covey's instances and prints one table against covey's ports (docs/formation.md, "The ports
against the reference code"). Called by scripts/compare-reference.sh, which writes the instances
and covey's results first (examples/compare_reference.rs).

usage: python3 compare_reference.py REFERENCE_CHECKOUT INSTANCE_DIR

Each instance-NN.json is a test case in the reference's format; covey.csv holds covey's covered
counts. Every reference run is seeded (random.seed(1000 + NN)); its completion is given over the
instance's tasks and, as the reference's own `evaluate_assignment` counts it, with its dummy
task 0 (always "completed") included.
"""

import csv
import json
import os
import random
import time
import sys
import types
from pathlib import Path


def load_reference(ref: Path):
    """The reference's framework and the three solvers compared, without running
    `solvers/__init__.py` (it imports every solver, and with them pulp and pyomo)."""
    sys.path.insert(0, str(ref))
    pkg = types.ModuleType("solvers")
    pkg.__path__ = [str(ref / "solvers")]
    sys.modules["solvers"] = pkg
    import importlib

    mods = {
        name: importlib.import_module(f"solvers.{name}")
        for name in ("csci2024", "iros2024", "centralized_solver")
    }
    from framework.base import HyperParams
    from framework.uav import UAVManager
    from framework.task import TaskManager
    from framework.coalition_manager import CoalitionManager
    from framework import utils

    return mods, HyperParams, UAVManager, TaskManager, CoalitionManager, utils


def set_surplus_penalty(csci, p):
    """Re-defines `csci2024.calculate_resource_contribution` with `P = p` (its source, one
    constant changed), so that every caller in the module uses it."""
    import inspect

    if not hasattr(csci, "_covey_original_contribution"):
        csci._covey_original_contribution = inspect.getsource(csci.calculate_resource_contribution)
    src = csci._covey_original_contribution
    assert "P = 0.5" in src, "the reference's calculate_resource_contribution changed"
    exec(src.replace("P = 0.5", f"P = {p!r}"), csci.__dict__)


def main():
    ref, inst_dir = Path(sys.argv[1]), Path(sys.argv[2])
    mods, HyperParams, UAVManager, TaskManager, CoalitionManager, utils = load_reference(ref)
    import numpy as np

    def run(case, variant, seed):
        """(covered tasks, completion as the reference counts it) of one reference run."""
        random.seed(seed)
        np.random.seed(seed % 2**32)
        n = case["resources_num"]
        uavs = UAVManager.from_dict(case["uavs"])
        tasks = TaskManager.from_dict(case["tasks"], n)
        hp = HyperParams(resources_num=n, map_shape=utils.calculate_map_shape_on_mana(uavs, tasks))
        if variant == "csci, max_iter 1000":
            hp.max_iter = 1000
        cm = CoalitionManager(uavs.get_ids(), tasks.get_ids())
        if variant == "csci, covey's leaders":
            for t, u in case["covey_leaders"].items():
                cm.assign(int(u), int(t))
        # P: the Sci. China utility's penalty on a UAV's surplus, `val = K·I − P·O` (0.5 in the
        # reference); P = 0 asks whether that penalty is what leaves tasks short.
        set_surplus_penalty(mods["csci2024"], 0.0 if "P = 0" in variant else 0.5)
        cls = {
            "iros": mods["iros2024"].IROS2024_CoalitionFormationGame,
            "centralized": mods["centralized_solver"].CentralizedSolver,
        }.get(variant, mods["csci2024"].ChinaScience2024_CoalitionFormationGame)
        solver = cls(uavs, tasks, cm, hp)
        if "no eviction" in variant:
            solver.check_stability = lambda: True  # its layered matching alone
        solver.run_allocate()
        covered = 0
        for t in case["tasks"]:
            got = utils.calculate_obtained_resources(cm.get_coalition(t["id"]), uavs, n)
            covered += bool(np.all(got >= np.array(t["required_resources"])))
        ev = utils.evaluate_assignment(uavs, tasks, cm.task2coalition, n)
        return covered, ev.completion_rate

    covey = {}
    with open(inst_dir / "covey.csv") as f:
        for row in csv.DictReader(f):
            covey[(int(row["instance"]), row["method"])] = int(row["covered"])
    cases = sorted(inst_dir.glob("instance-*.json"))
    variants = {
        "csci": "matching",
        "csci, no eviction": "layered-matching",
        "csci, P = 0": "matching",
        "csci, no eviction, P = 0": "layered-matching",
        "csci, covey's leaders": "matching",
        "iros": "switch",
        "centralized": "switch",
    }
    if os.environ.get("COVEY_REFERENCE_LONG") == "1":
        # The reference's iteration cap lifted: about 10 minutes an instance on 2 cores.
        variants["csci, max_iter 1000"] = "matching"
    rows = []
    total_tasks = 0
    results = {v: [] for v in variants}
    for path in cases:
        r = int(path.stem.split("-")[1])
        case = json.loads(path.read_text())
        total_tasks += len(case["tasks"])
        line = []
        for v in variants:
            t0 = time.time()
            results[v].append((r, len(case["tasks"]), *run(case, v, 1000 + r)))
            line.append(f"{v} {results[v][-1][2]} ({time.time() - t0:.1f} s)")
        print(f"  instance {r}: " + "; ".join(line), file=sys.stderr, flush=True)
    print(f"{len(cases)} instances, {total_tasks} tasks; reference code: {ref}")
    print()
    print(f"| method | completion | as the reference counts it (dummy task 0 included) | covey's port | port wins–losses |")
    print("|---|---:|---:|---|---:|")
    for m in ("switch", "matching", "layered-matching", "merge-split-plus"):
        got = sum(covey.get((r, m), 0) for r, *_ in results["csci"])
        print(f"| covey `{m}` | {got / total_tasks:.4f} | | | |")
    for v, port in variants.items():
        rs = results[v]
        covered = sum(c for _, _, c, _ in rs)
        as_ref = sum(x for *_, x in rs) / len(rs)
        wins = sum(covey[(r, port)] > c for r, _, c, _ in rs)
        losses = sum(covey[(r, port)] < c for r, _, c, _ in rs)
        print(f"| reference `{v}` | {covered / total_tasks:.4f} | {as_ref:.4f} | `{port}` | {wins}–{losses} |")


if __name__ == "__main__":
    main()
