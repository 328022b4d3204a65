#!/usr/bin/env bash
# CI step: the sharded benchmark on a one-node Slurm cluster (scripts/slurm-local.sh), against
# the same benchmark in one process; then a shard cancelled, which the merge must refuse by name;
# then a small localizability dataset made by array jobs, against one process; then the cluster
# stopped, and checked gone. Needs the release binary (the test command builds it).
set -euo pipefail
cd "$(dirname "$0")/.."

BIN="${TLO2M_BIN:-${CARGO_TARGET_DIR:-target}/release/tlo2m}"
[ -x "$BIN" ] || { echo "slurm step: $BIN: no release binary (run the tests first)"; exit 1; }
WORK="$(mktemp -d)"
export TLO2M_SLURM_DIR="$WORK/slurm" TLO2M_BIN="$BIN"
stop() { bash scripts/slurm-local.sh --stop; }
trap 'stop; rm -rf "$WORK"' EXIT

if ! started="$(bash scripts/slurm-local.sh)"; then
  echo "slurm step: the one-node Slurm cluster could not be started on this machine (above: why)"
  exit 1
fi
eval "$started"

digest() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["digest"])' "$1"; }
ARGS=(--scenes house:test/0,house:test/1 --episodes 2)

t0=$(date +%s)
"$BIN" bench "${ARGS[@]}" --out "$WORK/single" >"$WORK/single.log"
t1=$(date +%s)
bash scripts/bench-slurm.sh 4 "$WORK/sharded" --wait -- "${ARGS[@]}"
t2=$(date +%s)
one="$(digest "$WORK/single/results.json")"
merged="$(digest "$WORK/sharded/merged/results.json")"
echo "slurm step: one process $((t1 - t0)) s, digest $one; 4 shards and the merge on Slurm $((t2 - t1)) s, digest $merged"
[ "$one" = "$merged" ] || { echo "slurm step: the merged digest differs from the single run's"; exit 1; }

# Shard 3 cancelled while it waits for a CPU (4 one-CPU shards on this 2-core machine): the
# merge runs after the others and refuses, naming it.
bash scripts/bench-slurm.sh 4 "$WORK/cancelled" --wait -- "${ARGS[@]}" >"$WORK/cancelled.log" 2>&1 &
submitter=$!
for _ in $(seq 300); do [ -s "$WORK/cancelled/array-job-id" ] && break; sleep 0.1; done
scancel "$(cat "$WORK/cancelled/array-job-id")_3"
if wait "$submitter"; then
  echo "slurm step: the merge accepted a run whose shard 3 was cancelled"; cat "$WORK/cancelled.log"; exit 1
fi
grep -q "shard 3/4 is missing" "$WORK/cancelled/logs/merge.log" \
  || { echo "slurm step: the merge did not name the cancelled shard"; cat "$WORK/cancelled/logs/merge.log"; exit 1; }
echo "slurm step: with shard 3 cancelled the merge refused: $(tail -n 1 "$WORK/cancelled/logs/merge.log")"

# The dataset: two tasks a stage and the last run, against one process: the same files.
DARGS=(--scenes house:train/0 --samples 6 --refs 4 --shard-size 2 --seed 3)
"$BIN" dataset localizability "${DARGS[@]}" --out "$WORK/dataset-one" >"$WORK/dataset-one.log" 2>&1
bash scripts/dataset-slurm.sh 2 "$WORK/dataset-sharded" --wait -- "${DARGS[@]}"
if ! diff -r --exclude=slurm --exclude=generate-report.json "$WORK/dataset-one" "$WORK/dataset-sharded"; then
  echo "slurm step: the dataset made by array jobs differs from the one made in one process"; exit 1
fi
echo "slurm step: the dataset made by array jobs is the one made in one process, byte for byte"

stop
if pgrep -f "$TLO2M_SLURM_DIR" >/dev/null; then
  echo "slurm step: daemons of the local cluster are still running:"; pgrep -af "$TLO2M_SLURM_DIR"; exit 1
fi
echo "slurm step: the cluster is stopped"
