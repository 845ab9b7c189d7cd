#!/usr/bin/env bash
# The sanitizer build: the whole library, command line, test suite and the libFuzzer harnesses with clang-14,
# AddressSanitizer + UndefinedBehaviorSanitizer (with float-cast-overflow), in build-sanitize/. Runs every test,
# replays the fuzzing regression inputs (fixtures/fuzz/) and the seed corpora, then fuzzes each harness for
# FUZZ_SECONDS (default 10) seconds. Any sanitizer report, leak (but tests/sanitizers/lsan.supp), crash or
# non-cmtm exception fails it. scripts/test.sh runs it after the normal suite.
#   FUZZ_SECONDS=600 bash scripts/sanitize.sh   # the long fuzzing run; new findings are copied to fixtures/fuzz/
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS=${FUZZ_SECONDS:-10}
bash scripts/setup.sh --sanitizers
start=$(date +%s)
# -O1: the sanitizers' usual setting (fast enough to run, readable reports); no Pinocchio (a prebuilt wheel that
# is not instrumented), no install test (an external gcc project cannot link instrumented libraries).
cmake -S . -B build-sanitize -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE= \
  -DCMAKE_CXX_FLAGS="-O1 -g1" -DCMTM_SANITIZE=address,undefined,float-cast-overflow -DCMTM_FUZZ=ON \
  -DCMTM_WITH_PINOCCHIO=OFF -DCMTM_WITH_MUJOCO=OFF -DCMTM_WITH_CASADI=OFF -DCMTM_BUILD_BENCH=OFF -DCMTM_BUILD_INSTALL_TEST=OFF >/dev/null
cmake --build build-sanitize -j "$(nproc)"
echo "sanitize: build $(( $(date +%s) - start )) s"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
start=$(date +%s)
# The CLI fuzzer (ctest cli.fuzz) runs fewer executions here, and every hang bound of the CLI tests (the corpus, the
# fuzzer, cli_test.sh, gates_test.sh) is 5 times longer: a sanitized command starts and runs 10-20 times slower.
# The tests' finite-difference sweeps check fewer coordinates (test_support.hpp's kSanitized).
(cd build-sanitize && CLI_FUZZ_EXECUTIONS=400 CMTM_TIMEOUT_SCALE=5 ctest --output-on-failure -j "$(nproc)")
echo "sanitize: tests $(( $(date +%s) - start )) s"

start=$(date +%s)
bash fuzz/run.sh build-sanitize/fuzz "$FUZZ_SECONDS"
echo "sanitize: fuzzing $(( $(date +%s) - start )) s"
