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

NAME=dataset-slurm
source "$(dirname "$0")/slurm-common.sh"
slurm_parse 3 --shard --stage --out "$@"
slurm_setup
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

P="$(slurm_submit --job-name=tlo2m-panoramas --array="0-$((N - 1))" --requeue \
  --output="$OUT/slurm/panoramas-%a.log" "$OUT/slurm/panoramas.sbatch")"
S="$(slurm_submit --job-name=tlo2m-scores --array="0-$((N - 1))" --requeue --dependency="afterany:$P" \
  --kill-on-invalid-dep=yes --output="$OUT/slurm/scores-%a.log" "$OUT/slurm/scores.sbatch")"
echo "$P $S" >"$OUT/slurm/array-job-ids"
echo "dataset-slurm: panoramas as array job $P, scores as array job $S ($N tasks each, $CPUS CPU each)"
slurm_last "the last run" "$OUT/slurm/finish.log" --job-name=tlo2m-dataset --dependency="afterany:$S" \
  --kill-on-invalid-dep=yes "$OUT/slurm/finish.sbatch"
echo "dataset-slurm: dataset in $OUT"
