"""Your own allocation method in Python, compared against covey's merge-and-split.

`greedy_coverage` adds, while the task is not covered, the bidder that covers most of what is
still missing per metre it must fly; covey values the result with v(S), negotiates, flies and
executes it as it does its own methods. Run from the repository root:

    python python/examples/greedy_coverage.py
"""

import math

import covey


def greedy_coverage(leader, task, bidders):
    members = [leader.id, *task.fixed]
    have = {k: leader.resources[k] for k in task.requirement}
    for b in bidders:
        if b.id in task.fixed:
            have = {k: have[k] + b.resources[k] for k in have}
    left = [b for b in bidders if b.id not in members]
    while left and not task.covers(members):
        missing = {k: max(0.0, need - have[k]) for k, need in task.requirement.items()}
        def gain(b):
            return sum(min(b.resources[k], m) for k, m in missing.items()) / (1.0 + b.distance_m)
        best = max(left, key=lambda b: (gain(b), -b.id))
        if gain(best) <= 0.0:
            break
        members.append(best.id)
        have = {k: have[k] + best.resources[k] for k in have}
        left.remove(best)
    return members


def main():
    rows = []
    for seed in (7, 11, 23, 42):
        s = covey.Scenario.paper().with_seed(seed)
        for method in (greedy_coverage, "merge-split"):
            r = covey.run(s, method=method, progress=False).summary
            ef = r["mean_efficiency_factor"]
            rows.append((seed, r["method"], r["completed"], r["failed"], math.nan if ef is None else ef, r["sim_time_s"]))
    print(f"{'seed':>4}  {'method':<16} {'completed':>9} {'failed':>6} {'mean E.F.':>9} {'sim s':>7}")
    for seed, name, done, failed, ef, t in rows:
        print(f"{seed:>4}  {name:<16} {done:>9} {failed:>6} {ef:>9.3f} {t:>7.1f}")


if __name__ == "__main__":
    main()
