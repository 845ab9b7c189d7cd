#!/usr/bin/env bash
# The main job: installs what is missing, builds, then describes every built-in model and fixture.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p build && bash scripts/build.sh > build/build.log 2>&1 || { cat build/build.log; exit 1; }
BIN=build/cli/cmtm-bench
for model in serial:7 spherical:5 humanoid tree:12 fixtures/serial_arm.urdf fixtures/branching_tree.urdf \
             fixtures/floating_quadruped.urdf; do
  "$BIN" info "$model"
  echo
done
