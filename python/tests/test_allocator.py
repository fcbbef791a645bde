"""Your own allocation method: `closest` written in Python is covey's `closest`, bit for bit;
a failing allocator stops the run with its traceback, the task and the leader."""

import traceback

import pytest

import covey


def closest(leader, task, bidders):
    """covey's `closest`: nearest bidders first (ties by id) until the task is covered."""
    chosen = [leader.id, *task.fixed]
    for b in sorted(bidders, key=lambda b: (b.distance_m, b.id)):
        if task.covers(chosen):
            break
        if b.id not in chosen:
            chosen.append(b.id)
    return chosen


def test_closest_in_python_is_closest(root):
    for s in [covey.Scenario.paper(), covey.Scenario.load(root / "scenarios" / "small-mixed.toml")]:
        mine = covey.run(s, method=closest, until=120.0, progress=False)
        theirs = covey.run(s, method="closest", until=120.0, progress=False)
        assert mine.summary["method"] == "closest"
        assert mine.events_jsonl() == theirs.events_jsonl(), s.name
        assert mine.files["tasks.csv"] == theirs.files["tasks.csv"]


def test_the_allocator_sees_plain_dataclasses():
    seen = []

    def spy(leader, task, bidders):
        seen.append((leader, task, bidders))
        assert task.leader == leader.id
        ids = [b.id for b in bidders]
        v = task.value(ids)
        assert v.snr == pytest.approx(task.snr(ids))
        assert v.feasible <= task.covers(ids)
        assert set(v.terms) == {"credit", "snr", "resources", "deadline", "collision"}
        return ids

    covey.run(covey.Scenario.paper(), method=spy, until=30.0, progress=False)
    leader, task, bidders = seen[0]
    assert isinstance(leader, covey.Uav) and isinstance(task, covey.Task)
    assert set(leader.resources) == set(covey.Scenario.paper().resources)
    assert set(task.requirement) == set(leader.resources)
    assert all(b.distance_m > 0 for b in bidders) and len(leader.position) == 3
    with pytest.raises(RuntimeError, match="during the allocator call"):
        task.snr([])


def test_a_raising_allocator_shows_its_traceback_task_and_leader():
    def fails_on_second(leader, task, bidders):
        if task.id == 2:
            raise ZeroDivisionError("my bug")
        return [b.id for b in bidders]

    with pytest.raises(covey.AllocatorError) as e:
        covey.run(covey.Scenario.paper(), method=fails_on_second, progress=False)
    err = e.value
    assert err.task == 2 and err.leader > 0
    assert f"task 2 (leader {err.leader})" in str(err)
    assert "nothing was kept" in str(err)
    assert isinstance(err.__cause__, ZeroDivisionError)
    shown = "".join(traceback.format_exception(err))
    assert "fails_on_second" in shown and "my bug" in shown


@pytest.mark.parametrize("raised", [KeyboardInterrupt, SystemExit])
def test_ctrl_c_and_exit_in_an_allocator_pass_through_unchanged(raised):
    # Issue 48: a KeyboardInterrupt is not the allocator's failure, and an `except Exception`
    # loop must not swallow it.
    def interrupted(leader, task, bidders):
        raise raised()

    for call in (
        lambda: covey.run(covey.Scenario.paper(), method=interrupted, progress=False),
        lambda: covey.rounds("paper", rounds=2, method=interrupted),
    ):
        with pytest.raises(raised):
            try:
                call()
            except Exception:  # pragma: no cover - what the fix prevents
                pytest.fail("a BaseException became an Exception")


def test_compare_takes_one_method_name_as_well_as_a_list():
    one = covey.rounds("paper", rounds=2, compare="closest")
    listed = covey.rounds("paper", rounds=2, compare=["closest"])
    assert one.files["rounds.csv"] == listed.files["rounds.csv"]
    assert set(one.rounds["method"]) == {covey.Scenario.paper().method, "closest"}


def test_a_negative_id_is_named():
    with pytest.raises(covey.AllocatorError) as e:
        covey.run(covey.Scenario.paper(), method=lambda l, t, b: [-1], progress=False)
    assert isinstance(e.value.__cause__, ValueError)
    assert "got -1" in str(e.value.__cause__)


def test_ids_that_did_not_bid_are_named():
    with pytest.raises(covey.AllocatorError, match=r"UAV\(s\) 99 that did not bid"):
        covey.run(covey.Scenario.paper(), method=lambda l, t, b: [99], progress=False)


def test_a_wrong_return_type_is_an_error():
    with pytest.raises(covey.AllocatorError) as e:
        covey.run(covey.Scenario.paper(), method=lambda l, t, b: "1,2", progress=False)
    assert isinstance(e.value.__cause__, TypeError)


def test_the_leader_is_added_when_absent():
    r = covey.run(covey.Scenario.paper(), method=lambda l, t, b: [], until=30.0, progress=False)
    formations = r.events[lambda d: d["kind"] == "formation"]
    proposals = r.events[lambda d: d["kind"] == "proposal"]
    assert len(formations) == len(proposals) > 0
    assert [m for m in formations["members"]] == [[l] for l in proposals["leader"]]


def test_duplicate_ids_are_an_allocator_error():
    # `[]` means the leader (and the members already fixed) alone; an id twice is a mistake.
    def twice(leader, task, bidders):
        return [bidders[0].id, bidders[0].id] if bidders else []

    with pytest.raises(covey.AllocatorError, match=r"more than once"):
        covey.run(covey.Scenario.paper(), method=twice, progress=False)


def closest_by_distance(leader, task, bidders):
    """`closest` written in Python: nearest bidders first until the task is covered."""
    chosen = []
    for b in sorted(bidders, key=lambda b: (b.distance_m, b.id)):
        if task.covers(chosen):
            break
        chosen.append(b.id)
    return chosen


def test_a_python_allocator_in_rounds_is_compared_under_its_name():
    r = covey.rounds("paper", rounds=30, compare=[closest_by_distance], frames="pandas")
    methods = set(r.rounds["method"])
    assert methods == {covey.Scenario.paper().method, "closest_by_distance"}, methods
    mine = r.rounds[r.rounds["method"] == "closest_by_distance"]
    assert len(mine) >= 30 and mine["formed"].any()
    assert "closest_by_distance" in r.text
    # The same function twice is refused, like a method named twice.
    with pytest.raises(covey.InputError):
        covey.rounds("paper", rounds=2, compare=[closest_by_distance, closest_by_distance])


def test_a_raising_allocator_in_rounds_is_an_allocator_error():
    def broken(leader, task, bidders):
        raise RuntimeError("my bug")

    with pytest.raises(covey.AllocatorError) as e:
        covey.rounds("paper", rounds=2, method=broken)
    assert isinstance(e.value.__cause__, RuntimeError)


def test_the_env_takes_a_python_allocator_for_its_leaders():
    from covey.env import CoalitionEnv

    env = CoalitionEnv(scenario="paper", method=closest_by_distance, rounds=3)
    obs, infos = env.reset(seed=1)
    total = 0
    while env.agents:
        actions = {a: 1 for a in env.agents}  # answer the first proposal offered
        obs, rewards, term, trunc, infos = env.step(actions)
        total += 1
    assert total == 3


def test_the_task_carries_the_time_the_deadline_and_the_other_open_tasks():
    seen = []

    def watch(leader, task, bidders):
        seen.append(task)
        return []

    covey.run(covey.Scenario.paper(), method=watch, until=60.0, progress=False)
    assert seen and all(t.deadline_s > 0 for t in seen)
    assert any(t.time_s > 10.0 for t in seen), [t.time_s for t in seen]
    assert all(o.id != t.id for t in seen for o in t.open_tasks)
    rounds_seen = []
    covey.rounds("paper", rounds=2, method=lambda l, t, b: rounds_seen.append(t) or [])
    assert {t.time_s for t in rounds_seen} == {1.0, 2.0}
    # Both of the paper's tasks are negotiated together in a round: each sees the other.
    assert any(len(t.open_tasks) == 1 for t in rounds_seen)
    assert all(isinstance(o, covey.OpenTask) for t in rounds_seen for o in t.open_tasks)


@covey.joint
def nearest_free(offers):
    """Every task at once: by task id, nearest bidders not yet taken until covered."""
    taken = set()
    out = {}
    for o in sorted(offers, key=lambda o: o.task.id):
        chosen = [o.leader.id]
        for b in sorted(o.bidders, key=lambda b: (b.distance_m, b.id)):
            if o.task.covers(chosen):
                break
            if b.id not in taken:
                chosen.append(b.id)
                taken.add(b.id)
        out[o.task.id] = chosen
    return out


def test_a_joint_allocator_runs_everywhere_a_method_is_taken():
    assert nearest_free.__covey_joint__ is True
    r = covey.run("paper", method=nearest_free, until=200.0, progress=False)
    assert r.summary["method"] == "nearest_free" and r.summary["completed"] >= 1
    rounds = covey.rounds("paper", rounds=10, compare=[nearest_free, "switch"], frames="pandas")
    assert set(rounds.rounds["method"]) == {covey.Scenario.paper().method, "nearest_free", "switch"}
    mine = rounds.rounds[rounds.rounds["method"] == "nearest_free"]
    assert mine["completed"].any()
    t = covey.sweep("paper", seeds=2, rounds=4, methods=[nearest_free, "matching"], frames="dict")
    assert t["method"] == ["nearest_free", "matching"] * 2 and set(t["status"]) == {"ok"}
    from covey.env import CoalitionEnv

    env = CoalitionEnv(rounds=3, method=nearest_free)
    env.reset(seed=1)
    while env.agents:
        env.step({a: env.greedy(a) for a in env.agents})


def test_a_joint_allocator_that_breaks_the_contract_is_an_allocator_error():
    @covey.joint
    def everyone_everywhere(offers):
        return {o.task.id: [b.id for b in o.bidders] for o in offers}

    with pytest.raises(covey.AllocatorError, match="coalitions of tasks"):
        covey.rounds("paper", rounds=3, method=everyone_everywhere)

    @covey.joint
    def wrong_shape(offers):
        return [1, 2]

    with pytest.raises(covey.AllocatorError) as e:
        covey.rounds("paper", rounds=2, method=wrong_shape)
    assert isinstance(e.value.__cause__, TypeError)

    @covey.joint
    def ghost_task(offers):
        return {999: []}

    with pytest.raises(covey.AllocatorError, match="not among the tasks offered"):
        covey.rounds("paper", rounds=2, method=ghost_task)
