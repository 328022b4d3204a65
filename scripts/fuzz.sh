#!/usr/bin/env bash
# Runs one fuzz target of tlo2m (crates/fuzz) under libFuzzer, on the stable toolchain:
#   scripts/fuzz.sh TARGET SECONDS     e.g. scripts/fuzz.sh obj 600
#   scripts/fuzz.sh --list             the targets
#   scripts/fuzz.sh --build            build the driver only
# Each input is limited to 1 s and 2 GiB (libFuzzer's -timeout and -rss_limit_mb, and the
# driver's allocation cap). New inputs go to fuzz/runs/TARGET/corpus (the committed seeds in
# fuzz/corpus/TARGET are read, never written); a crash, timeout or out-of-memory input is
# written to fuzz/artifacts/TARGET/ and makes the script exit non-zero. Add it, named after
# what it found, to fuzz/regressions/TARGET/ so that `cargo test` replays it from then on.
# The last lines of libFuzzer's log (executions, corpus size, coverage) go to
# fuzz/runs/TARGET/log. TLO2M_FUZZ_BIN=PATH runs a driver built before (no build), e.g. a copy
# kept for a long campaign while the sources change.
set -euo pipefail
cd "$(dirname "$0")/.."

HOST="$(rustc -vV | sed -n 's/^host: //p')"
export CARGO_TARGET_DIR="${TLO2M_FUZZ_TARGET_DIR:-$PWD/fuzz/target}"
BIN="${TLO2M_FUZZ_BIN:-$CARGO_TARGET_DIR/$HOST/release/tlo2m-fuzz}"

build() {
  # libFuzzer's coverage instrumentation with rustc's stable codegen options (what cargo-fuzz
  # passes, without the sanitizer, which needs nightly). --target keeps the flags off build
  # scripts and proc-macros.
  RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing" \
    cargo build --release --manifest-path fuzz/Cargo.toml --target "$HOST" --bin tlo2m-fuzz
}

targets() {
  sed -n 's/^ *name: "\([a-z_0-9]*\)",$/\1/p' crates/fuzz/src/lib.rs
}

max_len() {
  # The target's max_len from crates/fuzz/src/lib.rs (`16 << 10` style).
  local expr
  expr="$(awk -v t="$1" '$0 ~ "name: \""t"\"" {f=1} f && /max_len:/ {sub(/.*max_len: */, ""); sub(/,.*/, ""); print; exit}' crates/fuzz/src/lib.rs)"
  echo $(( expr ))
}

case "${1:-}" in
  --list) targets; exit 0 ;;
  --build) build; exit 0 ;;
  ""|-h|--help) sed -n '2,16p' "$0"; exit 2 ;;
esac
TARGET="$1"
SECONDS_TO_RUN="${2:?usage: scripts/fuzz.sh TARGET SECONDS}"
targets | grep -qx "$TARGET" || { echo "fuzz.sh: no target $TARGET (scripts/fuzz.sh --list)" >&2; exit 2; }
[ -d "fuzz/corpus/$TARGET" ] || { echo "fuzz.sh: no seed corpus fuzz/corpus/$TARGET" >&2; exit 2; }

[ -n "${TLO2M_FUZZ_BIN:-}" ] || build
RUN="fuzz/runs/$TARGET"
ART="fuzz/artifacts/$TARGET"
mkdir -p "$RUN/corpus" "$ART"
DICT=()
[ -f "fuzz/dict/$TARGET.dict" ] && DICT=(-dict="fuzz/dict/$TARGET.dict")
# Scratch files in memory where there is a /dev/shm.
[ -d /dev/shm ] && export TMPDIR=/dev/shm
export TLO2M_FUZZ_TARGET="$TARGET"
set +e
"$BIN" "$RUN/corpus" "fuzz/corpus/$TARGET" \
  -max_total_time="$SECONDS_TO_RUN" -timeout=1 -rss_limit_mb=2048 -max_len="$(max_len "$TARGET")" \
  -artifact_prefix="$ART/" -print_final_stats=1 "${DICT[@]}" 2>&1 | tee "$RUN/log.full" | tail -n 40 > "$RUN/log"
STATUS="${PIPESTATUS[0]}"
set -e
tail -n 25 "$RUN/log"
exit "$STATUS"
