// A driver for instruction-count profiles of one pass at a time (valgrind --tool=callgrind counts instructions,
// which repeat exactly on a shared machine, unlike times):
//   cmtm-profile PART MODEL ITERATIONS [floating]
// PART: rnea | dynamics (light CMTM pass) | derivatives (full pass) | row (full pass + one torque row) |
//       row-adjoint | full (full pass + all rows) | dgc (all-torque cost) | dgc-one (first joint's torque cost).
// Prints the checksum of the results so that nothing is optimized away. docs/derivations.md records the counts.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/io/model_source.hpp"

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: cmtm-profile PART MODEL ITERATIONS [floating]\n");
    return 2;
  }
  const std::string part = argv[1];
  cmtm::ModelOptions options;
  options.floating_base = argc == 5 && std::string(argv[4]) == "floating";
  const cmtm::Model model = cmtm::loadModel(argv[2], options);
  const int iterations = std::atoi(argv[3]);
  const cmtm::State x = cmtm::randomState(model, 7);
  cmtm::RneaData<double> rnea(model);
  cmtm::CmtmData data(model);
  cmtm::DgcData dgc(model);
  int first = 0;
  while (model.link(first).nv == 0) ++first;
  const cmtm::Cost all = cmtm::parseCost(model, "torque");
  const cmtm::Cost one = cmtm::parseCost(model, "torque:" + model.link(first).joint_name);
  Eigen::MatrixXd full(model.nv(), 3 * model.nv()), row(model.link(first).nv, 3 * model.nv());
  double checksum = 0;
  for (int k = 0; k < iterations; ++k) {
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
    } else {
      std::fprintf(stderr, "unknown part '%s'\n", part.c_str());
      return 2;
    }
  }
  std::printf("%s %s x%d: checksum %.17g\n", part.c_str(), argv[2], iterations, checksum);
  return 0;
}
