#!/usr/bin/env bash
# Replays and fuzzes the harnesses of fuzz/ (README.md there). Usage: fuzz/run.sh HARNESS_DIR SECONDS
# 1. Replay: every regression input under fixtures/fuzz/<harness>/ and every seed (fixtures/, fuzz/seeds/) once.
# 2. Fuzz each harness for SECONDS from those seeds (a working corpus in HARNESS_DIR/corpus/); a finding is copied
#    to fixtures/fuzz/<harness>/ (commit it with its fix) and fails the run.
set -uo pipefail
cd "$(dirname "$0")/.."
BIN_DIR=$1
SECONDS_EACH=$2
WORK="$BIN_DIR/work"
mkdir -p "$WORK"

# Seeds of one harness, as files in a directory (libFuzzer corpora are directories of inputs).
seed_dir() {
  local h=$1 dir="$WORK/seeds/$1"
  rm -rf "$dir"
  mkdir -p "$dir"
  case "$h" in
    fuzz_urdf) cp fixtures/*.urdf fixtures/bad/*.urdf "$dir"/ ;;
    fuzz_model_json) cp fixtures/*.json fixtures/scenarios/*.model.json fixtures/bad/model_*.json "$dir"/
                     for f in fixtures/bad/*.json; do case "$f" in *state_* | *scenario_*) ;; *) cp "$f" "$dir"/ ;; esac; done ;;
    fuzz_state) cp fixtures/states/*.json fixtures/bad/state_*.json "$dir"/ ;;
    fuzz_scenario) cp fixtures/scenarios/small-arm.json fixtures/scenarios/spherical-arm.json fixtures/scenarios/humanoid-pe.json \
                     fixtures/bad/scenario_*.json fixtures/bad/identification_*.json "$dir"/ ;;
    fuzz_cost | fuzz_generator)
      local k=0
      while IFS= read -r line; do k=$((k + 1)); printf '%s' "$line" >"$dir/seed$k"; done <"fuzz/seeds/${h#fuzz_}.txt" ;;
  esac
  echo "$dir"
}

status=0
for h in fuzz_urdf fuzz_model_json fuzz_state fuzz_cost fuzz_scenario fuzz_generator; do
  bin="$BIN_DIR/$h"
  seeds=$(seed_dir "$h")
  regressions="fixtures/fuzz/$h"
  inputs=("$seeds"/*)
  [ -d "$regressions" ] && inputs+=("$regressions"/*)
  if ! "$bin" "${inputs[@]}" >"$WORK/$h.replay.log" 2>&1; then
    echo "fuzz: $h: a seed or regression input fails (log: $WORK/$h.replay.log)"
    tail -20 "$WORK/$h.replay.log"
    status=1
    continue
  fi
  echo "fuzz: $h: replayed ${#inputs[@]} inputs"
  [ "$SECONDS_EACH" -gt 0 ] || continue
  corpus="$WORK/corpus/$h"
  artifacts="$WORK/artifacts/$h"
  mkdir -p "$corpus" "$artifacts"
  started=$(date +%s)
  "$bin" -max_total_time="$SECONDS_EACH" -timeout=20 -rss_limit_mb=4096 -max_len=16384 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$corpus" "$seeds" >"$WORK/$h.fuzz.log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$WORK/$h.fuzz.log" | grep -o '[0-9]*$')
  echo "fuzz: $h: ${runs:-?} executions in $(( $(date +%s) - started )) s (budget $SECONDS_EACH s), corpus $(ls "$corpus" | wc -l) inputs, exit $rc"
  if [ "$rc" -ne 0 ] || [ -n "$(ls -A "$artifacts")" ]; then
    mkdir -p "$regressions"
    cp "$artifacts"/* "$regressions"/ 2>/dev/null
    echo "fuzz: $h: FINDING, copied to $regressions/ (log: $WORK/$h.fuzz.log)"
    grep -m3 -E 'ERROR|runtime error|fuzz:|deadly signal|timeout' "$WORK/$h.fuzz.log"
    status=1
  fi
done
exit $status
