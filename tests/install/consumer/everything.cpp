// Uses the umbrella header and cmtm::cmtm: a model by name, a DGC gradient checked against autodiff.
#include <algorithm>
#include <cstdio>

#include <cmtm/cmtm.hpp>

int main() {
  const cmtm::Model model = cmtm::loadModel("humanoid:tangent");
  const cmtm::State x = cmtm::randomState(model, 7);
  const cmtm::Cost cost = cmtm::parseCost(model, "torque");
  cmtm::CmtmData cmtm(model);
  cmtm::DgcData dgc(model);
  const double h = cmtm::dgcGradient(model, x, cost, cmtm, dgc);
  Eigen::VectorXd reference;
  cmtm::autodiffGradient(model, x, cost, reference);
  const double diff = (dgc.gradient - reference).cwiseAbs().maxCoeff() / std::max(1.0, reference.cwiseAbs().maxCoeff());
  std::printf("everything: h = %.6g, relative |dgc - autodiff| = %.3g\n", h, diff);
  return diff < 1e-9 ? 0 : 1;
}
