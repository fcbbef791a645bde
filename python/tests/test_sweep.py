"""`covey.sweep`: `covey study sweep` from Python with methods as an axis, your allocator among
them; the same runs measured the same way as the CLI's raw.csv."""

import csv
import subprocess

import pytest

import covey
from test_allocator import closest_by_distance


def test_a_sweep_is_the_clis_and_takes_your_allocator(covey_bin, root, tmp_path):
    t = covey.sweep(
        "paper",
        vary={"game.alpha1": [0.5, 2]},
        seeds=2,
        methods=["merge-split", closest_by_distance],
        rounds=4,
        frames="pandas",
    )
    assert len(t) == 2 * 2 * 2
    assert list(t.columns[:7]) == ["point", "game.alpha1", "replicate", "scenario_seed", "method", "status", "reason"]
    assert set(t["method"]) == {"merge-split", "closest_by_distance"}
    assert (t["status"] == "ok").all() and t["reason"].isna().all()
    assert t["completion_rate"].between(0, 1).all()
    assert t["game.alpha1"].dtype == "float64" and t["executed"].dtype == "int64"
    # Counts are integers, as raw.csv writes them; rates and means floats.
    for count in ["tasks", "coalitions_formed", "tasks_completed"]:
        assert t[count].dtype == "int64", count
    assert t["mean_coalition_size"].dtype == "float64"
    # Paired: a replicate plays the same scenario seed at every point and for every method.
    assert t.groupby("replicate")["scenario_seed"].nunique().eq(1).all()
    out = tmp_path / "sweep"
    subprocess.run(
        [str(covey_bin), "study", "sweep", "paper", "--set", "game.alpha1=0.5,2", "--seeds", "2",
         "--mode", "rounds", "--rounds", "4", "--out", str(out), "--quiet", "--threads", "1"],
        check=True, cwd=root, capture_output=True,
    )
    with open(out / "raw.csv", newline="") as f:
        cli = list(csv.DictReader(f))
    mine = t[t["method"] == "merge-split"].reset_index(drop=True)
    assert len(cli) == len(mine) == 4
    for row, (_, py) in zip(cli, mine.iterrows()):
        assert int(row["scenario_seed"]) == py["scenario_seed"]
        for m in ["tasks", "tasks_completed", "completion_rate", "mean_coalition_size"]:
            assert float(row[m]) == pytest.approx(py[m], abs=1e-9), (m, row, py)


def test_points_that_do_not_validate_are_failed_rows_and_a_raising_allocator_stops():
    t = covey.sweep("paper", vary={"game.alpha4": [1.0, -3.0]}, seeds=1, rounds=2, frames="dict")
    assert t["status"] == ["ok", "failed"]
    assert "alpha4" in t["reason"][1] and t["tasks"][1] is None

    def broken(leader, task, bidders):
        raise RuntimeError("my bug")

    with pytest.raises(covey.AllocatorError) as e:
        covey.sweep("paper", seeds=1, rounds=2, methods=[broken], threads=1)
    assert isinstance(e.value.__cause__, RuntimeError)

    def twice(leader, task, bidders):
        return [b.id for b in bidders] * 2

    with pytest.raises(covey.AllocatorError, match="more than once"):
        covey.sweep("paper", seeds=1, rounds=2, methods=[twice], threads=1)
    with pytest.raises(ValueError):
        covey.sweep("paper", mode="orbit")
    with pytest.raises(ValueError):
        covey.sweep("paper", methods=["closest", "closest"])


def test_a_mission_sweep_measures_the_physics_run():
    t = covey.sweep("paper", vary={"mission.duration_s": [30, 60]}, seeds=1, mode="mission", frames="dict")
    assert t["status"] == ["ok", "ok"]
    assert t["sim_time_s"][0] <= 30.0 + 1e-9 and t["sim_time_s"][1] <= 60.0 + 1e-9
    assert t["mission.duration_s"] == [30, 60]
    for count in ["tasks_completed", "collisions", "near_misses", "uavs_disabled"]:
        assert all(type(v) is int for v in t[count]), count


THREADED = '''
import gc, covey
kept = []
def keeper(leader, task, bidders):
    kept.append(task)
    return [b.id for b in bidders]
t = covey.sweep("paper", seeds=4, rounds=3, methods=[keeper], threads=4, frames="dict")
assert set(t["status"]) == {"ok"}, t
asked = 0
for task in kept:
    try:
        task.snr([])
    except RuntimeError as e:
        assert "during the allocator call" in str(e), e
        asked += 1
print("asked", asked, "of", len(kept))
del kept[:], task
gc.collect()
def broken(leader, task, bidders):
    kept.append(task)
    raise ValueError("mine")
try:
    covey.sweep("paper", seeds=8, rounds=3, methods=[broken], threads=4)
except covey.AllocatorError as e:
    print("raised", type(e.__cause__).__name__)
kept.clear()
gc.collect()
'''


def test_tasks_kept_from_a_threaded_sweep_answer_with_an_exception_and_print_nothing(tmp_path):
    # Issue 48: a Task an allocator kept, touched or dropped on another thread than the one
    # that made it, raises RuntimeError (no PanicException, no "unsendable" tracebacks).
    import sys

    script = tmp_path / "threaded.py"
    script.write_text(THREADED)
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stderr == "", p.stderr
    lines = p.stdout.split("\n")
    asked = lines[0].split()
    assert asked[0] == "asked" and int(asked[1]) == int(asked[3]) > 0, p.stdout
    assert lines[1] == "raised ValueError", p.stdout
