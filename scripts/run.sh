#!/usr/bin/env bash
# The main job: installs what is missing (Debian packages, the plotting venv), builds, then `cmtm-bench report`:
# validation of every built-in model and fixture, the scaling figures of the paper (Figs. 3-5), report.md and
# the plots (CasADi's generated code among the peers), then the §6.3 trajectory optimization (results/optimization/,
# and with the generated code, results/optimization-codegen/) and its MuJoCo simulation check
# (results/simulation/arm/), and the §6.4 identification trajectory (results/identification/, and with the
# generated code, results/identification-codegen/; Talos from 8 starts, and a Dask run of a multi-start study),
# all in results/
# (override with OUT=dir).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-results}
bash scripts/setup.sh --plots --peers
mkdir -p build
bash scripts/build.sh > build/build.log 2>&1 || { cat build/build.log; exit 1; }
status=0
build/cli/cmtm-bench report --out "$OUT" "$@" || status=$?
.venv/bin/python scripts/plot_scaling.py "$OUT"
# The paper's §6.3 experiment: trajectory optimization of the spherical arm, with both gradient routes.
build/cli/cmtm-bench optimize --scenario fixtures/scenarios/spherical-arm.json --compare --quiet \
  --out "$OUT/optimization" || status=$?
.venv/bin/python scripts/plot_optimization.py "$OUT/optimization"
# The same with the model's generated code (optimize --codegen) against DGC from the same start.
build/cli/cmtm-bench optimize --scenario fixtures/scenarios/spherical-arm.json --codegen --compare --quiet \
  --out "$OUT/optimization-codegen" || status=$?
# The simulation check: the optimized arm motion played in MuJoCo (feed-forward of our torques plus a light PD).
build/cli/cmtm-bench simulate --scenario fixtures/scenarios/spherical-arm.json \
  --control-points "$OUT/optimization/control_points.csv" --out "$OUT/simulation/arm" || status=$?
.venv/bin/python scripts/plot_simulation.py "$OUT/simulation/arm"
# The paper's §6.4 experiment: the one-leg excitation trajectory for humanoid identification, both gradient routes.
build/cli/cmtm-bench identify --scenario fixtures/scenarios/humanoid-pe.json --compare --quiet \
  --out "$OUT/identification" || status=$?
.venv/bin/python scripts/plot_identification.py "$OUT/identification"
# The same with the model's generated jet-seed-vjp (identify --codegen) against DGC from the same start. A timing
# comparison: its motion's feasibility is reported, not required (the generated gradients differ from DGC's by
# rounding, which 2000 iterations of a non-convex problem turn into another motion), so its exit 1 (not feasible)
# does not fail the job; exit 2 (an error) does.
codegen_rc=0
build/cli/cmtm-bench identify --scenario fixtures/scenarios/humanoid-pe.json --codegen --compare --quiet \
  --out "$OUT/identification-codegen" || codegen_rc=$?
[ "$codegen_rc" -le 1 ] || status=$codegen_rc
# The same motion in MuJoCo on a floor (exit 1 if the robot falls: reported in its summary, not a failure of the
# main job).
build/cli/cmtm-bench simulate --scenario fixtures/scenarios/humanoid-pe.json \
  --control-points "$OUT/identification/control_points.csv" --out "$OUT/simulation/humanoid" || true
.venv/bin/python scripts/plot_simulation.py "$OUT/simulation/humanoid"
# The same on Talos (example-robot-data, installed with the peers), DGC only.
build/cli/cmtm-bench identify --scenario fixtures/scenarios/talos-pe.json --quiet --out "$OUT/identification-talos" \
  || status=$?
.venv/bin/python scripts/plot_identification.py "$OUT/identification-talos"
build/cli/cmtm-bench simulate --scenario fixtures/scenarios/talos-pe.json \
  --control-points "$OUT/identification-talos/control_points.csv" --out "$OUT/simulation/talos" || true
.venv/bin/python scripts/plot_simulation.py "$OUT/simulation/talos"
# §6.4 from 8 starts on Talos (identify --starts: seeds 1..8, each checked on the 4x grid, the best kept, every start
# in starts.csv), the spread of kappa that equally valid starts give.
build/cli/cmtm-bench identify --scenario fixtures/scenarios/talos-pe.json --starts 8 --seed 1 --quiet \
  --out "$OUT/identification-talos-starts" || status=$?
.venv/bin/python scripts/plot_identification.py "$OUT/identification-talos-starts"
# The same kind of study fanned out as Dask tasks (python -m cmtm.study's run_study on a 2-worker LocalCluster)
# against the serial run: 8 shorter starts of the humanoid, the speed-up and the tables' equality.
.venv/bin/python bench/dask_starts.py --out "$OUT/dask" || status=$?
# Reverse-mode AD in JAX (adam-robotics' JAX backend, jit and vmap) next to CMTM and DGC on the robots, fixed bases.
.venv/bin/python bench/jax_ad.py --out "$OUT/ad" || status=$?
# The Python module's call overhead (the package setup.sh installed into .venv) against the same C++ work, on Talos.
.venv/bin/python bench/python_overhead.py --out "$OUT/python" || status=$?
# Second order (docs/theory.md §15): Hessian-vector products and the contracted Hessian of lambda^T tau against our
# RNEA and full first-order Jacobian and against Pinocchio's ComputeRNEASecondOrderDerivatives, on the ten robots and
# serial:N (Fig. 8); exit 1 if a contracted Hessian disagrees with Pinocchio's beyond 1e-9.
.venv/bin/python bench/second_order.py --out "$OUT/second-order" || status=$?
# Newton-type steps with those products (scipy trust-krylov, Newton-CG, trust-exact) against L-BFGS on a static
# problem of the Panda's dynamics: iterations, evaluations and time to the same cost.
.venv/bin/python bench/newton_vs_lbfgs.py --out "$OUT/second-order" || status=$?
# The same on the §6.3 trajectory optimization itself (MotionProblem.hessian_vector, the capsule distances' second
# derivatives included) against today's L-BFGS from the scenario's start: rounds, evaluations, time, feasibility.
.venv/bin/python bench/newton_motion.py --out "$OUT/second-order" || status=$?
# cmtm.Batch from Python against the same C++ batch work, and the batch RNEA against Pinocchio's rneaInParallel.
.venv/bin/python bench/batch_python.py --out "$OUT/python" || status=$?
echo "open $OUT/report.md"
exit $status
