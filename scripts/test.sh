#!/usr/bin/env bash
# Installs what is missing, builds, runs the whole test suite, then the regression gate (cmtm-bench check --quick
# against results/baseline.json) and the instruction-count gate (scripts/instruction_gate.py), then the sanitizer
# build and its fuzzing replay (scripts/sanitize.sh). This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
# --peers: Pinocchio, example-robot-data, MuJoCo and CasADi into .venv; the build then requires them
# (CMTM_WITH_PINOCCHIO=ON, CMTM_WITH_MUJOCO=ON, CMTM_WITH_CASADI=ON), so a failed peer install fails CI loudly instead of skipping the peer tests.
start=$(date +%s)
# The sanitizer stage's packages in the same apt run (one apt-get update instead of two).
sanitizer_packages=()
if [ "${SANITIZE:-1}" != 0 ]; then sanitizer_packages=(--sanitizers); fi
bash scripts/setup.sh --peers "${sanitizer_packages[@]}"
echo "setup: $(( $(date +%s) - start )) s"
start=$(date +%s)
bash scripts/build.sh -DCMTM_WITH_PINOCCHIO=ON -DCMTM_WITH_MUJOCO=ON -DCMTM_WITH_CASADI=ON -DCMTM_PYTHON=ON -DPython_EXECUTABLE="$PWD/.venv/bin/python"
echo "build: $(( $(date +%s) - start )) s"
start=$(date +%s)
(cd build && ctest --output-on-failure -j "$(nproc)")
echo "tests: $(( $(date +%s) - start )) s"
start=$(date +%s)
build/cli/cmtm-bench check --quick --baseline results/baseline.json
echo "check: $(( $(date +%s) - start )) s"
# The instruction-count gate (callgrind): our passes' instructions per evaluation against
# results/instruction_counts.json at +-3 %, deterministic where the wall-clock gate above is not.
start=$(date +%s)
python3 scripts/instruction_gate.py
echo "instruction gate: $(( $(date +%s) - start )) s"
# The sanitizer build (clang, ASan + UBSan): the whole suite again, the fuzzing regressions and 10 s of fuzzing
# per reader. SANITIZE=0 skips it (a quick local run); CI always runs it.
if [ "${SANITIZE:-1}" != 0 ]; then
  start=$(date +%s)
  bash scripts/sanitize.sh
  echo "sanitize: $(( $(date +%s) - start )) s in all"
fi
