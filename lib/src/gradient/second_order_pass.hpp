// The second-order pass for costs that are not a cost.hpp Cost, inside the library: the motion problem's sample costs
// (motion_problem.cpp) write their partials on dual numbers, and the pass of gradient/hessian.cpp (docs/theory.md §15)
// turns them into a Hessian-vector product. Private: the seeds and the light pass's dual quantities are internals.
#pragma once

#include <vector>

#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "core/dual.hpp"

namespace cmtm {

// The partials of a cost w.r.t. the light pass's quantities (CostSeeds' members of the same names, body frames):
// torques, joint forces, link pose variations, velocities, accelerations and the world wrench.
template <class S>
struct Seeds {
  explicit Seeds(const Model& m)
      : lambda(VecX<S>::Zero(m.nv())), gJ(static_cast<size_t>(m.numLinks()), Vec6<S>::Zero()), gx(gJ), gv(gJ), ga(gJ) {}
  void clear() {
    lambda.setZero();
    for (size_t u = 0; u < gJ.size(); ++u) gJ[u].setZero(), gx[u].setZero(), gv[u].setZero(), ga[u].setZero();
    gw.setZero();
  }
  VecX<S> lambda;
  std::vector<Vec6<S>> gJ, gx, gv, ga;
  Vec6<S> gw = Vec6<S>::Zero();
};

// A scalar h of the light pass's quantities, on dual numbers: returns h and adds its partials to `seeds` (cleared
// before the call), values and tangents (the tangent of a seed is the derivative of the partial along the pass's
// direction, so the seed must be written as a function of `ws`, not copied from a double evaluation).
struct DualSampleCost {
  virtual ~DualSampleCost() = default;
  virtual Dual<double> operator()(const RneaData<Dual<double>>& ws, Seeds<Dual<double>>& seeds) const = 0;
};

// costHessianVector for such a cost: h at the state; data.gradient and data.hessian_vector along v (3 nv). Throws
// cmtm::Error for a bad state or direction, as costHessianVector does.
double sampleCostHessianVector(const Model& model, const State& state, const DualSampleCost& cost, const VectorXd& v,
                               HessianData& data);

}  // namespace cmtm
