#!/usr/bin/env bash
# The CLI fuzzer's CI step (ctest cli.fuzz): replays the kept findings of fixtures/fuzz/cli/, then a short fixed-seed
# run (CLI_FUZZ_EXECUTIONS, default 1500: about half a minute here). The long run: cli_fuzz.py BIN FIXTURES --seconds 1800.
# Usage: cli_fuzz_ci.sh path/to/cmtm-bench path/to/fixtures
set -uo pipefail
HERE=$(dirname "$0")
python3 "$HERE/cli_fuzz.py" "$1" "$2" --replay "$2/fuzz/cli" || exit 1
FINDINGS=$(mktemp -d)
trap 'rm -rf "$FINDINGS"' EXIT
python3 "$HERE/cli_fuzz.py" "$1" "$2" --seed 1 --executions "${CLI_FUZZ_EXECUTIONS:-1500}" --findings "$FINDINGS" | grep -v '^\.\.\.'
status=${PIPESTATUS[0]}
# A finding's directory holds its command line and inputs: shown here, since the temporary directory goes away.
[ "$status" -eq 0 ] || for f in "$FINDINGS"/*/finding.json; do cat "$f"; done
exit "$status"
