#!/usr/bin/env bash
# Runs the hostile-input corpus fixtures/bad/cases.tsv (its header says the format): every case must end within
# 60 s times CMTM_TIMEOUT_SCALE (default 1; standard input: /dev/null) with its exit code (never a signal), print its message fragment, leave {out} empty
# when it fails, leave no temporary file, and write no nan, inf or
# JSON null when it succeeds (but a root link's parent); every file of fixtures/bad/ must be used by a case.
# Usage: bad_input_test.sh path/to/cmtm-bench path/to/fixtures
# The bound tells a hang from work. Every hang bound of the CLI tests (this one, cli_test.sh, gates_test.sh and
# fuzz/cli_fuzz.py) is scaled by CMTM_TIMEOUT_SCALE, which scripts/sanitize.sh sets to 5: a sanitized command runs
# 10-20x slower (the 20000-link chain's info: 1 s here, 20 s sanitized on an idle machine, over 60 s on a loaded CI
# runner).
set -u
LIMIT=$(( 60 * ${CMTM_TIMEOUT_SCALE:-1} ))
BIN=$(realpath "$1")
FIX=$(realpath "$2")
BAD="$FIX/bad"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
GEN="$TMP/gen"
mkdir -p "$GEN"

# Generated inputs, too large to commit: XML nested 50001 deep (tinyxml's recursion crashed on it), a 5000-link
# URDF chain and a 20000-link JSON chain (the recursive tree builder overflowed the stack on such chains).
python3 - "$GEN" <<'PY'
import json, sys
gen = sys.argv[1]
n = 50000
open(f"{gen}/deep_nesting.urdf", "w").write('<robot name="deep">' + "<a>" * n + "</a>" * n + '<link name="l"/></robot>\n')
I = '<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
parts = ['<robot name="chain">', f'<link name="l0">{I}</link>']
for k in range(1, 5001):
    parts.append(f'<link name="l{k}">{I}</link><joint name="j{k}" type="continuous"><parent link="l{k-1}"/>'
                 f'<child link="l{k}"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/></joint>')
parts.append("</robot>")
open(f"{gen}/long_chain.urdf", "w").write("\n".join(parts) + "\n")
inertial = {"mass": 1, "com": [0, 0, 0.05], "inertia": [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]}
links = [{"name": "l0", "parent": None, "joint": {"name": "root_joint", "type": "fixed"}, "inertial": inertial}]
for k in range(1, 20001):
    links.append({"name": f"l{k}", "parent": f"l{k-1}", "inertial": inertial,
                  "joint": {"name": f"j{k}", "type": "revolute", "axis": [0, 1, 0], "origin": {"xyz": [0, 0, 0.1]}}})
json.dump({"format": "cmtm-model", "version": 1, "name": "chain", "links": links}, open(f"{gen}/long_chain.json", "w"))
# The depth pre-scan's blind spots: nesting hidden inside a processing instruction (tinyxml ends an unknown "<?" node
# at its first '>'), a comment and a CDATA section that do end where XML says, and nesting behind character references.
open(f"{gen}/deep_in_pi.urdf", "w").write('<robot name="d"><?p > ' + "<a>" * n + "</a>" * n + ' ?><link name="l"/></robot>\n')
open(f"{gen}/deep_after_comment.urdf", "w").write('<robot name="d"><!-- > -->' + "<a>" * n + "</a>" * n + '<link name="l"/></robot>\n')
open(f"{gen}/deep_in_doctype.urdf", "w").write('<!DOCTYPE r [ <!ENTITY e "x"> ]>' + '<robot name="d">' + "<a>" * n + "</a>" * n + '<link name="l"/></robot>\n')
PY
# Inputs that are not regular files: a FIFO nobody writes (reading it blocked forever), a link to a device, and a
# 2 GiB sparse file (read whole before).
mkfifo "$GEN/fifo.json" "$GEN/fifo.urdf"
ln -s /dev/urandom "$GEN/urandom.urdf"
truncate -s 2G "$GEN/sparse.urdf"

passed=0
failed=0
cases=0
declare -A per_reader
fail() { failed=$((failed + 1)); echo "FAIL: case $cases ($1): $2"; }

# A case of a peer's method, reader "READER@PEER", runs as written when this build has the peer; without it, the
# same command must fail with exit 2 naming the missing peer (the registry's message).
declare -A have_peer
hasPeer() {
  [ -n "${have_peer[$1]+x}" ] || { "$BIN" methods | grep -q "^peer $1 " && have_peer[$1]=1 || have_peer[$1]=0; }
  [ "${have_peer[$1]}" = 1 ]
}

while IFS=$'\t' read -r reader code fragment args; do
  case "$reader" in '' | '#'*) continue ;; esac
  if [[ "$reader" == *@* ]]; then
    peer=${reader#*@}
    reader=${reader%@*}
    if ! hasPeer "$peer"; then code=2 fragment="$peer: not in this build"; fi
  fi
  cases=$((cases + 1))
  per_reader[$reader]=$(( ${per_reader[$reader]:-0} + 1 ))
  out="$TMP/out$cases"
  mkdir -p "$out"
  args=${args//\{bad\}/$BAD}
  args=${args//\{fix\}/$FIX}
  args=${args//\{gen\}/$GEN}
  args=${args//\{out\}/$out}
  read -ra argv <<<"$args"
  for k in "${!argv[@]}"; do [ "${argv[$k]}" = "''" ] && argv[$k]=""; done
  (cd "$TMP" && timeout "$LIMIT" "$BIN" "${argv[@]}") </dev/null >"$TMP/stdout" 2>"$TMP/stderr"
  rc=$?
  what="$reader: cmtm-bench $args"
  if [ "$rc" -eq 124 ]; then fail "$what" "did not finish within $LIMIT s"; continue; fi
  if [ "$rc" -ge 128 ]; then fail "$what" "killed by signal $((rc - 128))"; continue; fi
  if [ "$rc" -ne "$code" ]; then
    fail "$what" "exit $rc, expected $code"
    sed 's/^/  stderr: /' "$TMP/stderr" | head -3
    continue
  fi
  where="$TMP/stderr"
  [ "$code" -eq 0 ] && where="$TMP/stdout"
  if ! grep -qF -- "$fragment" "$where"; then
    fail "$what" "'$fragment' not in its output"
    sed 's/^/  got: /' "$where" | head -3
    continue
  fi
  if [ "$code" -ne 0 ] && [ -n "$(ls -A "$out")" ]; then fail "$what" "left $(ls -A "$out" | tr '\n' ' ')"; continue; fi
  if [ "$code" -eq 0 ] && grep -v '"parent": null' "$TMP/stdout" | grep -q 'null'; then fail "$what" "wrote a JSON null"; continue; fi
  if [ "$code" -eq 0 ] && grep -v '"' "$TMP/stdout" | grep -qiwE -- '-?(nan|inf)'; then fail "$what" "wrote nan or inf"; continue; fi
  leftover=$(cd "$TMP" && find . -name '*.tmp.*' | head -3)
  if [ -n "$leftover" ]; then fail "$what" "left temporary files $leftover"; find "$TMP" -name '*.tmp.*' -delete; continue; fi
  passed=$((passed + 1))
done <"$BAD/cases.tsv"

# Every corpus file is used by some case (a file nobody runs tests nothing).
for f in "$BAD"/*; do
  name=$(basename "$f")
  [ "$name" = cases.tsv ] && continue
  if grep -qF "{bad}/$name" "$BAD/cases.tsv"; then passed=$((passed + 1)); else fail "corpus" "$name is used by no case"; fi
done

summary=""
for r in "${!per_reader[@]}"; do summary+="$r ${per_reader[$r]}, "; done
echo "$cases cases (${summary%, }): $passed checks passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$cases" -ge 60 ]
