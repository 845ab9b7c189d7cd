// The buffers of the gradient of a seeded cost at one state by either route (GradientRoute): the CMTM pass the
// seeds are written from, DGC's data and the Jacobian route's. The per-sample loops of the trajectory, excitation and
// identification problems hold one per thread; evaluating a sample is preparePass, writing the seeds, then
// gradientFromSeeds.
#pragma once

#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/jacobian_route.hpp"

namespace cmtm {

// The light pass and DGC replaced by code specialized to one model (docs/theory.md §12: peer/generated_cmtm.hpp's
// GeneratedSamplePass), for the costs whose seeds it reads (scope). Called from every worker thread at once:
// implementations are thread-safe.
class SpecializedPass {
 public:
  // What prepare fills and which seeds gradient reads; a seed outside the scope is an error, never ignored.
  enum class Scope {
    PosesTorques,    // data.tau and the world poses data.oXi[j].T; seeds g_tau, g_x (the §6.3 motion costs)
    JetsAndWrench,   // every light-pass member (computeCmtmDynamics); seeds g_tau, g_x, g_v, g_a, g_w (§6.4)
  };
  virtual ~SpecializedPass() = default;
  virtual Scope scope() const = 0;
  // Fills the members of data the scope names at `state` (its other members keep whatever they held, so only a cost
  // that reads these may run on it).
  virtual void prepare(const State& state, CmtmData& data) const = 0;
  // The gradient [dh/dq | dh/ddq | dh/dddq] of the seeds into `gradient` (3 nv, sized by the caller). Throws
  // cmtm::Error for a nonzero seed outside the scope.
  virtual void gradient(const State& state, const CostSeeds& seeds, VectorXd& gradient) const = 0;
};

struct GradientData {
  explicit GradientData(const Model& model) : cmtm(model), dgc(model), route(model) {}
  CmtmData cmtm;            // the CMTM pass at the current state (light for DGC, full for the Jacobian route)
  DgcData dgc;              // GradientRoute::Dgc and Generated (its seeds and gradient)
  JacobianRouteData route;  // GradientRoute::Jacobian
  const SpecializedPass* specialized = nullptr;  // GradientRoute::Generated (not owned)
};

// Runs the CMTM pass that `route` needs at `state` into data.cmtm — the light pass (computeCmtmDynamics) for DGC or
// when no gradient is wanted, computeCmtmDerivatives for the Jacobian route, data.specialized's prepare for the
// generated route (with or without a gradient) — and returns that route's seeds, cleared, for the caller's cost to
// fill. Throws cmtm::Error for the generated route without data.specialized. No allocation.
CostSeeds& preparePass(const Model& model, const State& state, GradientRoute route, GradientData& data,
                       bool gradient = true);
// The gradient (3 nv) of the cost whose partials are in the seeds preparePass returned: DGC's reverse pass, the
// Jacobian route or the specialized pass, in data.dgc.gradient (DGC, generated) or data.route.gradient. No allocation.
const VectorXd& gradientFromSeeds(const Model& model, const State& state, GradientRoute route, GradientData& data);

}  // namespace cmtm
