#!/usr/bin/env bash
# Runs examples/slurm/ on a real one-node Slurm cluster (scripts/slurm-cluster.sh: slurm.conf,
# state, spool, logs and munge under a temporary folder, SLURM_CONF pointing there, nothing in
# /etc changed) and checks that the merged studies are byte for byte the unsharded ones:
#
#  1. a collisions study as a 2-slice array with its afterok merge (submit.sh);
#  2. a `study sweep` (rounds mode) the same way;
#  3. requeue and failure: one slice of a longer collisions study is cancelled mid-run; a merge
#     submitted then fails naming the missing shard; the cancelled slice is requeued, resumes
#     from the run files it had written, and the merge then equals the unsharded run.
#
# The daemons (munged, slurmctld, slurmd) are stopped by their pid files when the script ends,
# whatever happens, and checked gone. Called by scripts/test.sh after cargo test;
# COVEY_SKIP_SLURM_TESTS=1 skips it there, explicitly. Needs root and Debian's slurm-wlm and
# munge, which scripts/system-deps.sh (group slurm) installs when missing; otherwise it stops
# saying what to run.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

say() { echo "test-slurm: $*" >&2; }
fail() { say "FAILED: $*"; exit 1; }

if [ "$(id -u)" != 0 ]; then
  say "the Slurm test starts munged, slurmctld and slurmd, which needs root:"
  say "  sudo apt-get install -y slurm-wlm munge && sudo bash scripts/test-slurm.sh"
  say "  (or run scripts/test.sh with COVEY_SKIP_SLURM_TESTS=1 to skip it explicitly)"
  exit 1
fi
bash scripts/system-deps.sh slurm || fail "slurm-wlm and munge are missing (scripts/system-deps.sh slurm says how to install them)"

bin="$root/target/debug/covey"
[ -x "$bin" ] || cargo build --locked --bin covey
export COVEY_BIN="$bin"

work="$(mktemp -d /tmp/covey-slurm.XXXXXX)"
chmod 0755 "$work"  # munged runs as the munge user and must reach cluster/munge
cluster="$work/cluster"
export SLURM_CONF="$cluster/slurm.conf"
pids() {
  for f in "$cluster/slurmd.pid" "$cluster/slurmctld.pid" "$cluster/munge/munged.pid"; do
    [ -s "$f" ] && cat "$f"
  done
  return 0
}
finish() {
  local status=$?
  local started
  started="$(pids | tr '\n' ' ')"
  bash scripts/slurm-cluster.sh stop "$cluster" || status=1
  for p in $started; do
    if kill -0 "$p" 2>/dev/null; then
      say "FAILED: daemon $p outlived the test"
      status=1
    fi
  done
  [ -n "$started" ] && say "daemons stopped: $started"
  if [ "$status" = 0 ]; then
    rm -rf "$work"
  else
    say "kept $work for inspection (logs under cluster/log and */logs)"
  fi
  exit "$status"
}
trap finish EXIT
trap 'exit 130' INT TERM

bash scripts/slurm-cluster.sh start "$cluster"
say "one-node cluster up ($(sinfo -h -o '%P %D %T %c CPUs'))"

# The state of job (or array task) $1, e.g. COMPLETED.
state() { scontrol show job -o "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1; }

# Waits up to $2 seconds until job $1 (every task of an array) has ended.
wait_job() {
  local id="$1" limit="$2" t=0
  while [ -n "$(squeue -h -j "$id" 2>/dev/null)" ]; do
    [ "$t" -lt "$((limit * 10))" ] || fail "job $id still queued or running after ${limit} s: $(squeue -h -j "$id")"
    sleep 0.1
    t=$((t + 1))
  done
}

# Compares the study outputs $3... of folders $1 and $2 byte for byte.
same() {
  local a="$1" b="$2"
  shift 2
  for f in "$@"; do
    cmp -s "$a/$f" "$b/$f" || fail "$b/$f differs from the unsharded $a/$f"
  done
}

# Submits STUDY into $work/NAME as N slices with its merge, waits, and checks against the
# unsharded run of the same options.
check_array() {
  local name="$1" study="$2" n="$3"
  shift 3
  local out="$work/$name" ref="$work/$name-unsharded" ids array merge
  "$bin" study "$study" "$@" --out "$ref" --threads 1 --quiet >/dev/null
  ids="$(bash examples/slurm/submit.sh "$study" "$out" "$n" "$@" | tail -1)"
  array="$(echo "$ids" | sed -n 's/^array=\([0-9]*\) .*/\1/p')"
  merge="$(echo "$ids" | sed -n 's/.* merge=\([0-9]*\)$/\1/p')"
  [ -n "$array" ] && [ -n "$merge" ] || fail "submit.sh printed no job ids: $ids"
  wait_job "$array" 300
  wait_job "$merge" 120
  [ "$(state "$merge")" = COMPLETED ] || fail "the merge job $merge ended $(state "$merge"): $(cat "$out"/logs/covey-merge-*.out)"
  [ -f "$out/shard-1-of-$n.jsonl" ] && [ -f "$out/shard-$n-of-$n.jsonl" ] || fail "$out lacks its shard files"
  same "$ref" "$out" raw.csv summary.csv
  say "ok: $study as $n Slurm array tasks + merge = the unsharded run (raw.csv, summary.csv)"
}

check_array collisions collisions 2 --sizes 2,4 --approaches direct,slots --replicates 2
check_array sweep sweep 2 paper --set game.alpha1=0.1,0.4 --seeds 2 --mode rounds --rounds 4

# Requeue and failure.
out="$work/requeue"
ref="$work/requeue-unsharded"
args=(--sizes 2,4,6,8 --approaches direct,slots --replicates 16)
"$bin" study collisions "${args[@]}" --out "$ref" --threads 1 --quiet >/dev/null
ids="$(bash examples/slurm/submit.sh --no-merge collisions "$out" 2 "${args[@]}" | tail -1)"
array="$(echo "$ids" | sed -n 's/^array=\([0-9]*\) .*/\1/p')"
# Cancel slice 1 once it has written some of its own runs (slice 1 of 2 runs the even indices;
# slice 2 writes the odd ones beside them) but not its shard file.
t=0
until [ "$(state "${array}_1")" = RUNNING ] && ls "$out/runs/" 2>/dev/null | grep -Eq '^[0-9]*[02468]\.json$'; do
  [ "$t" -lt 600 ] || fail "slice 1 of $array did not start writing runs in 60 s"
  sleep 0.1
  t=$((t + 1))
done
scancel "${array}_1"
t=0
until [ "$(state "${array}_1")" = CANCELLED ] || [ "$(state "${array}_1")" = COMPLETED ]; do
  [ "$t" -lt 300 ] || fail "slice 1 of $array did not end after scancel"
  sleep 0.1
  t=$((t + 1))
done
[ "$(state "${array}_1")" = CANCELLED ] || fail "slice 1 finished before it could be cancelled; make the requeue study longer"
[ ! -f "$out/shard-1-of-2.jsonl" ] || fail "a cancelled slice left its shard file"
wait_job "$array" 300
[ "$(state "${array}_2")" = COMPLETED ] || fail "slice 2 of $array ended $(state "${array}_2")"
say "slice 1 of $array cancelled mid-run; slice 2 completed"

# A merge now must fail, naming the missing shard.
early="$(COVEY_OUT="$out" sbatch --parsable --export=ALL --output="$out/logs/early-merge-%j.out" examples/slurm/merge.sbatch)"
wait_job "$early" 120
[ "$(state "$early")" = FAILED ] || fail "a merge before slice 1 was done ended $(state "$early")"
grep -q "shard(s) 1 (missing) of 2 not done" "$out/logs/early-merge-$early.out" ||
  fail "the early merge's error does not name shard 1: $(cat "$out/logs/early-merge-$early.out")"
[ ! -f "$out/raw.csv" ] || fail "the failed merge wrote raw.csv"
say "ok: a merge before every slice is done fails: $(grep -o 'shard(s).*not done' "$out/logs/early-merge-$early.out")"

# Requeue the cancelled slice (now, not after Slurm's requeue delay); it resumes.
scontrol requeue "${array}_1"
scontrol update JobId="${array}_1" StartTime=now
wait_job "$array" 300
[ "$(state "${array}_1")" = COMPLETED ] || fail "the requeued slice 1 ended $(state "${array}_1")"
log="$out/logs/covey-sweep-${array}_1.out"
grep -Eq "\([0-9]+ run now, [1-9][0-9]* found done\)" "$log" ||
  fail "the requeued slice did not resume from its run files: $(tail -3 "$log")"
merge="$(COVEY_OUT="$out" sbatch --parsable --export=ALL --output="$out/logs/covey-merge-%j.out" examples/slurm/merge.sbatch)"
wait_job "$merge" 120
[ "$(state "$merge")" = COMPLETED ] || fail "the merge after the requeue ended $(state "$merge")"
same "$ref" "$out" raw.csv summary.csv
say "ok: requeued slice resumed ($(grep -Eo '[0-9]+ run now, [0-9]+ found done' "$log" | tail -1)); merge = the unsharded run"
say "all Slurm checks passed"
