#!/usr/bin/env bash
# The main job: installs what is missing, builds, then validates every analytic Jacobian against autodiff and
# finite differences on every built-in model and fixture, and writes the results to results/validation/.
# (The scaling benchmarks join this job as `cmtm-bench report` once they exist.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p build
bash scripts/build.sh > build/build.log 2>&1 || { cat build/build.log; exit 1; }
BIN=build/cli/cmtm-bench
OUT=results/validation
mkdir -p "$OUT"
status=0
for model in serial:7 serial:30 tree:12 tree:12:tangent spherical:5 spherical:5:tangent humanoid humanoid:tangent \
             fixtures/serial_arm.urdf fixtures/branching_tree.urdf fixtures/floating_quadruped.urdf; do
  name=$(basename "$model" | tr ':.' '__')
  "$BIN" info "$model" | head -1
  "$BIN" validate --model "$model" --states 3 --json "$OUT/$name.json" --csv "$OUT/$name.csv" || status=1
  echo
done
exit $status
