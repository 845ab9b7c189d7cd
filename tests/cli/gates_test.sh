#!/usr/bin/env bash
# The input and output gates from the shell's side, where the corpus (bad_input_test.sh) cannot reach: pipes and
# standard input read once, a FIFO refused instead of a hang, output locations checked before the work, temporary
# files removed on SIGINT, and a thread pool that cannot start its threads.
# Usage: gates_test.sh path/to/cmtm-bench path/to/fixtures
set -u
SCALE=${CMTM_TIMEOUT_SCALE:-1}  # hang bounds times this (bad_input_test.sh says why)
BIN=$(realpath "$1")
FIX=$(realpath "$2")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
ko() { failed=$((failed + 1)); echo "FAIL: $1"; sed 's/^/  stderr: /' "$TMP/err" 2>/dev/null | head -3; }
cd "$TMP" || exit 1

echo '{"q":[0.1,0.2],"dq":[0.3,0.4],"ddq":[0.5,0.6]}' >state.json
"$BIN" eval -m serial:2 -q torque --state state.json --out file.json 2>err || ko "eval from a file"

# Pipes are read once, whole: process substitution and standard input give the file's answer.
same() { python3 -c 'import json, sys; a, b = (json.load(open(f)) for f in sys.argv[1:]); sys.exit(any(a[k] != b[k] for k in a if k != "build"))' "$@"; }
"$BIN" eval -m serial:2 -q torque --state <(cat state.json) --out pipe.json 2>err && same file.json pipe.json && ok || ko "state from a pipe"
"$BIN" eval -m serial:2 -q torque --state - --out stdin.json <state.json 2>err && same file.json stdin.json && ok || ko "state from standard input"
# The scenario of simulate was read twice (a format peek, then the reader): a pipe's second read was empty.
"$BIN" simulate -s <(cat "$FIX/scenarios/small-arm.json") -c <(printf 'k\n') >out 2>err
if grep -q "malformed JSON" err; then ko "simulate reads its scenario once"; elif grep -q "line 1: expected the header" err || grep -q "not in this build" err; then ok; else ko "simulate from pipes"; fi

# A FIFO nobody writes blocked forever; now it is refused by name at once.
mkfifo fifo.json
timeout $((10 * SCALE)) "$BIN" eval -m serial:2 -q torque --state fifo.json >out 2>err
rc=$?
[ "$rc" -eq 2 ] && grep -q "fifo.json: is a named pipe" err && ok || ko "FIFO refused (exit $rc)"

# Output locations are checked before the work: nothing is measured or printed first.
timeout $((20 * SCALE)) "$BIN" scale --figure 3 --quick --out /dev/null/x >out 2>err
rc=$?
[ "$rc" -eq 2 ] && [ ! -s out ] && grep -q "/dev/null/x: cannot create it under /dev/null, which is not a directory" err && ok || ko "scale --out checked first (exit $rc)"
"$BIN" validate -m serial:3 --states 1 --json same.out --csv ./same.out >out 2>err
rc=$?
[ "$rc" -eq 2 ] && [ ! -s out ] && [ ! -e same.out ] && grep -q "named by two outputs" err && ok || ko "validate --json F --csv F checked first (exit $rc)"
# A baseline is read and checked before the run, naming its field.
echo '{"ratios": 5}' >baseline.json
timeout $((20 * SCALE)) "$BIN" check --quick --baseline baseline.json >out 2>err
rc=$?
[ "$rc" -eq 2 ] && [ ! -s out ] && grep -q "baseline.json: field 'ratios' must be an array" err && ok || ko "check --baseline checked first (exit $rc)"
echo '{"ratios": [{"figure": 3, "method": "dgc", "n": 20}]}' >baseline.json
timeout $((20 * SCALE)) "$BIN" check --quick --baseline baseline.json >out 2>err
grep -q "baseline.json: ratios\[0\]: missing field 'ratio'" err && ok || ko "baseline's missing field named"

# SIGINT or SIGTERM once report has staged its validation files (before its long scaling phase): no temporary file
# is left. SIGTERM here: a non-interactive shell starts background jobs with SIGINT ignored, and an ignored signal
# stays ignored (nohup); the handler is the same for both.
"$BIN" report --quick --fixtures "$FIX" --out rep >out 2>err &
pid=$!
for _ in $(seq 1 600); do
  [ -n "$(find rep -name '*.tmp.*' 2>/dev/null | head -1)" ] && break
  sleep 0.05
done
staged=$(find rep -name '*.tmp.*' 2>/dev/null | wc -l)
kill -TERM "$pid"
wait "$pid"
rc=$?
left=$(find . -name '*.tmp.*' | wc -l)
[ "$staged" -gt 0 ] && [ "$rc" -eq 143 ] && [ "$left" -eq 0 ] && [ ! -e rep ] && ok ||
  ko "SIGTERM during report: $staged staged, exit $rc, $left temporary files left, rep $( [ -e rep ] && echo exists || echo removed)"

# A thread pool whose threads cannot all start (address space too small for 256 stacks) is an error, not a hang.
# (A sanitizer build reserves terabytes of shadow memory and cannot start under such a limit: skipped there.)
if ! (ulimit -v 800000; "$BIN" --version >/dev/null 2>&1); then
  echo "skip: thread creation failure (the binary does not start under ulimit -v: a sanitizer build?)"
else
(ulimit -v 800000; timeout $((60 * SCALE)) "$BIN" optimize -s "$FIX/scenarios/small-arm.json" --threads 256 --max-iterations 1 >out 2>err)
rc=$?
[ "$rc" -eq 2 ] && grep -q "could not start thread" err && ok || { grep -q "^scenario" out && [ "$rc" -le 1 ] && echo "skip: 256 threads started within the limit" || ko "thread creation failure (exit $rc)"; }
fi

# A physically impossible inertia (triangle inequality) loads, with a warning naming the link.
"$BIN" info "$FIX/bad/triangle_inequality.urdf" >out 2>err && grep -q "link 'a': inertia violates the triangle inequality" err && ok || ko "triangle-inequality warning"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
