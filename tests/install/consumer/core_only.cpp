// Uses only cmtm_core: a generated model, the reference RNEA and one CMTM torque row. Exit 0 if they agree.
#include <cmath>
#include <cstdio>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/multibody/generators.hpp"

int main() {
  const cmtm::Model model = cmtm::makeSerialArm(6, 1);
  const cmtm::State x = cmtm::randomState(model, 7);
  cmtm::RneaData<double> rnea(model);
  cmtm::CmtmData ws(model);
  cmtm::computeCmtmDynamics(model, x, ws);
  const double diff = (cmtm::inverseDynamics(model, x, rnea) - ws.tau).cwiseAbs().maxCoeff();
  std::printf("core_only: nv = %d, |tau_rnea - tau_cmtm| = %.3g\n", model.nv(), diff);
  return diff < 1e-12 ? 0 : 1;
}
