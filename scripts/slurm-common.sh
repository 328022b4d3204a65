# Sourced by scripts/bench-slurm.sh and scripts/dataset-slurm.sh: their shared arguments
# (N OUT [--wait] -- ARGS…), the binary and the sbatch settings, submission, and the wait for the
# last job. Expects NAME (the script's name in messages) to be set.

slurm_usage() {
  echo "usage: bash scripts/$NAME.sh N OUT [--wait] -- ARGS…" >&2
  exit 2
}

# Sets N, OUT, WAIT and ARGS from the command line; `$@` after the arguments: the flags the
# script sets itself, refused among ARGS.
slurm_parse() {
  local -a own
  own=("${@:2:$1}")
  shift $(($1 + 1))
  [ $# -ge 2 ] || slurm_usage
  N="$1"
  OUT="$2"
  shift 2
  WAIT=0
  if [ "${1:-}" = "--wait" ]; then
    WAIT=1
    shift
  fi
  [ "${1:-}" = "--" ] || slurm_usage
  shift
  ARGS=("$@")
  if ! [[ "$N" =~ ^[0-9]+$ ]] || [ "$N" -lt 1 ]; then
    echo "$NAME: N = $N: expected a number of shards ≥ 1" >&2
    exit 2
  fi
  local a o
  for a in "${ARGS[@]}"; do
    for o in "${own[@]}"; do
      if [ "$a" = "$o" ] || [[ "$a" == "$o="* ]]; then
        echo "$NAME: $a: set by the script (or not to be split)" >&2
        exit 2
      fi
    done
  done
}

# Checks for sbatch and the binary; sets BIN (absolute), CPUS and EXTRA.
slurm_setup() {
  command -v sbatch >/dev/null || { echo "$NAME: sbatch not found: no Slurm here (scripts/slurm-local.sh starts one)" >&2; exit 1; }
  local root
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  BIN="${TLO2M_BIN:-$root/target/release/tlo2m}"
  [ -x "$BIN" ] || { echo "$NAME: $BIN: no tlo2m binary (cargo build --release -p tlo2m-cli, or set TLO2M_BIN)" >&2; exit 1; }
  BIN="$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")"
  CPUS="${TLO2M_SLURM_CPUS:-1}"
  read -r -a EXTRA <<<"${TLO2M_SLURM_SBATCH_ARGS:-}"
}

# Submits a job with the common settings; prints its id.
slurm_submit() {
  local id
  id="$(sbatch --parsable "${EXTRA[@]}" --cpus-per-task="$CPUS" "$@")"
  echo "${id%%;*}"
}

# Submits the last job (`$1`: what it is, `$2`: its log, then sbatch's arguments); with WAIT,
# waits for it and exits with its status, showing the end of its log when it failed.
slurm_last() {
  local what="$1" log="$2" id status
  shift 2
  if [ "$WAIT" -eq 0 ]; then
    echo "$NAME: $what submitted as job $(slurm_submit --output="$log" "$@")"
    return 0
  fi
  set +e
  id="$(sbatch --parsable "${EXTRA[@]}" --cpus-per-task="$CPUS" --output="$log" --wait "$@")"
  status=$?
  set -e
  echo "$NAME: $what (job ${id%%;*}) ended with status $status"
  if [ "$status" -ne 0 ]; then
    echo "$NAME: $what failed; $log ends:" >&2
    tail -n 5 "$log" >&2 || true
    exit "$status"
  fi
}
