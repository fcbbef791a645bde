"""Shared fixtures: the repository root and the `covey` binary the outputs are compared with."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def covey_bin() -> pathlib.Path:
    """The command-line binary (COVEY_BIN, else target/debug/covey); missing is a failure."""
    path = pathlib.Path(os.environ.get("COVEY_BIN", ROOT / "target" / "debug" / "covey"))
    if not path.is_file():
        pytest.fail(
            f"the covey binary is not at {path}: build it with `cargo build` or set COVEY_BIN "
            "(scripts/test.sh does both)"
        )
    return path


@pytest.fixture(scope="session")
def cli_paper_run(covey_bin, tmp_path_factory) -> pathlib.Path:
    """`covey run scenarios/paper.toml` into a fresh folder."""
    out = tmp_path_factory.mktemp("cli") / "run"
    subprocess.run(
        [str(covey_bin), "run", str(ROOT / "scenarios" / "paper.toml"), "--out", str(out), "--quiet"],
        check=True,
        cwd=ROOT,
        capture_output=True,
    )
    return out
