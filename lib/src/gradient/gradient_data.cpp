#include "cmtm/gradient/gradient_data.hpp"

#include "cmtm/core/error.hpp"

namespace cmtm {

CostSeeds& preparePass(const Model& model, const State& state, GradientRoute route, GradientData& data, bool gradient) {
  if (route == GradientRoute::Generated) {
    if (!data.specialized) throw Error("the generated gradient route needs the model's generated code");
    data.specialized->prepare(state, data.cmtm);
    data.dgc.seeds.clear();
    return data.dgc.seeds;
  }
  const bool dgc = !gradient || route == GradientRoute::Dgc;
  if (dgc)
    computeCmtmDynamics(model, state, data.cmtm);
  else
    computeCmtmDerivatives(model, state, data.cmtm);
  CostSeeds& seeds = dgc ? data.dgc.seeds : data.route.seeds;
  seeds.clear();
  return seeds;
}

const VectorXd& gradientFromSeeds(const Model& model, const State& state, GradientRoute route, GradientData& data) {
  if (route == GradientRoute::Generated) {
    data.specialized->gradient(state, data.dgc.seeds, data.dgc.gradient);
    return data.dgc.gradient;
  }
  if (route == GradientRoute::Dgc) {
    dgcGradientFromSeeds(model, state, data.cmtm, data.dgc);
    return data.dgc.gradient;
  }
  jacobianRouteFromSeeds(model, data.cmtm, data.route);
  return data.route.gradient;
}

}  // namespace cmtm
