#!/usr/bin/env bash
# The homing benchmark as a Slurm array job: N shards (`tlo2m bench … --shard I/N`), then one
# merge (`tlo2m bench merge`) into the tables and files of a single run, with the same digest.
#
#   bash scripts/bench-slurm.sh N OUT [--wait] -- BENCH_ARGS…
#
#   bash scripts/bench-slurm.sh 8 out/full --wait -- --full
#
# Shard I writes OUT/shard-I (its log: OUT/logs/shard-I.log); the merge writes OUT/merged (log:
# OUT/logs/merge.log). The merge job waits for every shard to end (`afterany`) and merges the
# shards that left results; one that failed or was cancelled is missing, so the merge refuses and
# names it ("shard 3/8 is missing"). A shard whose command fails is run once more in its job;
# a shard whose node fails is requeued by Slurm (`--requeue`). With --wait the script returns
# when the merge has ended, with its exit status.
#
# Environment:
#   TLO2M_BIN               the tlo2m binary the jobs run (default: target/release/tlo2m of this
#                           checkout, which must be on a file system the nodes share)
#   TLO2M_SLURM_CPUS        CPUs per shard, also its --threads (default 1)
#   TLO2M_SLURM_SBATCH_ARGS more sbatch options for every job, e.g. "--partition=cpu --time=2:00:00"
#   SLURM_CONF              the cluster's configuration (scripts/slurm-local.sh prints it)
set -euo pipefail

NAME=bench-slurm
source "$(dirname "$0")/slurm-common.sh"
slurm_parse 5 --shard --out --threads --sweep merge "$@"
BENCH_ARGS=("${ARGS[@]}")
slurm_setup

mkdir -p "$OUT/logs"
OUT="$(cd "$OUT" && pwd)"
for i in $(seq 0 $((N - 1))); do
  if [ -e "$OUT/shard-$i" ]; then
    echo "bench-slurm: $OUT/shard-$i exists: use a fresh OUT" >&2
    exit 1
  fi
done
ARGS_Q="$(printf '%q ' "${BENCH_ARGS[@]}")"

# One shard: its command, once more if it fails.
cat >"$OUT/shard.sbatch" <<EOF
#!/usr/bin/env bash
# Written by scripts/bench-slurm.sh: shard \$SLURM_ARRAY_TASK_ID of $N.
set -uo pipefail
i="\$SLURM_ARRAY_TASK_ID"
for attempt in 1 2; do
  rm -rf "$OUT/shard-\$i"
  if $(printf '%q' "$BIN") bench $ARGS_Q --shard "\$i/$N" --threads "\${SLURM_CPUS_PER_TASK:-$CPUS}" --out "$OUT/shard-\$i"; then
    exit 0
  fi
  echo "bench-slurm: shard \$i/$N failed (attempt \$attempt of 2)" >&2
done
rm -rf "$OUT/shard-\$i"
exit 1
EOF

# The merge: the shards that left results; a missing one makes `tlo2m bench merge` refuse.
cat >"$OUT/merge.sbatch" <<EOF
#!/usr/bin/env bash
# Written by scripts/bench-slurm.sh: the merge of $N shards.
set -uo pipefail
dirs=()
for i in \$(seq 0 $((N - 1))); do
  if [ -f "$OUT/shard-\$i/config.json" ] && [ -f "$OUT/shard-\$i/episodes.jsonl" ]; then
    dirs+=("$OUT/shard-\$i")
  else
    echo "bench-slurm: shard \$i/$N left no results (failed or cancelled): $OUT/logs/shard-\$i.log" >&2
  fi
done
if [ \${#dirs[@]} -eq 0 ]; then
  echo "bench-slurm: no shard of $N left results" >&2
  exit 1
fi
exec $(printf '%q' "$BIN") bench merge "\${dirs[@]}" --out "$OUT/merged"
EOF

ARRAY_ID="$(slurm_submit --job-name=tlo2m-bench --array="0-$((N - 1))" --requeue \
  --output="$OUT/logs/shard-%a.log" "$OUT/shard.sbatch")"
echo "bench-slurm: shards submitted as array job $ARRAY_ID ($N tasks, $CPUS CPU each)"
echo "$ARRAY_ID" >"$OUT/array-job-id"
slurm_last "the merge" "$OUT/logs/merge.log" --job-name=tlo2m-merge --dependency="afterany:$ARRAY_ID" \
  --kill-on-invalid-dep=yes "$OUT/merge.sbatch"
if [ "$WAIT" -eq 1 ]; then
  grep -h "^digest" "$OUT/logs/merge.log" || true
fi
echo "bench-slurm: merged results in $OUT/merged"
