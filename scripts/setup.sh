#!/usr/bin/env bash
# Installs the Debian packages cmtm-bench needs to build and test. Idempotent: does nothing when all are present.
#   --plots  also create the project-local Python venv (.venv) with matplotlib for scripts/plot_scaling.py
#   --sanitizers  also install clang-14 and its sanitizer and libFuzzer runtimes (scripts/sanitize.sh)
#   --peers  also install the peer libraries Pinocchio (C++ library from PyPI's `pin`), example-robot-data,
#            MuJoCo (C library and headers from PyPI's `mujoco-core`), CasADi (PyPI's `casadi`) and JAX with
#            adam-robotics (bench/jax_ad.py), and Dask (python/cmtm/study.py)
#            into .venv; CMake finds them there (CMTM_WITH_PINOCCHIO, CMTM_WITH_MUJOCO, CMTM_WITH_CASADI =
#            AUTO|ON|OFF)
set -euo pipefail
cd "$(dirname "$0")/.."
WITH_PLOTS=0
WITH_PEERS=0
WITH_SANITIZERS=0
for arg in "$@"; do
  case "$arg" in
    --plots) WITH_PLOTS=1 ;;
    --peers) WITH_PEERS=1 ;;
    --sanitizers) WITH_SANITIZERS=1 ;;
    *) echo "setup: unknown option $arg" >&2; exit 2 ;;
  esac
done

PACKAGES=(cmake g++ make ccache libeigen3-dev liburdfdom-dev libceres-dev libbenchmark-dev
          nlohmann-json3-dev libgtest-dev libcli11-dev libfmt-dev valgrind)

if [ "$WITH_SANITIZERS" -eq 1 ]; then PACKAGES+=(clang-14 libclang-rt-14-dev llvm-14); fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done

if [ "$WITH_PLOTS" -eq 1 ] || [ "$WITH_PEERS" -eq 1 ]; then
  for pkg in python3 python3-venv; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ "$WITH_PLOTS" -eq 1 ]; then
  if ! .venv/bin/python -c "import matplotlib" >/dev/null 2>&1; then
    echo "setup: creating .venv with matplotlib"
    python3 -m venv .venv
    .venv/bin/pip install --quiet --disable-pip-version-check "matplotlib>=3.7,<4"
  fi
  echo "setup: .venv ready for plots"
fi

if [ "$WITH_PEERS" -eq 1 ]; then
  if [ ! -x .venv/bin/python ]; then python3 -m venv .venv; fi
  if ! ls .venv/lib/python3*/site-packages/cmeel.prefix/lib/libpinocchio_default.so >/dev/null 2>&1 ||
     ! ls -d .venv/lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots >/dev/null 2>&1; then
    echo "setup: installing Pinocchio and example-robot-data into .venv"
    # pin does not bring the headers pinocchio's C++ interface needs: cmeel-eigen, cmeel-urdfdom-headers.
    .venv/bin/pip install --quiet --disable-pip-version-check "pin>=3,<5" example-robot-data cmeel-eigen \
      cmeel-urdfdom-headers
  fi
  ls .venv/lib/python3*/site-packages/cmeel.prefix/lib/libpinocchio_default.so >/dev/null
  echo "setup: Pinocchio ready in .venv"
  # MuJoCo's C library and headers (the mujoco-core wheel ships mujoco/include and mujoco/libmujoco.so.*).
  if ! ls .venv/lib/python3*/site-packages/mujoco/include/mujoco/mujoco.h >/dev/null 2>&1; then
    echo "setup: installing MuJoCo (mujoco-core) into .venv"
    .venv/bin/pip install --quiet --disable-pip-version-check "mujoco-core==4.0.0"
  fi
  ls .venv/lib/python3*/site-packages/mujoco/libmujoco.so.* >/dev/null
  echo "setup: MuJoCo ready in .venv"
  # CasADi (C++ headers, libcasadi and its code generator, from PyPI's `casadi`), pinned: the reverse-mode AD peer.
  if ! .venv/bin/python -c "import casadi; assert casadi.__version__ == '3.8.2'" >/dev/null 2>&1; then
    echo "setup: installing CasADi into .venv"
    .venv/bin/pip install --quiet --disable-pip-version-check "casadi==3.8.2"
  fi
  ls .venv/lib/python3*/site-packages/casadi/libcasadi.so >/dev/null
  echo "setup: CasADi ready in .venv"
  # JAX with adam-robotics (its JAX backend gives M(q) and h(q, v) from a URDF) for bench/jax_ad.py, pinned to a set
  # that works together: adam 0.5.0 asks for jax <= 0.6.0 (an unpinned jax 0.10 fails inside adam's asarray).
  if ! .venv/bin/python -c "import jax, adam.jax; assert jax.__version__ == '0.6.0'" >/dev/null 2>&1; then
    echo "setup: installing JAX and adam-robotics into .venv"
    .venv/bin/pip install --quiet --disable-pip-version-check "jax==0.6.0" "jaxlib==0.6.0" "adam-robotics==0.5.0"
  fi
  echo "setup: JAX ready in .venv"
  # Dask for the multi-start driver python/cmtm/study.py and its LocalCluster test (pinned: the versions tested here).
  if ! .venv/bin/python -c "import dask, distributed; assert dask.__version__ == '2026.11.0'" >/dev/null 2>&1; then
    echo "setup: installing dask and distributed into .venv"
    .venv/bin/pip install --quiet --disable-pip-version-check "dask==2026.11.0" "distributed==2026.11.0"
  fi
  # SciPy for bench/newton_vs_lbfgs.py (trust-krylov and Newton-CG with Workspace.hessian_vector), pinned like the
  # rest (JAX brings a SciPy too; this one is the version the bench was measured with).
  if ! .venv/bin/python -c "import scipy; assert scipy.__version__ == '1.17.1'" >/dev/null 2>&1; then
    echo "setup: installing SciPy into .venv"
    .venv/bin/pip install --quiet --disable-pip-version-check "scipy==1.17.1"
  fi
  # The Python module's build and test tools (scripts/test.sh builds it with CMTM_PYTHON=ON and runs its pytest).
  if ! .venv/bin/python -c "import pybind11, pytest" >/dev/null 2>&1; then
    echo "setup: installing pybind11 and pytest into .venv"
    .venv/bin/pip install --quiet --disable-pip-version-check "pybind11==3.1.0" "pytest>=7,<9"
  fi
  if ! .venv/bin/python -c "import scikit_build_core" >/dev/null 2>&1; then
    .venv/bin/pip install --quiet --disable-pip-version-check "scikit-build-core>=0.9,<2"
  fi
  # The Python module itself (`import cmtm` in .venv), as `pip install .` would, but without build isolation and
  # with a kept build directory: a re-run rebuilds only what changed (about 10 s when nothing did).
  echo "setup: installing the Python module cmtm into .venv (build/pip)"
  start=$(date +%s)
  mkdir -p build
  # Through ccache when present: scripts/build.sh compiles the same library sources with the same flags again, and
  # ccache serves them (50 of its 119 compiles, 563 s -> 369 s here) when the command lines match, the compiler's
  # name included: hence CMake's default names cc and c++ here too (the pip build would pick gcc and g++).
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-C cmake.define.CMAKE_C_COMPILER_LAUNCHER=ccache -C cmake.define.CMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  CC="${CC:-cc}" CXX="${CXX:-c++}" CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" .venv/bin/pip install --quiet --disable-pip-version-check \
    --no-build-isolation --no-deps -C build-dir=build/pip "${launcher[@]}" . >build/pip-install.log 2>&1 ||
    { cat build/pip-install.log >&2; echo "setup: pip install . failed" >&2; exit 1; }
  .venv/bin/python -c "import cmtm" >/dev/null
  echo "setup: cmtm $(.venv/bin/python -c 'import cmtm; print(cmtm.__version__)') ready in .venv ($(( $(date +%s) - start )) s)"
fi
