#!/usr/bin/env bash
# The instruction-count gate (scripts/instruction_gate.py) must be able to fail: a baseline recorded here, then
#  - the same code again: within 3 % (counts repeat; a gate that moved by itself could not be trusted),
#  - a planted 10 % slowdown (cmtm-profile --planted-slowdown 10: one extra evaluation in ten): exit 1, naming it,
#  - a baseline from another compiler: exit 2 (counts of two compilers are not compared).
# Usage: instruction_gate_test.sh path/to/cmtm-profile path/to/scripts/instruction_gate.py
set -u
PROFILE=$(realpath "$1")
GATE=$(realpath "$2")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
ko() { failed=$((failed + 1)); echo "FAIL: $1"; sed 's/^/  output: /' "$TMP/out" | tail -5; }
CASES=rnea@serial:80,full@serial:80
gate() { python3 "$GATE" --profile "$PROFILE" --baseline "$TMP/baseline.json" --cases "$CASES" "$@" >"$TMP/out" 2>&1; }

gate --update && ok || ko "record a baseline (exit $?)"
gate
rc=$?
[ "$rc" -eq 0 ] && grep -q "within 3 %" "$TMP/out" && ok || ko "the same code passes (exit $rc)"
gate --planted-slowdown 10
rc=$?
[ "$rc" -eq 1 ] && grep -q "rnea@serial:80: 10.0 % more instructions" "$TMP/out" &&
  grep -q "full@serial:80: 10.0 % more instructions" "$TMP/out" && ok || ko "a planted 10 % slowdown fails (exit $rc)"
python3 - "$TMP/baseline.json" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
doc["build"]["compiler"] = "another compiler 1.0"
json.dump(doc, open(sys.argv[1], "w"))
PY
gate
rc=$?
[ "$rc" -eq 2 ] && grep -q "another compiler 1.0" "$TMP/out" && ok || ko "another compiler's baseline is refused (exit $rc)"

echo "instruction gate: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
