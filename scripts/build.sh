#!/usr/bin/env bash
# Configures and builds cmtm-bench in ./build (Release). Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache when present (setup.sh installs it): setup.sh's pip build of the Python module compiled the library's sources
# with these flags already (a fresh clone's build: 563 s -> 369 s here), and re-runs after a branch switch recompile
# little.
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@"
cmake --build build -j "$(nproc)"
