"""The calls the docs show, written with their types: `scripts/test-python.sh` checks this file
with `mypy --strict` against the installed package's stubs (issue 48), and runs it.

    python python/examples/typed_calls.py
"""

from typing import Dict, List

import covey
from covey.env import SingleAgentEnv


def nearest_first(leader: covey.Uav, task: covey.Task, bidders: List[covey.Uav]) -> List[int]:
    """A per-leader allocator: every bidder, nearest first."""
    return [b.id for b in sorted(bidders, key=lambda b: b.distance_m)]


@covey.joint
def everyone(offers: List[covey.Offer]) -> Dict[int, List[int]]:
    """A joint allocator, annotated as docs/python.md writes it."""
    taken: set[int] = set()
    out: Dict[int, List[int]] = {}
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
    env = SingleAgentEnv(rounds=2)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(0)
    total: float = reward
    print(version, one, joint, both, total, terminated or truncated)


if __name__ == "__main__":
    main()
