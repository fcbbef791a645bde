"""The calls the docs show, written with their types: `scripts/test-python.sh` checks this file
with `mypy --strict` against the installed package's stubs (issue 48), and runs it.

    python python/examples/typed_calls.py
"""

import copy
import pickle
from typing import Any, Dict

import covey
from covey.env import CoalitionEnv, SingleAgentEnv


def nearest_first(leader: covey.Uav, task: covey.Task, bidders: list[covey.Uav]) -> list[int]:
    """A per-leader allocator: every bidder, nearest first."""
    return [b.id for b in sorted(bidders, key=lambda b: b.distance_m)]


@covey.joint
def everyone(offers: list[covey.Offer]) -> dict[int, list[int]]:
    """A joint allocator, annotated as docs/python.md writes it."""
    taken: set[int] = set()
    out: dict[int, list[int]] = {}
    for o in offers:
        out[o.task.id] = [b.id for b in o.bidders if b.id not in taken]
        taken.update(out[o.task.id])
    return out


def main() -> None:
    version: str = covey.__version__
    scenario = covey.Scenario.paper()
    one: covey.MissionResult = covey.run(scenario, until=5.0, method=nearest_first, progress=False)
    joint: covey.RoundsResult = covey.rounds(scenario, rounds=2, method=everyone)
    both: covey.RoundsResult = covey.rounds(scenario, rounds=2, compare="closest")
    many = covey.rounds(scenario, rounds=2, compare=["closest", nearest_first])
    provenance: Dict[str, Any] = one.provenance
    table = covey.sweep(
        scenario,
        vary={"game.alpha1": [0.5, 2.0]},
        seeds=1,
        rounds=2,
        methods=["merge-split", nearest_first, everyone],
        frames="dict",
    )
    env = SingleAgentEnv(rounds=2)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(0)
    twin: SingleAgentEnv = pickle.loads(pickle.dumps(env))
    total: float = reward + twin.step(0)[1]
    multi = copy.deepcopy(CoalitionEnv(rounds=2))
    observations, infos = multi.reset(seed=2)
    print(version, one, joint, both, many.text[:0], provenance["seed"], len(table["method"]))
    print(total, terminated or truncated, len(observations), len(infos))


if __name__ == "__main__":
    main()
