"""Rounds, one-problem JSON and rendering from Python, against the command line."""

import json
import os
import subprocess

import numpy as np
import pytest

import covey


def test_rounds_are_the_clis(covey_bin, root, tmp_path):
    s = covey.Scenario.paper()
    r = covey.rounds(s, rounds=5, compare=["closest"])
    out = tmp_path / "rounds"
    subprocess.run(
        [str(covey_bin), "rounds", "paper", "--rounds", "5", "--compare", "closest", "--out", str(out), "--quiet"],
        check=True,
        cwd=root,
        capture_output=True,
    )
    assert r.files["rounds.csv"] == (out / "rounds.csv").read_bytes()
    assert r.files["credits.csv"] == (out / "credits.csv").read_bytes()
    rounds = r.rounds
    assert set(rounds["method"]) == {"merge-split", "closest"}
    assert rounds["round"].dtype == "int64" and rounds["round"].max() == 5
    credits = r.credits
    assert len(credits) == 2 * 6 * s.uavs  # rounds 0..5 per method
    assert "merge-split" in r.text


def test_rounds_refuse_what_is_no_method_and_unknown_names():
    with pytest.raises(TypeError):
        covey.rounds(covey.Scenario.paper(), method=3)
    with pytest.raises(covey.InputError):
        covey.rounds(covey.Scenario.paper(), compare=["nearest"])


def test_solve_and_beamform_answer_as_the_cli(covey_bin, root):
    for verb, fn, name in [("solve", covey.solve, "solve_hand.json"), ("beamform", covey.beamform, "bf.json")]:
        path = root / "scripts" / "outputs" / name
        cli = subprocess.run([str(covey_bin), verb, str(path)], check=True, capture_output=True, cwd=root)
        assert fn(json.loads(path.read_text())) == json.loads(cli.stdout), verb


def test_solve_with_the_bound_is_the_clis(covey_bin, root):
    path = root / "scripts" / "outputs" / "solve_hand.json"
    cli = subprocess.run([str(covey_bin), "solve", str(path), "--bound"], check=True, capture_output=True, cwd=root)
    mine = covey.solve(json.loads(path.read_text()), bound=True)
    assert mine == json.loads(cli.stdout)
    b = mine["bound"]
    covered = sum(1 for c in mine["coalitions"] if c["formed"] and c["covers"])
    assert b["optimal"] and b["incumbent"] == b["dual_bound"] and b["gap"] == 0
    assert b["dual_bound"] >= covered and b["tasks"] == len(mine["coalitions"])
    assert "bound" not in covey.solve(json.loads(path.read_text()))


def test_bad_json_problems_are_located():
    with pytest.raises(covey.InputError) as e:
        covey.beamform({"h_tu": [[1, 0]], "h_ub": [[1, 0], [1, 0]], "relay_noise": [1], "base_noise": 1, "power_max_w": [1]})
    assert e.value.field == "h_ub"
    with pytest.raises(covey.InputError) as e:
        covey.solve({"uavs": 3})
    assert e.value.line == 1 and e.value.column > 0


def test_render_gives_an_rgba_array():
    if os.environ.get("COVEY_SKIP_GPU_TESTS") == "1":
        pytest.skip("COVEY_SKIP_GPU_TESTS=1: GPU tests skipped on request")
    try:
        img = covey.render(covey.Scenario.paper(), at=20.0, size=(320, 180))
    except covey.CoveyError as e:
        pytest.fail(
            f"rendering failed ({e}); a machine without a GPU needs Mesa's lavapipe: "
            "apt-get install -y mesa-vulkan-drivers (or COVEY_SKIP_GPU_TESTS=1)"
        )
    assert img.shape == (180, 320, 4) and img.dtype == np.uint8
    assert (img[..., 3] == 255).all()
    assert len(np.unique(img.reshape(-1, 4), axis=0)) > 20  # a picture, not a blank frame
    again = covey.render(covey.Scenario.paper(), at=20.0, size=(320, 180))
    assert (img == again).all()
    with pytest.raises(covey.InputError):
        covey.render(covey.Scenario.paper(), at=-1.0)
