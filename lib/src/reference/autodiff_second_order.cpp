// Second-order forward-mode automatic differentiation of the reference dynamics: a dual number of ceres::Jet, the
// dual's tangent one column direction, the Jet's kAutodiffChunk row directions per sweep, through the reference
// recursion of docs/theory.md §4 and the reference cost (forward over forward). Exact to rounding, and independent of
// the second-order passes (gradient/hessian.hpp: forward over a reverse pass this code does not have) except for the
// dual's four lines of product rule. A Jet of Jets is not possible here: the reference templates write constants as
// S(0.5), and ceres::Jet's constructor from its scalar is explicit, so Jet<Jet<double, 1>, N>(0.5) does not compile.
// Its own translation unit: the nested instantiation is the slowest to compile.
#include <ceres/jet.h>

#include "cmtm/reference/autodiff.hpp"
#include "core/dual.hpp"
#include "reference/cost_reference.hpp"
#include "dynamics/reference_dynamics_impl.hpp"

namespace cmtm {

namespace {

using Inner = ceres::Jet<double, kAutodiffChunk>;
using Jet2 = Dual<Inner>;

// The Hessian of the scalar `value` of the reference light pass at `state`, of h(q (+) delta, dq, ddq) at delta = 0:
// entry (r, c) is the Jet tangent r of the dual tangent c, one sweep per column and chunk of rows.
template <class Value>
Eigen::MatrixXd nestedJetHessian(const Model& model, const State& state, const Value& value) {
  validateState(model, state);
  const int nv = model.nv(), n = 3 * nv;
  Eigen::MatrixXd H(n, n);
  RneaData<Jet2> ws(model);
  VecX<Jet2> delta(nv), dq(nv), ddq(nv);
  for (int c = 0; c < n; ++c) {
    for (int r0 = 0; r0 < n; r0 += kAutodiffChunk) {
      for (int k = 0; k < nv; ++k) {
        delta[k] = Jet2(Inner(0.0));
        dq[k] = Jet2(Inner(state.dq[k]));
        ddq[k] = Jet2(Inner(state.ddq[k]));
      }
      const auto input = [&](int i) -> Jet2& { return i < nv ? delta[i] : i < 2 * nv ? dq[i - nv] : ddq[i - 2 * nv]; };
      input(c).e = Inner(1.0);
      const int width = std::min(kAutodiffChunk, n - r0);
      for (int s = 0; s < width; ++s) input(r0 + s).a.v[s] = 1.0;
      referenceInverseDynamics<Jet2>(model, state.q, dq, ddq, delta, ws);
      const Jet2 h = value(ws);
      for (int s = 0; s < width; ++s) H(r0 + s, c) = h.e.v[s];
    }
  }
  return H;
}

}  // namespace

Eigen::MatrixXd autodiffCostHessian(const Model& model, const State& state, const Cost& cost) {
  checkCostModel(model, cost);
  return nestedJetHessian(model, state, [&](const RneaData<Jet2>& ws) { return referenceCostValue<Jet2>(model, cost, ws); });
}

Eigen::MatrixXd autodiffTorqueHessian(const Model& model, const State& state, const VectorXd& lambda) {
  if (lambda.size() != model.nv()) throw Error("autodiffTorqueHessian: lambda must have nv entries");
  return nestedJetHessian(model, state, [&](const RneaData<Jet2>& ws) {
    Jet2 h(0.0);
    for (int k = 0; k < model.nv(); ++k) h += Jet2(lambda[k]) * ws.tau[k];
    return h;
  });
}

}  // namespace cmtm
