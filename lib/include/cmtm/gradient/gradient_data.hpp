// The buffers of the gradient of a seeded cost at one state by either route (GradientRoute): the CMTM pass the
// seeds are written from, DGC's data and the Jacobian route's. The per-sample loops of the trajectory, excitation and
// identification problems hold one per thread; evaluating a sample is preparePass, writing the seeds, then
// gradientFromSeeds.
#pragma once

#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/jacobian_route.hpp"

namespace cmtm {

struct GradientData {
  explicit GradientData(const Model& model) : cmtm(model), dgc(model), route(model) {}
  CmtmData cmtm;            // the CMTM pass at the current state (light for DGC, full for the Jacobian route)
  DgcData dgc;              // GradientRoute::Dgc
  JacobianRouteData route;  // GradientRoute::Jacobian
};

// Runs the CMTM pass that `route` needs at `state` into data.cmtm — the light pass (computeCmtmDynamics) for DGC or
// when no gradient is wanted, computeCmtmDerivatives for the Jacobian route — and returns that route's seeds,
// cleared, for the caller's cost to fill. No allocation.
CostSeeds& preparePass(const Model& model, const State& state, GradientRoute route, GradientData& data,
                       bool gradient = true);
// The gradient (3 nv) of the cost whose partials are in the seeds preparePass returned: DGC's reverse pass or the
// Jacobian route, in data.dgc.gradient or data.route.gradient. No allocation.
const VectorXd& gradientFromSeeds(const Model& model, const State& state, GradientRoute route, GradientData& data);

}  // namespace cmtm
