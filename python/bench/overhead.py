"""How much a mission costs through Python against the command line: the same scenario flown
by `covey run` (a subprocess, writing its folder) and by `covey.run` (in memory), alternated,
wall time each. Build both in release first:

    cargo build --release
    pip install ./python                       # maturin builds the wheel in release
    python python/bench/overhead.py --bin target/release/covey --scenario scenarios/swarm-1k.toml --until 120 --reps 3
"""

import argparse
import statistics
import subprocess
import tempfile
import time

import covey


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="target/release/covey", help="the covey binary (release)")
    ap.add_argument("--scenario", default="scenarios/swarm-1k.toml")
    ap.add_argument("--until", type=float, default=120.0, help="simulated seconds")
    ap.add_argument("--reps", type=int, default=3)
    a = ap.parse_args()

    s = covey.Scenario.load(a.scenario)
    cli, py, py_frames = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(a.reps):
            t0 = time.perf_counter()
            subprocess.run(
                [a.bin, "run", a.scenario, "--until", str(a.until), "--quiet", "--out", f"{tmp}/run{rep}"],
                check=True,
                stdout=subprocess.DEVNULL,
            )
            cli.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            r = covey.run(s, until=a.until, progress=False)
            py.append(time.perf_counter() - t0)
            _ = (r.events, r.tasks, r.timeseries)
            py_frames.append(time.perf_counter() - t0)
            same = r.events_jsonl() == open(f"{tmp}/run{rep}/events.jsonl", "rb").read()
            print(
                f"rep {rep + 1}: cli {cli[-1]:.2f} s, python {py[-1]:.2f} s "
                f"(+ DataFrames {py_frames[-1]:.2f} s), events.jsonl identical: {same}",
                flush=True,
            )
    c, p, f = statistics.median(cli), statistics.median(py), statistics.median(py_frames)
    print(f"scenario `{s.name}` ({s.uavs} UAVs), {a.until:.0f} s simulated, {a.reps} reps, medians:")
    print(f"  covey run (CLI, writes its folder): {c:.2f} s")
    print(f"  covey.run (Python, in memory):      {p:.2f} s  ({100 * (p / c - 1):+.1f} %)")
    print(f"  covey.run + events/tasks/timeseries DataFrames: {f:.2f} s  ({100 * (f / c - 1):+.1f} %)")


if __name__ == "__main__":
    main()
