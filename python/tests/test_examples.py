"""The examples run as a newcomer would run them and print what they say they print."""

import runpy


def test_greedy_coverage_prints_its_comparison_table(root, capsys):
    runpy.run_path(str(root / "python" / "examples" / "greedy_coverage.py"), run_name="__main__")
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split()[:3] == ["seed", "method", "completed"]
    rows = [l.split() for l in lines[1:]]
    assert len(rows) == 8
    assert {r[1] for r in rows} == {"greedy_coverage", "merge-split"}
    for seed, name, done, failed, ef, t in rows:
        assert int(done) >= 0 and int(failed) >= 0 and float(t) > 0


def _example(root, name, argv):
    import sys

    path = root / "python" / "examples" / name
    sys.path.insert(0, str(path.parent))
    old = sys.argv
    try:
        sys.argv = [str(path), *argv]
        runpy.run_path(str(path), run_name="__main__")
    finally:
        sys.argv = old
        sys.path.remove(str(path.parent))


def test_baselines_prints_both_tables_with_every_policy(root, capsys):
    _example(root, "baselines.py", ["--seeds", "2", "--rounds", "3", "--rewards", "team"])
    out = capsys.readouterr().out
    tables = [l for l in out.splitlines() if l.startswith("| `team`")]
    assert len(tables) == 2, out
    for row in tables:
        cells = [c.strip() for c in row.strip("|").split("|")][1:]
        assert len(cells) == 5, row  # none, random, nearest, first, pay
        for c in cells:
            mean, sd = c.split()
            assert 0.0 <= float(mean) <= 3.0 and sd.startswith("(")


def test_train_ppo_trains_saves_and_scores_a_policy(root, tmp_path, capsys):
    import pytest

    pytest.importorskip(
        "stable_baselines3",
        reason="python/examples/train_ppo.py needs stable-baselines3 (pip install stable-baselines3); "
        "CI does not install it",
    )
    out = tmp_path / "ppo.zip"
    _example(root, "train_ppo.py", ["--timesteps", "256", "--minutes", "0", "--eval-seeds", "2",
                                    "--rounds", "3", "--out", str(out)])
    text = capsys.readouterr().out
    assert out.is_file() and "PPO" in text and "nearest" in text, text
