#!/usr/bin/env bash
# The localizability dataset (`tlo2m dataset localizability`) made by Slurm array jobs:
#
#   bash scripts/dataset-slurm.sh N OUT [--wait] -- DATASET_ARGS…
#
#   bash scripts/dataset-slurm.sh 16 data/loc-train --wait -- --scenes train --samples 13566 --refs 1024
#
# Three jobs, each after the one before has ended (`afterany`):
#   1. an array of N tasks, task I rendering the panoramas of the dataset shards j ≡ I (mod N)
#      (`--shard I/N --stage panoramas`);
#   2. an array of N tasks scoring the same shards (`--stage scores`; the scores need every
#      panorama, and a task refuses, naming the shard, when one is missing);
#   3. one unsharded run, which makes whatever is still missing (the command is resumable: a
#      failed or cancelled task's shards are made here, on one node) and writes the labels.
# The dataset is OUT (the same bytes as one process makes); the jobs' scripts and logs are in
# OUT/slurm. A task whose command fails is run once more in its job. With --wait the script
# returns when the last job has ended, with its exit status.
#
# Environment: TLO2M_BIN, TLO2M_SLURM_CPUS, TLO2M_SLURM_SBATCH_ARGS and SLURM_CONF, as for
# scripts/bench-slurm.sh.
set -euo pipefail

usage() {
  echo "usage: bash scripts/dataset-slurm.sh N OUT [--wait] -- DATASET_ARGS…" >&2
  exit 2
}

[ $# -ge 2 ] || usage
N="$1"
OUT="$2"
shift 2
WAIT=0
if [ "${1:-}" = "--wait" ]; then
  WAIT=1
  shift
fi
[ "${1:-}" = "--" ] || usage
shift
ARGS=("$@")
if ! [[ "$N" =~ ^[0-9]+$ ]] || [ "$N" -lt 1 ]; then
  echo "dataset-slurm: N = $N: expected a number of shards ≥ 1" >&2
  exit 2
fi
for a in "${ARGS[@]}"; do
  case "$a" in
    --shard | --shard=* | --stage | --stage=* | --out | --out=*)
      echo "dataset-slurm: $a: set by the script" >&2
      exit 2
      ;;
  esac
done
command -v sbatch >/dev/null || { echo "dataset-slurm: sbatch not found: no Slurm here (scripts/slurm-local.sh starts one)" >&2; exit 1; }

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="${TLO2M_BIN:-$ROOT/target/release/tlo2m}"
[ -x "$BIN" ] || { echo "dataset-slurm: $BIN: no tlo2m binary (cargo build --release -p tlo2m-cli, or set TLO2M_BIN)" >&2; exit 1; }
BIN="$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")"
CPUS="${TLO2M_SLURM_CPUS:-1}"
read -r -a EXTRA <<<"${TLO2M_SLURM_SBATCH_ARGS:-}"
mkdir -p "$OUT/slurm"
OUT="$(cd "$OUT" && pwd)"
COMMAND="$(printf '%q' "$BIN") dataset localizability $(printf '%q ' "${ARGS[@]}") --out $(printf '%q' "$OUT")"

for stage in panoramas scores; do
  cat >"$OUT/slurm/$stage.sbatch" <<EOF
#!/usr/bin/env bash
# Written by scripts/dataset-slurm.sh: the $stage of dataset shards ≡ \$SLURM_ARRAY_TASK_ID (mod $N).
set -uo pipefail
for attempt in 1 2; do
  $COMMAND --shard "\$SLURM_ARRAY_TASK_ID/$N" --stage $stage && exit 0
  echo "dataset-slurm: $stage of shard \$SLURM_ARRAY_TASK_ID/$N failed (attempt \$attempt of 2)" >&2
done
exit 1
EOF
done
cat >"$OUT/slurm/finish.sbatch" <<EOF
#!/usr/bin/env bash
# Written by scripts/dataset-slurm.sh: what is still missing, and the labels.
set -uo pipefail
exec $COMMAND
EOF

submit() { local id; id="$(sbatch --parsable "${EXTRA[@]}" --cpus-per-task="$CPUS" "$@")"; echo "${id%%;*}"; }
P="$(submit --job-name=tlo2m-panoramas --array="0-$((N - 1))" --requeue \
  --output="$OUT/slurm/panoramas-%a.log" "$OUT/slurm/panoramas.sbatch")"
S="$(submit --job-name=tlo2m-scores --array="0-$((N - 1))" --requeue --dependency="afterany:$P" \
  --kill-on-invalid-dep=yes --output="$OUT/slurm/scores-%a.log" "$OUT/slurm/scores.sbatch")"
echo "$P $S" >"$OUT/slurm/array-job-ids"
echo "dataset-slurm: panoramas as array job $P, scores as array job $S ($N tasks each, $CPUS CPU each)"
FINISH=(--job-name=tlo2m-dataset --dependency="afterany:$S" --kill-on-invalid-dep=yes
  --output="$OUT/slurm/finish.log")
if [ "$WAIT" -eq 0 ]; then
  echo "dataset-slurm: the last run as job $(submit "${FINISH[@]}" "$OUT/slurm/finish.sbatch"); dataset in $OUT"
  exit 0
fi
set +e
F="$(sbatch --parsable "${EXTRA[@]}" --cpus-per-task="$CPUS" "${FINISH[@]}" --wait "$OUT/slurm/finish.sbatch")"
status=$?
set -e
echo "dataset-slurm: the last run (job ${F%%;*}) ended with status $status"
if [ "$status" -ne 0 ]; then
  echo "dataset-slurm: $OUT/slurm/finish.log ends:" >&2
  tail -n 5 "$OUT/slurm/finish.log" >&2 || true
  exit "$status"
fi
echo "dataset-slurm: dataset in $OUT"
