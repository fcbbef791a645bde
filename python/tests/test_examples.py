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
