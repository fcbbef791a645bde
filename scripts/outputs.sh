#!/usr/bin/env bash
# Writes every deterministic output of a covey binary into one folder, for before/after diffs of
# a change that must not change behaviour:
#
#   scripts/outputs.sh OLD_BIN /tmp/before && scripts/outputs.sh NEW_BIN /tmp/after
#   scripts/outputs.sh --compare /tmp/before /tmp/after
#
# It runs the main job, every shipped scenario as a mission (the swarms for a few seconds), the
# paper's rounds with two method pairs, `scenario --defaults/check`, `solve` and `beamform` on the
# inputs in scripts/outputs/, the paper, collisions (flags and a sweep file) and optimality studies,
# and two offscreen renders; each command's stdout, stderr and exit code are kept beside its
# files. `--compare` diffs two such folders byte for byte, except the files whose names start
# with `timings` (the studies' wall-clock run times) and run.json's `git_commit` and `argv`.
set -u
here=$(cd "$(dirname "$0")" && pwd); repo=$(dirname "$here")
if [ "${1:-}" = "--compare" ]; then
  a=$2; b=$3
  diff -r -q -x 'timings*' -x run.json "$a" "$b"; rc=$?
  # run.json: every key but the binary's commit and its argv (the path of the binary).
  (cd "$a" && find . -name run.json) | while read -r f; do
    python3 - "$a/$f" "$b/$f" <<'PY' || exit 1
import json, sys
def strip(d):
    if isinstance(d, dict):
        return {k: strip(v) for k, v in d.items() if k != "git_commit" and not k.endswith("argv")}
    return [strip(v) for v in d] if isinstance(d, list) else d
def load(p):
    return strip(json.load(open(p)))
if load(sys.argv[1]) != load(sys.argv[2]):
    print("Files %s and %s differ (git_commit and argv aside)" % tuple(sys.argv[1:])); sys.exit(1)
PY
  done || rc=1
  [ $rc = 0 ] && echo "identical (the studies' timings* files, run.json's git_commit and argv aside)"
  exit $rc
fi
bin=$(readlink -f "$1"); out=$(readlink -f -m "$2")
rm -rf "$out"; mkdir -p "$out"; cd "$out" || exit 1
ln -s "$repo/scenarios" scenarios
run() { local name=$1; shift; "$bin" "$@" > "$name.stdout" 2> "$name.stderr"; echo "rc=$?" >> "$name.stdout"; }
run main
run small   run scenarios/small-mixed.toml --out out/small --quiet
run small_t run scenarios/small-mixed.toml --out out/small_t --quiet --threads 2 --method closest
run sw1k    run scenarios/swarm-1k.toml --until 20 --out out/sw1k --quiet
run sw10k   run scenarios/swarm-10k.toml --until 2 --out out/sw10k --quiet
run slots   run paper --approach slots --collisions disable --seed 3 --until 300 --out out/slots --quiet
run rounds  rounds paper --compare closest --out out/rounds
run rounds2 rounds scenarios/small-mixed.toml --method exhaustive --compare closest-prune --seed 5 --out out/rounds2 --quiet
run defaults scenario --defaults
run check   scenario check scenarios/paper.toml
for f in "$here"/outputs/solve_*.json; do run "$(basename "$f" .json)" solve "$f"; done
run bf      beamform "$here/outputs/bf.json"
run bf_socp beamform "$here/outputs/bf_socp.json"
run spaper  study paper --out out/spaper --seeds 3 --rounds 10 --threads 2 --quiet
run scoll   study collisions --out out/scoll --sizes 2,4,6 --replicates 2 --duration 60 --threads 2 --quiet
run sopt    study optimality --out out/sopt --bidders 4,8 --instances 5 --threads 2 --quiet
run spaperf study paper --out out/spaperf --threads 2 --quiet
run scollf  study collisions --out out/scollf --threads 2 --quiet
run sweep   study collisions --out out/sweep --sweep "$here/outputs/sweep.toml" --threads 2 --quiet
run rend    render paper --at 20 --out out/render_mission.png --size 320x180
run rendr   render paper --mode rounds --at 1 --out out/render_rounds.png --size 320x180
run rendt   render paper --trust off --every 10 --until 20 --out-dir out/rendt --size 160x90
run sself   study selfish --out out/sself --fractions 0,0.25 --withholding 0.5,1 --seeds 2 --rounds 10 --threads 2 --quiet
rm scenarios
