#!/usr/bin/env bash
# scripts/check_docs.py must pass on a copy of the tree's docs and library, and fail, naming the cause, on each
# planted defect: a docs/theory.md section that does not exist, an issue number in a comment, an include across the
# layer table of docs/architecture.md. Usage: check_docs_test.sh SOURCE_DIR [PYTHON]
set -u
SRC=$1
PYTHON=${2:-python3}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$TMP/docs" "$TMP/scripts"
cp "$SRC/docs/theory.md" "$SRC/docs/architecture.md" "$TMP/docs/"
cp "$SRC/scripts/check_docs.py" "$TMP/scripts/"
cp -r "$SRC/lib" "$TMP/lib"
passed=0 failed=0
check() {  # check NAME EXPECTED_EXIT EXPECTED_TEXT
  out=$("$PYTHON" "$TMP/scripts/check_docs.py" "$TMP" 2>&1)
  rc=$?
  if [ "$rc" -eq "$2" ] && grep -qF -- "$3" <<<"$out"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $1: exit $rc (expected $2), output:"
    echo "$out" | tail -5
  fi
}
check "clean copy" 0 "check_docs: 0 finding(s)"
# The planted texts are put together at run time, so that this file itself holds none of them.
missing=42.1 word=issue
echo "// The torque row of docs/theory.md §5.4 and the jets of docs/theory.md §$missing." >"$TMP/lib/src/core/planted.cpp"
check "bad theory section" 1 "docs/theory.md has no section 42.1"
echo "// Fixed in $word 7." >"$TMP/lib/src/core/planted.cpp"
check "issue number" 1 "cites an issue number ('$word 7')"
rm "$TMP/lib/src/core/planted.cpp"
echo '#include "cmtm/motion/scenario.hpp"' >"$TMP/lib/src/spatial/planted.cpp"
check "layer crossing" 1 "layer 'spatial' includes 'motion/'"
rm "$TMP/lib/src/spatial/planted.cpp"
check "clean again" 0 "check_docs: 0 finding(s)"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
