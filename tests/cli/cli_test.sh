#!/usr/bin/env bash
# End-to-end checks of the cmtm-bench command: exit codes, error lines, JSON output, no partial files.
# Usage: cli_test.sh path/to/cmtm-bench path/to/fixtures
set -u
BIN=$1
FIX=$2
SCALE=${CMTM_TIMEOUT_SCALE:-1}  # hang bounds times this (bad_input_test.sh says why)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0

# expect CODE DESCRIPTION -- COMMAND...: runs COMMAND, checks its exit code; output in $TMP/out, $TMP/err.
expect() {
  local code=$1 what=$2
  shift 3
  "$@" >"$TMP/out" 2>"$TMP/err"
  local rc=$?
  if [ "$rc" -eq "$code" ]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $what: exit $rc, expected $code"
    sed 's/^/  stderr: /' "$TMP/err" | head -5
  fi
}
absent() {  # absent PATH DESCRIPTION: a failed command left nothing there
  if [ -e "$1" ]; then failed=$((failed + 1)); echo "FAIL: $2 left $1"; else passed=$((passed + 1)); fi
}
contains() {  # contains FILE TEXT DESCRIPTION
  if grep -qF -- "$2" "$1"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $3: '$2' not in $1"; fi
}

expect 0 "help" -- "$BIN" --help
contains "$TMP/out" "info" "top-level help lists info"
expect 0 "info help" -- "$BIN" info --help
expect 0 "version" -- "$BIN" --version
contains "$TMP/out" "cmtm-bench" "version text"
expect 2 "no subcommand" -- "$BIN"
expect 2 "unknown option" -- "$BIN" info serial:3 --frobnicate

for model in serial:7 spherical:5 spherical:5:tangent humanoid humanoid:tangent tree:12 \
             "$FIX/serial_arm.urdf" "$FIX/branching_tree.urdf" "$FIX/floating_quadruped.urdf" "$FIX/branching_tree.json"; do
  expect 0 "info $model" -- "$BIN" info "$model"
  contains "$TMP/out" "nv =" "info $model prints sizes"
done
expect 0 "info humanoid prints joint types" -- "$BIN" info humanoid:tangent
contains "$TMP/out" "spherical  tangent" "parameterization column"

# --json round trip: the written model loads back and describes the same model.
expect 0 "info --json" -- "$BIN" info "$FIX/serial_arm.urdf" --json --out "$TMP/arm.json"
contains "$TMP/arm.json" '"nv": 7' "summary nv"
contains "$TMP/arm.json" '"q_index"' "joint table"
expect 0 "info of the written JSON" -- "$BIN" info "$TMP/arm.json" --json --out "$TMP/arm2.json"
if cmp -s "$TMP/arm.json" "$TMP/arm2.json"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: JSON round trip differs"; fi
expect 0 "floating base" -- "$BIN" info "$FIX/serial_arm.urdf" --floating-base
contains "$TMP/out" "nv = 13" "floating base adds 6 DOF"

# Bad inputs by reader: the corpus fixtures/bad/cases.tsv (bad_input_test.sh). The few below check more than it can.
expect 2 "missing file" -- "$BIN" info "$TMP/nothing.urdf"
# Inputs that used to crash, hang, wrap or end in "unexpected failure" (the first hostile-input round): exit 2 with a named cause.
if [ -c /dev/full ]; then  # a full device: the write errors must reach the exit code
  expect 2 "write error on a device" -- "$BIN" info serial:3 --out /dev/full
  contains "$TMP/err" "/dev/full: write failed" "the write error is named"
  if [ -c /dev/full ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: /dev/full is no longer a device"; fi
  "$BIN" info serial:3 >/dev/full 2>"$TMP/err"
  if [ $? -eq 2 ] && grep -q "standard output" "$TMP/err"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: a full standard output is not exit 2"; fi
else
  echo "note: no /dev/full character device here; write-error checks skipped"
fi
expect 2 "number overflow in a state" -- "$BIN" eval --model serial:1 --state "$FIX/bad/state_overflow.json" --quantity torque
contains "$TMP/err" "state_overflow.json: malformed JSON" "the file is named"
mkdir -p "$TMP/dir.json"
expect 2 "a directory as a model" -- "$BIN" info "$TMP/dir.json"
contains "$TMP/err" "is a directory" "directory named"
expect 2 "a directory as a state" -- "$BIN" eval --model serial:2 --state "$TMP" --quantity torque
contains "$TMP/err" "is a directory, expected a state file" "directory state named"
expect 2 "validate --states 0" -- "$BIN" validate --model serial:2 --states 0
contains "$TMP/err" "not in range 1 to 10000" "a short range message"
expect 2 "scale --min-time inf" -- timeout $((20 * SCALE)) "$BIN" scale --min-time inf --n 5 --figure 3
contains "$TMP/err" "--min-time: must be a number of seconds" "min-time named"
expect 2 "negative seed" -- "$BIN" info serial:3 --seed -1
contains "$TMP/err" "--seed: must be a non-negative integer" "seed named"
expect 2 "empty --n" -- "$BIN" scale --n ''
expect 2 "empty --state" -- "$BIN" eval --model serial:3 --state '' --quantity torque
echo "a file" > "$TMP/plain"
expect 2 "unwritable output (parent is a file)" -- "$BIN" info serial:3 --out "$TMP/plain/x.txt"
expect 0 "missing output directories are created" -- "$BIN" info serial:3 --out "$TMP/new/dir/x.txt"
contains "$TMP/new/dir/x.txt" "nv =" "written under the created directories"
# Several files of one command are moved into place together: a failure on the second leaves neither.
mkdir -p "$TMP/batch"
# Every CSV row has the header's fields (RFC 4180 quoting): the humanoid's mixed cost text and a joint named with a
# comma and a quote split rows before. Checked with Python's csv reader, an outside parser.
csvFieldsAgree() {  # csvFieldsAgree FILE DESCRIPTION
  if python3 -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); sys.exit(0 if len(r) > 1 and all(len(x) == len(r[0]) for x in r) else 1)' "$1"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1)); echo "FAIL: $2: rows of $1 do not all have the header's fields"
  fi
}
expect 0 "validate humanoid csv" -- "$BIN" validate --model humanoid --states 1 --csv "$TMP/humanoid.csv"
csvFieldsAgree "$TMP/humanoid.csv" "validate csv with mixed costs"
contains "$TMP/humanoid.csv" '"torque*0.01,zmp:' "validate csv quotes a cost with commas"
sed 's/name="j1"/name="j1,\&quot;odd\&quot;"/; s/<joint name="j1,/<joint name="j1,/' "$FIX/serial_arm.urdf" >"$TMP/odd_names.urdf"
expect 0 "validate odd joint name csv" -- "$BIN" validate --model "$TMP/odd_names.urdf" --states 1 --no-gradients \
  --quantities torque-row --csv "$TMP/odd.csv"
csvFieldsAgree "$TMP/odd.csv" "validate csv with a joint named with a comma and quotes"
# The quantity name quotes the joint name (its quotes doubled: torque-row:"j1,""odd"""), and the CSV field quotes
# that again (every quote doubled once more).
contains "$TMP/odd.csv" '"torque-row:""j1,""""odd"""""""' "validate csv doubles the quotes of a quoted field"
expect 2 "validate: second output unwritable" -- "$BIN" validate --model serial:2 --states 1 --no-gradients \
  --json "$TMP/batch/v.json" --csv "$TMP/batch"
if [ -z "$(ls -A "$TMP/batch")" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: validate left $(ls "$TMP/batch")"; fi
expect 2 "validate: outputs in a directory that cannot be made" -- "$BIN" validate --model serial:2 --states 1 \
  --no-gradients --json "$TMP/batch/made/v.json" --csv "$TMP/plain/v.csv"
if [ -z "$(ls -A "$TMP/batch")" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: validate left the directory it made"; fi

# eval: JSON with the documented keys, for every method; bad quantities and states are input errors.
for method in cmtm fd autodiff; do
  expect 0 "eval $method" -- "$BIN" eval --model "$FIX/serial_arm.urdf" --state "$FIX/states/serial_arm.json" \
    --quantity torque --method "$method" --out "$TMP/eval_$method.json"
  for key in '"model"' '"joints"' '"quantity"' '"method"' '"state"' '"value"' '"d_q"' '"d_dq"' '"d_ddq"' '"rows"'; do
    contains "$TMP/eval_$method.json" "$key" "eval $method key $key"
  done
done
# eval --method cmtm-gen: the generated torques and full Jacobian (compiled at -O1) equal CMTM's to 1e-12.
expect 0 "eval cmtm-gen" -- env CMTM_CODEGEN_CACHE="$TMP/gen-cache-eval" "$BIN" eval --model "$FIX/serial_arm.urdf" \
  --state "$FIX/states/serial_arm.json" --quantity torque --method cmtm-gen --out "$TMP/eval_gen.json"
if python3 - "$TMP/eval_cmtm.json" "$TMP/eval_gen.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
worst = 0.0
for key in ("value", "d_q", "d_dq", "d_ddq"):
    x, y = a[key], b[key]
    flat = lambda v: [e for r in v for e in (r if isinstance(r, list) else [r])]
    x, y = flat(x), flat(y)
    assert len(x) == len(y) and len(x) > 0, key
    scale = max(1.0, max(abs(e) for e in x))
    worst = max(worst, max(abs(p - q) for p, q in zip(x, y)) / scale)
sys.exit(0 if worst < 1e-12 else 1)
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: eval cmtm-gen differs from eval cmtm"; fi
expect 2 "eval cmtm-gen of a link quantity" -- "$BIN" eval -m serial:3 -q link:link2 --method cmtm-gen
expect 0 "eval link frame" -- "$BIN" eval -m humanoid:tangent --seed 3 -q link:l_sole
contains "$TMP/out" '"dx.w.x"' "link row labels"
expect 0 "eval zmp" -- "$BIN" eval -m humanoid --seed 3 -q zmp:0.1 --method autodiff
expect 2 "eval unknown quantity" -- "$BIN" eval -m serial:3 -q torque-col:1
contains "$TMP/err" "unknown quantity 'torque-col:1'" "unknown quantity message"
expect 2 "eval unknown joint" -- "$BIN" eval -m serial:3 -q torque-row:elbow
contains "$TMP/err" "no joint named 'elbow'" "unknown joint message"
expect 2 "eval unknown method" -- "$BIN" eval -m serial:3 -q torque --method guess
expect 2 "eval wrong state size" -- "$BIN" eval -m serial:3 -q torque --state "$FIX/states/serial_arm.json"
contains "$TMP/err" "field 'q': expected 3 values, got 7" "state size message"
expect 2 "eval bad quaternion" -- "$BIN" eval -m spherical:2:tangent -q torque \
  --state "$FIX/states/spherical2_tangent_bad_quaternion.json" --out "$TMP/never.json"
contains "$TMP/err" "quaternion" "bad quaternion message"
absent "$TMP/never.json" "partial eval output"
expect 2 "eval state and seed together" -- "$BIN" eval -m serial:7 -q torque --seed 2 --state "$FIX/states/serial_arm.json"

# validate: passes (exit 0) and writes JSON and CSV.
expect 0 "validate" -- "$BIN" validate -m spherical:3 --states 2 --json "$TMP/v.json" --csv "$TMP/v.csv"
contains "$TMP/out" "PASS" "validate verdict"
contains "$TMP/v.json" '"passed": true' "validate json verdict"
contains "$TMP/v.csv" "model,family,pair,count,max_abs,max_rel,worst_quantity,check" "validate csv header"
expect 0 "validate selection" -- "$BIN" validate -m serial:4 --quantities torque-row link:link4
expect 2 "validate bad selection" -- "$BIN" validate -m serial:4 --quantities nonsense

# grad: every method, JSON keys; bad costs are input errors; suleiman refuses spherical joints.
for method in dgc jacobian fd autodiff; do
  expect 0 "grad $method" -- "$BIN" grad -m humanoid:tangent --seed 4 -c "torque*0.01,zmp:0.05,0,position:l_sole:0,0.1,0" \
    --method "$method" --out "$TMP/grad_$method.json"
  for key in '"cost"' '"value"' '"grad_q"' '"grad_dq"' '"grad_ddq"' '"joints"' '"state"'; do
    contains "$TMP/grad_$method.json" "$key" "grad $method key $key"
  done
done
# grad of a cost of forward dynamics: w.r.t. (q, dq, tau) at the state's torques; DGC equals autodiff and the Jacobian
# route, and finite differences at their accuracy.
for method in dgc jacobian fd autodiff; do
  expect 0 "grad acceleration-fd $method" -- "$BIN" grad -m humanoid:tangent --seed 4 \
    -c "acceleration-fd*0.5,acceleration-fd:r_upper_arm_joint*3" --method "$method" --out "$TMP/grad_fd_$method.json"
  for key in '"grad_tau"' '"tau"' '"grad_q"' '"value"'; do
    contains "$TMP/grad_fd_$method.json" "$key" "grad acceleration-fd $method key $key"
  done
done
if python3 - "$TMP"/grad_fd_{dgc,jacobian,autodiff,fd}.json <<'PY'
import json, sys
dgc, *others = [json.load(open(f)) for f in sys.argv[1:]]
for other, tol in zip(others, (1e-10, 1e-9, 1e-5)):
    g = [x for k in ("grad_q", "grad_dq", "grad_tau") for x in dgc[k]]
    h = [x for k in ("grad_q", "grad_dq", "grad_tau") for x in other[k]]
    scale = max(1.0, max(abs(x) for x in h))
    assert max(abs(a - b) for a, b in zip(g, h)) <= tol * scale, (other["method"], tol)
    assert abs(dgc["value"] - other["value"]) <= tol * max(1.0, abs(other["value"]))
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: grad acceleration-fd routes disagree"; fi
# grad --hessian: ours (forward over reverse) equals forward-over-forward autodiff and second differences at their
# accuracy, symmetric; refused for a method without one, a cost of forward dynamics and past the size bound (exit 2).
for method in dgc autodiff fd; do
  expect 0 "grad --hessian $method" -- "$BIN" grad -m humanoid:tangent --seed 4 --hessian \
    -c "torque*0.01,zmp:0.05,0,position:l_sole:0,0.1,0" --method "$method" --out "$TMP/hessian_$method.json"
done
if python3 - "$TMP"/hessian_{dgc,autodiff,fd}.json <<'PY'
import json, sys
ours, *others = [json.load(open(f)) for f in sys.argv[1:]]
H = ours["hessian"]
n = len(H)
assert n == 3 * len(ours["grad_q"]) and all(len(r) == n for r in H)
assert all(H[i][j] == H[j][i] for i in range(n) for j in range(n))
for other, tol in zip(others, (1e-9, 1e-5)):
    G = other["hessian"]
    scale = max(1.0, max(abs(x) for r in G for x in r))
    assert max(abs(a - b) for r, s in zip(H, G) for a, b in zip(r, s)) <= tol * scale, (other["method"], tol)
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: grad --hessian routes disagree"; fi
expect 2 "grad --hessian without a Hessian" -- "$BIN" grad -m serial:3 -c torque --hessian --method jacobian-route \
  --out "$TMP/hessian_refused.json"
absent "$TMP/hessian_refused.json" "grad --hessian refused"
expect 2 "grad --hessian of acceleration-fd" -- "$BIN" grad -m serial:3 -c acceleration-fd --hessian
expect 2 "grad --hessian past the bound" -- "$BIN" grad -m serial:101 -c torque --hessian --method autodiff
# eval --states: a batch from a CSV (a header, a comment) equals one eval per state, bitwise through JSON; every
# (state, quantity) pair of both quantities; --states excludes --seed.
for k in 1 2 3; do
  for quantity in torque torque-row:r_upper_arm_joint; do
    expect 0 "eval state $k $quantity" -- "$BIN" eval -m humanoid:tangent --seed "$k" -q "$quantity" \
      --out "$TMP/single_${k}_${quantity%%:*}.json"
  done
done
python3 - "$TMP" <<'PY'
import json, sys
tmp = sys.argv[1]
with open(f"{tmp}/states.csv", "w") as f:
    f.write("q...,dq...,ddq...\n# three states of humanoid:tangent\n")
    for k in (1, 2, 3):
        s = json.load(open(f"{tmp}/single_{k}_torque.json"))["state"]
        f.write(",".join(repr(x) for x in s["q"] + s["dq"] + s["ddq"]) + "\n")
PY
for quantity in torque torque-row:r_upper_arm_joint; do
  expect 0 "eval --states $quantity" -- "$BIN" eval -m humanoid:tangent --states "$TMP/states.csv" -q "$quantity" \
    --threads 2 --out "$TMP/batch_${quantity%%:*}.json"
  if python3 - "$TMP" "${quantity%%:*}" <<'PY'
import json, sys
tmp, q = sys.argv[1], sys.argv[2]
batch = json.load(open(f"{tmp}/batch_{q}.json"))
assert batch["states"] == 3 and batch["threads"] == 2
for b, k in enumerate((1, 2, 3)):
    single = json.load(open(f"{tmp}/single_{k}_{q}.json"))
    assert batch["rows"] == single["rows"]
    for key in ("d_q", "d_dq", "d_ddq"):
        assert batch[key][b] == single[key], (k, key)
    assert max(abs(a - c) for a, c in zip(batch["values"][b], single["value"])) <= 1e-12 * max(1.0, max(map(abs, single["value"])))
PY
  then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: eval --states $quantity differs from single evals"; fi
done
expect 2 "eval --states excludes --seed" -- "$BIN" eval -m humanoid:tangent --states "$TMP/states.csv" --seed 2 -q torque
expect 2 "grad unknown term" -- "$BIN" grad -m serial:3 -c "torque,snap"
contains "$TMP/err" "unknown cost term 'snap'" "unknown cost message"
expect 2 "grad unknown method" -- "$BIN" grad -m serial:3 -c torque --method newton
expect 0 "eval suleiman" -- "$BIN" eval -m "$FIX/serial_arm.urdf" -q torque-row:j1 --method suleiman
expect 2 "suleiman refuses spherical" -- "$BIN" eval -m spherical:2 -q torque --method suleiman
contains "$TMP/err" "supports revolute, prismatic and fixed joints only" "suleiman message"

# scale: a tiny run writes the three files; bad sizes and figures are usage errors.
expect 0 "scale tiny" -- "$BIN" scale --figure 3 --n 5,10 --methods cmtm-row,suleiman-row --repetitions 1 \
  --min-time 0.001 --out "$TMP/scale"
for f in scale.json scale.csv summary.md; do
  if [ -s "$TMP/scale/$f" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: scale wrote no $f"; fi
done
contains "$TMP/scale/scale.csv" "figure,method,model,n,median_ns,min_ns,max_ns,stddev_ns,iterations,repetitions,max_rel_err" "scale csv header"
contains "$TMP/scale/scale.csv" "3,suleiman-row,serial:10,10," "scale csv row"
contains "$TMP/scale/scale.json" '"benchmarks"' "Google Benchmark JSON"
expect 2 "scale bad sizes" -- "$BIN" scale --n 5:1:x2 --out "$TMP/scale2"
expect 2 "scale bad figure" -- "$BIN" scale --figure 9 --out "$TMP/scale2"
# Fig. 8 (second order) is its own figure, not part of all: the product is checked against the contracted Hessian.
expect 0 "scale figure 8" -- "$BIN" scale --figure 8 --n 5 --methods cmtm-hvp,cmtm-torque-hessian --repetitions 1 \
  --min-time 0.001 --out "$TMP/scale8"
contains "$TMP/scale8/scale.csv" "8,cmtm-hvp,serial:5,5," "scale figure 8 csv row"
contains "$TMP/scale8/scale.csv" "8,cmtm-torque-hessian,serial:5,5," "scale figure 8 contracted Hessian row"
expect 2 "scale bad method" -- "$BIN" scale --methods magic --out "$TMP/scale2"

# optimize: the small scenario converges (exit 0) and writes its files; --compare runs both routes; bad scenarios
# are input errors that name the field and leave no output directory behind.
expect 0 "optimize small" -- "$BIN" optimize -s "$FIX/scenarios/small-arm.json" -q --out "$TMP/opt"
contains "$TMP/out" "FEASIBLE" "optimize summary"
for f in summary.json trajectory.csv links.csv control_points.csv iterations.csv; do
  if [ -s "$TMP/opt/$f" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: optimize wrote no $f"; fi
done
contains "$TMP/opt/trajectory.csv" "t,q:link1_joint.x" "trajectory csv header"
contains "$TMP/opt/summary.json" '"feasible": true' "optimize summary json"
# simulate: the optimized small-arm motion played in MuJoCo (when the build has the peer) has no contacts (exit 0).
if "$BIN" simulate -s "$FIX/scenarios/small-arm.json" -c "$TMP/opt/control_points.csv" --out "$TMP/sim" > "$TMP/out" 2> "$TMP/err"; then
  passed=$((passed + 1))
  contains "$TMP/sim/summary.json" '"steps_with_contacts": 0' "simulate: no contacts with feed-forward + PD"
  contains "$TMP/sim/tracking.csv" "t,tracking_pd,tracking_ff" "simulate: tracking csv header"
elif grep -q "no MuJoCo peer" "$TMP/err"; then
  echo "skip: simulate (this build has no MuJoCo peer)"
else
  failed=$((failed + 1)); echo "FAIL: simulate small-arm"; cat "$TMP/err"
fi
# ... and the committed humanoid identification motion stays up on one foot (exit 0; joint-pd alone falls: exit 1).
if "$BIN" simulate -s "$FIX/scenarios/humanoid-pe.json" -c "$FIX/../results/identification/control_points.csv" \
     --out "$TMP/hsim" > "$TMP/out" 2> "$TMP/err"; then
  passed=$((passed + 1))
  contains "$TMP/hsim/summary.json" '"stays_up": true' "simulate: the humanoid stays up"
  expect 1 "simulate: joint PD alone falls" -- "$BIN" simulate -s "$FIX/scenarios/humanoid-pe.json" \
    -c "$FIX/../results/identification/control_points.csv" --controller joint-pd
elif grep -q "no MuJoCo peer" "$TMP/err"; then
  echo "skip: simulate humanoid (this build has no MuJoCo peer)"
else
  failed=$((failed + 1)); echo "FAIL: simulate humanoid-pe"; cat "$TMP/out" "$TMP/err"
fi
expect 1 "optimize progress (5 iterations: not yet feasible)" -- "$BIN" optimize -s "$FIX/scenarios/small-arm.json" --max-iterations 5
contains "$TMP/out" "[dgc]     1     5" "per-iteration progress line"
expect 0 "optimize compare" -- "$BIN" optimize -s "$FIX/scenarios/small-arm.json" -q --compare --gradient jacobian
contains "$TMP/out" "jacobian / dgc: total time" "compare ratio line"
# --codegen: the generated route against DGC (gcc -O1 and a fresh cache, 5 iterations: exit 1, not yet feasible, for
# the test's time), the side-by-side timing in the output and summary.json; over the size cap it falls back to DGC
# with a message.
expect 1 "optimize codegen compare" -- env CMTM_CODEGEN_FLAGS=-O1 CMTM_CODEGEN_CACHE="$TMP/gen-cache" "$BIN" optimize \
  -s "$FIX/scenarios/small-arm.json" -q --codegen --compare --max-iterations 5 --out "$TMP/opt-gen"
contains "$TMP/out" "generated / dgc: total time" "codegen compare ratio line"
contains "$TMP/out" "generated / dgc, one gradient evaluation on 1 thread" "codegen side-by-side timing"
contains "$TMP/opt-gen/summary.json" '"timing_1_thread"' "codegen timing in summary.json"
expect 1 "optimize codegen over the cap falls back" -- env CMTM_CODEGEN_MAX_MB=0.0001 CMTM_CODEGEN_CACHE="$TMP/gen-cache2" \
  "$BIN" optimize -s "$FIX/scenarios/small-arm.json" -q --codegen --max-iterations 5
contains "$TMP/out" "the dgc route runs instead" "codegen fallback message"
# identify --codegen: the generated jet-seed-vjp against DGC (3 iterations: exit 1, not yet feasible), the timing in the
# output and summary.json. A missing compiler is an error naming it (exit 2, no output directory), for both commands.
expect 1 "identify codegen compare" -- env CMTM_CODEGEN_FLAGS=-O1 CMTM_CODEGEN_CACHE="$TMP/gen-cache" "$BIN" identify \
  -s "$FIX/scenarios/humanoid-pe.json" -q --codegen --compare --max-iterations 3 --out "$TMP/id-gen"
contains "$TMP/out" "codegen jet-seed-vjp: generated in" "identify codegen set-up line"
contains "$TMP/out" "generated / dgc, one gradient evaluation on 1 thread" "identify codegen side-by-side timing"
contains "$TMP/id-gen/summary.json" '"per_gradient_ratio_generated_over_dgc"' "identify codegen compare in summary.json"
# identify --starts: every start in starts.csv (seeds from --seed), the best one kept, the noise statistics in
# summary.json; with --compare it is refused before any work.
expect 1 "identify starts" -- "$BIN" identify -s "$FIX/scenarios/humanoid-pe.json" -q --starts 2 --seed 3 \
  --max-iterations 3 --noise-seeds 4 --out "$TMP/id-starts"
contains "$TMP/id-starts/starts.csv" "start,seed,initial_kappa,kappa,feasible" "identify starts.csv header"
contains "$TMP/id-starts/starts.csv" "1,4," "identify second start's seed"
contains "$TMP/id-starts/summary.json" '"best_start"' "identify starts in summary.json"
contains "$TMP/id-starts/summary.json" '"seeds": 4' "identify noise statistics in summary.json"
contains "$TMP/out" "[2/2] start 1 (seed 4)" "identify progress per start"
expect 2 "identify starts with compare" -- "$BIN" identify -s "$FIX/scenarios/humanoid-pe.json" -q --starts 2 --compare \
  --out "$TMP/id-starts-compare"
contains "$TMP/err" "drop --compare or --starts" "identify starts with compare says why"
absent "$TMP/id-starts-compare" "identify starts with compare"
expect 2 "identify zero starts" -- "$BIN" identify -s "$FIX/scenarios/humanoid-pe.json" --starts 0
no_compiler() {  # no_compiler SUBCOMMAND SCENARIO
  expect 2 "$1 codegen without a compiler" -- env CMTM_CODEGEN_CC=/nonexistent/cc CMTM_CODEGEN_CACHE="$TMP/gen-none" \
    "$BIN" "$1" -s "$2" -q --codegen --max-iterations 3 --out "$TMP/no-cc"
  contains "$TMP/err" "cannot run the compiler '/nonexistent/cc'" "$1 codegen names the missing compiler"
  absent "$TMP/no-cc" "$1 codegen without a compiler"
}
no_compiler optimize "$FIX/scenarios/small-arm.json"
no_compiler identify "$FIX/scenarios/humanoid-pe.json"
expect 1 "optimize not converged is exit 1" -- "$BIN" optimize -s "$FIX/scenarios/small-arm.json" -q --max-iterations 3
contains "$TMP/out" "NOT FEASIBLE" "infeasible summary"
expect 2 "optimize bad route" -- "$BIN" optimize -s "$FIX/scenarios/small-arm.json" --gradient fd
expect 2 "optimize missing scenario" -- "$BIN" optimize -s "$TMP/none.json"
sed 's/"radius": 0.08/"radius": -1/' "$FIX/scenarios/small-arm.json" > "$TMP/bad-scenario.json"
expect 2 "optimize bad radius" -- "$BIN" optimize -s "$TMP/bad-scenario.json" --out "$TMP/opt-bad"
contains "$TMP/err" "obstacles[0].shapes[0].radius" "bad scenario names the field"
absent "$TMP/opt-bad" "bad scenario"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
