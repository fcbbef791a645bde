"""Missions from Python: the CLI's bytes, typed DataFrames, determinism, bad arguments."""

import json
import subprocess
import sys

import pandas as pd
import pytest

import covey


def test_events_jsonl_is_the_clis_byte_for_byte(cli_paper_run):
    r = covey.run(covey.Scenario.paper(), progress=False)
    assert r.events_jsonl() == (cli_paper_run / "events.jsonl").read_bytes()
    for name, data in r.files.items():
        assert data == (cli_paper_run / name).read_bytes(), name


def test_tables_have_one_dtype_per_column():
    r = covey.run(covey.Scenario.paper(), progress=False, trajectories=True)
    tasks = r.tasks
    assert isinstance(tasks, pd.DataFrame) and len(tasks) == r.summary["completed"] + r.summary["failed"]
    assert tasks["task"].dtype == "int64"
    assert tasks["executed_s"].dtype == "float64"
    assert tasks["completed"].dtype == "bool"
    assert all(isinstance(m, list) for m in tasks["members"])
    ts = r.timeseries
    assert ts["t_s"].dtype == "float64" and ts["searching"].dtype == "int64"
    assert ts["t_s"].is_monotonic_increasing
    ev = r.events
    assert list(ev.columns[:2]) == ["t", "kind"]
    assert ev["t"].dtype == "float64"
    assert str(ev["task"].dtype) == "Int64"  # missing on some kinds: nullable
    assert ev["kind"].iloc[-1] == "end"
    assert len(ev) == len(r.events_jsonl().splitlines())
    tr = r.trajectories
    assert set(tr["uav"]) == set(range(1, 9))
    assert str(tr["task"].dtype) == "Int64"  # ids load as integers, missing where none
    assert tasks["attempt"].dtype == "int64" and (tasks["attempt"] >= 1).all()
    cr = r.credits
    assert list(cr["uav"]) == list(range(1, 9))
    assert cr["selfish"].dtype == "bool" and cr["selfish"].sum() == len(r.summary["selfish"])
    assert dict(zip(cr["uav"], cr["credit"])) == {c["uav"]: c["credit"] for c in r.summary["final_credits"]}


def test_dict_frames_need_no_dataframe_library():
    r = covey.run(covey.Scenario.paper(), until=20.0, progress=False, frames="dict")
    ts = r.timeseries
    assert isinstance(ts, dict) and ts["t_s"][0] > 0
    with pytest.raises(ValueError):
        covey.run(covey.Scenario.paper(), until=1.0, frames="arrow")


def test_same_scenario_and_seed_give_the_same_bytes():
    s = covey.Scenario.paper()
    a = covey.run(s, until=60.0, seed=11, progress=False)
    b = covey.run(s, until=60.0, seed=11, progress=False)
    c = covey.run(s, until=60.0, seed=12, progress=False)
    assert a.events_jsonl() == b.events_jsonl()
    assert a.events_jsonl() != c.events_jsonl()
    assert a.summary["seed"] == 11 and a.summary["sim_time_s"] == pytest.approx(60.0, abs=0.01)


def test_a_named_method_and_threads():
    s = covey.Scenario.paper()
    one = covey.run(s, until=60.0, method="closest", progress=False)
    assert one.summary["method"] == "closest"
    three = covey.run(s, until=60.0, method="closest", threads=3, progress=False)
    assert one.events_jsonl() == three.events_jsonl()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"until": -1.0}, "until"),
        ({"until": float("nan")}, "until"),
        ({"threads": 0}, "threads"),
        ({"method": "nearest"}, "method"),
    ],
)
def test_bad_arguments_name_the_argument(kwargs, field):
    with pytest.raises(covey.InputError) as e:
        covey.run(covey.Scenario.paper(), progress=False, **kwargs)
    assert e.value.field == field
    assert isinstance(e.value, ValueError)


def test_summary_is_summary_json():
    r = covey.run(covey.Scenario.paper(), until=30.0, progress=False)
    assert r.summary == json.loads(r.files["summary.json"])
    assert "completed=" in repr(r)


def test_progress_bar_runs_with_tqdm(capsys):
    # progress=True without tqdm raises ImportError (tqdm is in the test requirements).
    r = covey.run(covey.Scenario.paper(), until=5.0, progress=True)
    assert r.summary["sim_time_s"] == pytest.approx(5.0, abs=0.01)
    assert "sim-s" in capsys.readouterr().err


def test_polars_frames_have_the_same_columns_typed():
    import polars as pl

    r = covey.run(covey.Scenario.paper(), until=120.0, progress=False, frames="polars")
    tasks = r.tasks
    assert isinstance(tasks, pl.DataFrame)
    assert tasks.schema["task"] == pl.Int64 and tasks.schema["completed"] == pl.Boolean
    assert tasks.schema["members"] == pl.List(pl.Int64)
    assert tasks.schema["mean_impact_speed_mps"] == pl.Float64  # empty: no impacts
    ev = r.events
    assert ev.schema["t"] == pl.Float64 and ev.schema["task"] == pl.Int64
    assert ev.schema["position"] == pl.List(pl.Float64)
    pandas_tasks = covey.run(covey.Scenario.paper(), until=120.0, progress=False).tasks
    assert tasks.columns == list(pandas_tasks.columns)
    assert tasks["executed_s"].to_list() == pandas_tasks["executed_s"].tolist()


def test_events_of_one_kind_have_one_type_per_column():
    r = covey.run(covey.Scenario.paper(), progress=False)
    ex = r.events_of("execution")
    assert len(ex) == r.summary["completed"] + r.summary["failed"]
    assert ex["completed"].dtype == "bool"
    assert all(isinstance(m, list) for m in ex["members"])
    end = r.events_of("end")
    assert len(end) == 1 and end["completed"].dtype == "int64"


def test_every_target_has_an_outcome_and_the_undone_a_reason():
    r = covey.run(covey.Scenario.paper(), until=60.0, progress=False)
    t = r.targets
    assert list(t.columns) == ["id", "outcome", "reason"]
    assert len(t) == r.summary["target_count"] == len(r.summary["targets"])
    assert list(t["id"]) == [x["id"] for x in r.summary["targets"]]
    assert set(t["outcome"]) <= {"completed", "never_detected", "infeasible", "abandoned", "in_progress"}
    for outcome, reason in zip(t["outcome"], t["reason"]):
        assert (outcome == "completed") == (reason is None or reason != reason), (outcome, reason)


def test_an_unknown_event_kind_is_a_key_error_naming_the_kinds():
    r = covey.run(covey.Scenario.paper(), until=20.0, progress=False)
    with pytest.raises(KeyError, match="credit_update"):
        r.events_of("credit")
    assert "credit_update" in covey._native.event_kinds()


def test_polars_events_are_typed_one_column_per_meaning(tmp_path):
    import polars as pl
    e = covey.run(covey.Scenario.paper(), progress=False, frames="polars").events
    objects = [c for c, t in zip(e.columns, e.dtypes) if t == pl.Object]
    assert objects == [], objects
    assert e.schema["members"] == pl.List(pl.Int64)
    assert e.schema["completed"] == pl.Boolean and e.schema["completed_end"] == pl.Int64
    changes = e.schema["members_credit_update"]
    assert isinstance(changes, pl.List) and isinstance(changes.inner, pl.Struct)
    assert e.select("members").explode("members").drop_nulls().height > 0
    e.write_parquet(tmp_path / "events.parquet")
    # pandas has the same columns, one type each.
    p = covey.run(covey.Scenario.paper(), progress=False, frames="pandas").events
    assert list(p.columns) == e.columns
    assert str(p["completed"].dtype) == "boolean" and str(p["completed_end"].dtype) == "Int64"


def test_any_table_by_its_file_name():
    """Issue 45: the run's tables are read by name, so a table added to covey needs no Python;
    a name the run did not write is a KeyError naming those it did, a JSON file is no table."""
    r = covey.run(covey.Scenario.paper(), until=60, progress=False)
    assert set(r.files) == {
        "events.jsonl", "timeseries.csv", "tasks.csv", "targets.csv", "members.csv", "summary.json"
    }
    assert len(r.table("targets.csv")) == len(r.targets)
    assert len(r.table("events.jsonl")) == len(r.events)
    with pytest.raises(KeyError, match="trajectories.csv"):
        r.table("trajectories.csv")
    with pytest.raises(ValueError, match="not a table"):
        r.table("summary.json")
    rounds = covey.rounds(covey.Scenario.paper(), rounds=2)
    assert set(rounds.files) == {"rounds.csv", "members.csv", "credits.csv"}
    assert len(rounds.table("credits.csv")) == len(rounds.credits)


RADIO = """
[scenario]
name = "my-radio"
seed = 4
[field]
radius_m = 300.0
[[resource]]
name = "battery"
[[resource]]
name = "lidar"
consumable = false
[[uav]]
count = 8
resources = [[0.4, 1.0], 1.0]
[[target]]
id = 1
position = [100.0, 50.0, 0.0]
requirement = [1.8, 1.0]
[network]
model = "radio"
"""


def test_messages_are_the_radio_frames():
    r = covey.run(covey.Scenario.from_toml(RADIO, "my-radio"), frames="dict")
    m = r.messages
    kinds = set(m["kind"])
    assert {"proposal", "bid", "request", "answer", "commit", "standings"} <= kinds
    assert r.summary["network"]["frames"] == len(m["kind"])
    assert all(b > 64 for b in m["bytes"])
    ideal = covey.run(covey.Scenario.from_toml(RADIO.replace('model = "radio"', 'model = "ideal"'), "my-ideal"), frames="dict")
    assert "network" not in ideal.summary
    with pytest.raises(ValueError, match="radio"):
        ideal.messages


def test_provenance_is_the_run_json_covey_run_writes(covey_bin, root, tmp_path):
    r = covey.run("paper", until=15, seed=4, method="closest", trajectories=True, progress=False)
    out = tmp_path / "run"
    subprocess.run(
        [str(covey_bin), "run", "paper", "--until", "15", "--seed", "4", "--method", "closest",
         "--trajectories", "on", "--out", str(out), "--quiet"],
        check=True, cwd=root, capture_output=True,
    )
    cli = json.loads((out / "run.json").read_text())
    mine = dict(r.provenance)
    assert mine.pop("argv")[:1] == [sys.orig_argv[0]]
    cli.pop("argv")
    # `git_commit` is the commit each was compiled at (build.rs reruns only when a source
    # changes, issue 29): the same in a fresh clone, not always in a working tree where the
    # binary and the wheel were built at different commits of the same code.
    commits = [d.pop("git_commit", None) for d in (mine, cli)]
    assert (commits[0] is None) == (commits[1] is None), commits
    assert all(c is None or len(c) == 40 for c in commits), commits
    assert mine == cli
    assert r.provenance["method"] == "closest" and r.provenance["seed"] == 4
    assert r.provenance["invocation"] == {"command": "run", "until_s": 15.0, "trajectories": True}
    # Your own allocator is no method covey can name or replay.
    own = covey.run("paper", until=5, method=lambda leader, task, bidders: [], progress=False)
    assert own.provenance["method"] is None
    # Written out, covey rerun repeats the run byte for byte.
    (tmp_path / "mine.json").write_text(json.dumps(r.provenance))
    again = tmp_path / "again"
    subprocess.run([str(covey_bin), "rerun", str(tmp_path / "mine.json"), "--out", str(again), "--quiet"],
                   check=True, cwd=root, capture_output=True)
    for name, data in r.files.items():
        assert data == (again / name).read_bytes(), name
