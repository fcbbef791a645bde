"""Scenarios: loading, settings by dotted key, TOML round trips and located errors."""

import pytest

import covey


def test_paper_and_file_are_the_same_scenario(root):
    paper = covey.Scenario.paper()
    assert paper == covey.Scenario.load(root / "scenarios" / "paper.toml")
    assert paper.name == "paper" and paper.uavs == 8 and paper.targets == 2
    assert paper.method in covey.methods()


def test_toml_round_trip_keeps_every_setting():
    s = covey.Scenario.paper().with_settings(**{"game.alpha1": 0.5, "mission.avoidance": "orca"})
    back = covey.Scenario.from_toml(s.to_toml())
    assert back == s
    assert "alpha1 = 0.5" in s.to_toml()
    assert back != covey.Scenario.paper()


def test_with_settings_names_the_bad_key():
    s = covey.Scenario.paper()
    with pytest.raises(covey.ScenarioError) as e:
        s.with_settings(**{"game.alpha1": -2.0})
    assert e.value.field == "game.alpha1"
    with pytest.raises(covey.ScenarioError) as e:
        s.with_settings(**{"game.alpha9": 1.0})
    assert "alpha9" in str(e.value)
    with pytest.raises(covey.InputError) as e:
        s.with_settings(**{"game.alpha1": object()})
    assert e.value.field == "game.alpha1"


def test_a_bad_file_is_located(tmp_path):
    text = covey.Scenario.paper().to_toml().replace("alpha1 = ", "alpha1 = -", 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(covey.ScenarioError) as e:
        covey.Scenario.load(bad)
    err = e.value
    assert isinstance(err, ValueError)
    assert err.path == str(bad)
    assert err.field == "game.alpha1"
    line = text.splitlines()[err.line - 1]
    assert line.startswith("alpha1 = -"), line
    assert err.column >= 1
    assert f"{bad}:{err.line}:{err.column}" in str(err)
    assert err.issues and err.issues[0][0] == "game.alpha1"


def test_a_syntax_error_and_a_missing_file_are_scenario_errors(tmp_path):
    with pytest.raises(covey.ScenarioError) as e:
        covey.Scenario.from_toml("[game\nalpha1 = 1", name="inline.toml")
    assert e.value.path == "inline.toml" and e.value.line == 1
    with pytest.raises(covey.ScenarioError) as e:
        covey.Scenario.load(tmp_path / "missing.toml")
    assert "missing.toml" in str(e.value)


def test_seed_changes_only_the_seed():
    s = covey.Scenario.paper().with_seed(99)
    assert s.seed == 99
    assert s == covey.Scenario.paper().with_settings(**{"scenario.seed": 99})


def test_runs_take_a_path_or_paper(root):
    a = covey.run("paper", until=10.0, progress=False)
    b = covey.run(root / "scenarios" / "paper.toml", until=10.0, progress=False)
    assert a.events_jsonl() == b.events_jsonl()
    with pytest.raises(TypeError):
        covey.run(42)


def test_built_in_scenarios_resolve_by_name():
    names = covey.scenarios()
    assert names[0] == "paper" and "demo:trust" in names
    for name in names:
        s = covey.Scenario.resolve(name)
        assert s.description, name
    with pytest.raises(covey.ScenarioError, match="demo:trust"):
        covey.Scenario.resolve("demo:nope")


def test_a_scenario_pickles_with_its_edits():
    import pickle

    s = covey.Scenario.paper()
    assert pickle.loads(pickle.dumps(s)) == s
    edited = s.with_settings(**{"game.alpha1": 0.5}).with_seed(11)
    back = pickle.loads(pickle.dumps(edited))
    assert back == edited and back.seed == 11 and back.name == edited.name


def test_functions_take_a_name_and_rounds_a_seed():
    from covey.env import CoalitionEnv

    env = CoalitionEnv(scenario="paper")
    assert env.scenario == covey.Scenario.paper()
    a = covey.rounds("paper", rounds=3, seed=3)
    b = covey.rounds(covey.Scenario.paper().with_seed(3), rounds=3)
    assert a.text == b.text
    assert covey.rounds("paper", rounds=3).text != a.text
