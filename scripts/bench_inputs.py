"""Writes the hostile-size inputs that docs/performance.md times (issue 44), so anyone can
re-measure them:

    python3 scripts/bench_inputs.py city N OUT.toml     a city of N fixed UAVs (scenario check)
    python3 scripts/bench_inputs.py solve U T OUT.json  U UAVs, T tasks each led by its own UAV
                                                        (solve --bound); U = 2T needs two
                                                        followers per task: the hard case

Standard library only; the same arguments write the same bytes.
"""
import json
import math
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def city(n, out):
    # swarm-1k-city.toml with its city on the largest grid the limits allow (995 000 lots) and
    # n fixed UAVs on a sunflower spiral over 2 900 m at 50 m (below the roofs' reach plus the
    # clear distance, so the city keeps every one clear).
    src = (ROOT / "scenarios" / "swarm-1k-city.toml").read_text()
    head = src.split("[[uav]]")[0]
    tail = "[target_generator]" + src.split("[target_generator]")[1]
    grid = ("[city]\nblock_m = 3.0\nstreet_m = 3.0\nheight_m = [10.0, 60.0]\n"
            "blocks = 20000\nradius_m = 2990.0\n")
    pre, rest = head.split("[city]")
    head = pre + grid + "\n[[resource]]" + rest.split("[[resource]]", 1)[1]
    parts = [head.replace('name = "swarm-1k-city"', 'name = "city-fixed-%d"' % n)]
    golden = math.pi * (3 - math.sqrt(5))
    for k in range(n):
        r, a = 2900 * math.sqrt((k + 0.5) / n), k * golden
        parts.append(
            "[[uav]]\ncount = 1\nposition = [%.3f, %.3f, 50.0]\nspeed_mps = [8.0, 14.0]\n"
            "resources = { fuel = [0.2, 1.0], payload = [0.2, 1.0], camera = 1.0 }\n"
            "power_max_w = [1.0, 10.0]\nsensing_radius_m = 150.0\n\n" % (r * math.cos(a), r * math.sin(a)))
    parts.append(tail)
    Path(out).write_text("".join(parts))


def solve(uavs, tasks, out):
    # Three resource types, UAVs holding U(1, 10) of each, tasks needing U(6, 14): each needs
    # about two followers beside its leader.
    r = random.Random(7)
    us = [{"id": i + 1, "position": [r.uniform(-900, 900), r.uniform(-900, 900), 100.0],
           "resources": [r.uniform(1, 10) for _ in range(3)]} for i in range(uavs)]
    ts = [{"id": k + 1, "leader": k + 1,
           "position": [r.uniform(-900, 900), r.uniform(-900, 900), 0.0],
           "requirement": [r.uniform(6, 14) for _ in range(3)]} for k in range(tasks)]
    Path(out).write_text(json.dumps({"resources": [{"name": "a"}, {"name": "b"}, {"name": "c"}],
                                     "field": {"radius_m": 1000.0}, "uavs": us, "tasks": ts}))


if __name__ == "__main__":
    kind, args = sys.argv[1], sys.argv[2:]
    if kind == "city" and len(args) == 2:
        city(int(args[0]), args[1])
    elif kind == "solve" and len(args) == 3:
        solve(int(args[0]), int(args[1]), args[2])
    else:
        sys.exit(__doc__)
