// A driver for instruction-count profiles of one pass at a time (valgrind --tool=callgrind counts instructions,
// which repeat exactly on a shared machine, unlike times):
//   cmtm-profile PART MODEL ITERATIONS [floating] [--planted-slowdown PERCENT]
// PART: rnea | dynamics (light CMTM pass) | derivatives (full pass) | row (full pass + one torque row) |
//       row-adjoint | full (full pass + all rows) | dgc (all-torque cost) | dgc-one (first joint's torque cost) |
//       aba (forward dynamics) | fd-row (first joint's row of d ddq) | fd-full (all of d ddq) | fd-grad (1/2 |ddq|^2),
//       forward dynamics at tau = RNEA(state), like the benchmarks' Fig. 6 | hvp (Hessian-vector product of the
//       all-torque cost) | torque-hessian (the contracted Hessian of lambda^T tau), lambda and v from a fixed seed.
// Prints the checksum of the results so that nothing is optimized away. docs/derivations.md records the counts;
// scripts/instruction_gate.py compares them with a committed baseline. --planted-slowdown P evaluates the part once
// more every 100/P iterations: exactly P % more work per evaluation, the slowdown the gate's own test must catch.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/io/model_source.hpp"

int main(int argc, char** argv) {
  const auto usage = [] {
    std::fprintf(stderr, "usage: cmtm-profile PART MODEL ITERATIONS [floating] [--planted-slowdown PERCENT]\n");
    return 2;
  };
  if (argc < 4) return usage();
  const std::string part = argv[1];
  cmtm::ModelOptions options;
  int planted_every = 0;  // an extra evaluation every this many iterations (0: none)
  for (int a = 4; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "floating") {
      options.floating_base = true;
    } else if (arg == "--planted-slowdown" && a + 1 < argc) {
      const int percent = std::atoi(argv[++a]);
      if (percent <= 0 || 100 % percent != 0) {
        std::fprintf(stderr, "cmtm-profile: --planted-slowdown takes a divisor of 100 (got '%s')\n", argv[a]);
        return 2;
      }
      planted_every = 100 / percent;
    } else {
      return usage();
    }
  }
  const cmtm::Model model = cmtm::loadModel(argv[2], options);
  const int iterations = std::atoi(argv[3]);
  if (iterations <= 0) return usage();
  const cmtm::State x = cmtm::randomState(model, 7);
  cmtm::RneaData<double> rnea(model);
  cmtm::CmtmData data(model);
  cmtm::DgcData dgc(model);
  // The row of the benchmarks and the robots table (methods' figureLink): the first 1-DOF joint, else the first
  // moving one.
  int first = -1;
  for (int i = 0; i < model.numLinks() && first < 0; ++i)
    if (model.link(i).nv == 1) first = i;
  for (int i = 0; i < model.numLinks() && first < 0; ++i)
    if (model.link(i).nv > 0) first = i;
  if (first < 0) {
    std::fprintf(stderr, "cmtm-profile: the model has no moving joint\n");
    return 2;
  }
  const cmtm::Cost all = cmtm::parseCost(model, "torque");
  const cmtm::Cost one = cmtm::parseCost(model, "torque:" + model.link(first).joint_name);
  Eigen::MatrixXd full(model.nv(), 3 * model.nv()), row(model.link(first).nv, 3 * model.nv());
  cmtm::ForwardDynamicsDerivativesData forward(model);
  const cmtm::VectorXd tau = cmtm::inverseDynamics(model, x, rnea);
  Eigen::VectorXd gradient(3 * model.nv());
  cmtm::HessianData hessian(model);
  cmtm::Rng rng(8);
  Eigen::VectorXd direction(3 * model.nv()), lambda(model.nv());
  for (int i = 0; i < direction.size(); ++i) direction[i] = rng.uniform(-1.0, 1.0);
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = rng.uniform(-1.0, 1.0);
  Eigen::MatrixXd torque_hessian(3 * model.nv(), 3 * model.nv());
  double checksum = 0;
  // One evaluation of the part; false for an unknown part.
  const auto evaluate = [&]() -> bool {
    if (part == "rnea") {
      checksum += cmtm::inverseDynamics(model, x, rnea)[0];
    } else if (part == "dynamics") {
      cmtm::computeCmtmDynamics(model, x, data);
      checksum += data.tau[0];
    } else if (part == "derivatives") {
      cmtm::computeCmtmDerivatives(model, x, data);
      checksum += data.oF[static_cast<size_t>(first)](0, 0);
    } else if (part == "row") {
      cmtm::computeCmtmDerivatives(model, x, data);
      cmtm::torqueRowJacobian(model, data, first, row);
      checksum += row(0, 0);
    } else if (part == "row-adjoint") {
      cmtm::torqueRowAdjoint(model, x, first, data, dgc, row);
      checksum += row(0, 0);
    } else if (part == "full") {
      cmtm::computeCmtmDerivatives(model, x, data);
      cmtm::torqueJacobian(model, data, full);
      checksum += full(0, 0);
    } else if (part == "dgc") {
      checksum += cmtm::dgcGradient(model, x, all, data, dgc);
    } else if (part == "dgc-one") {
      checksum += cmtm::dgcGradient(model, x, one, data, dgc);
    } else if (part == "aba") {
      checksum += cmtm::forwardDynamics(model, x.q, x.dq, tau, forward.aba)[0];
    } else if (part == "fd-row") {
      cmtm::forwardDynamicsRow(model, x.q, x.dq, tau, first, forward, row);
      checksum += row(0, 0);
    } else if (part == "fd-full") {
      cmtm::computeForwardDynamicsDerivatives(model, x.q, x.dq, tau, forward);
      checksum += forward.jacobian(0, 0);
    } else if (part == "fd-grad") {
      checksum += cmtm::accelerationCostGradient(model, x.q, x.dq, tau, Eigen::VectorXd(), forward, gradient);
    } else if (part == "hvp") {
      checksum += cmtm::costHessianVector(model, x, all, direction, hessian);
    } else if (part == "torque-hessian") {
      cmtm::torqueHessian(model, x, lambda, hessian, torque_hessian);
      checksum += torque_hessian(0, 0);
    } else {
      return false;
    }
    return true;
  };
  for (int k = 0; k < iterations; ++k) {
    const bool planted = planted_every > 0 && (k + 1) % planted_every == 0;
    if (!evaluate() || (planted && !evaluate())) {
      std::fprintf(stderr, "unknown part '%s'\n", part.c_str());
      return 2;
    }
  }
  std::printf("%s %s x%d: checksum %.17g\n", part.c_str(), argv[2], iterations, checksum);
  return 0;
}
