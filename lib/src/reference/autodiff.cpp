// Forward-mode automatic differentiation of the reference dynamics with ceres::Jet. One Jet width serves every
// model size: the 3 nv input directions are seeded kAutodiffChunk at a time. This is the only translation unit
// that instantiates the reference templates for Jet (it is the slowest to compile).
#include <ceres/jet.h>

#include "cmtm/reference/autodiff.hpp"
#include "reference/cost_reference.hpp"
#include "reference/quantity_reference.hpp"
#include "dynamics/reference_dynamics_impl.hpp"

namespace cmtm {

using Jet = ceres::Jet<double, kAutodiffChunk>;

namespace {
// Seeds input directions c0 .. c0 + width of xi = [delta q | dq | ddq] (3 nv) into Jets; returns width.
int seedChunk(const State& state, int c0, VecX<Jet>& delta, VecX<Jet>& dq, VecX<Jet>& ddq) {
  const int nv = static_cast<int>(state.dq.size());
  for (int k = 0; k < nv; ++k) {
    delta[k] = Jet(0.0);
    dq[k] = Jet(state.dq[k]);
    ddq[k] = Jet(state.ddq[k]);
  }
  const int width = std::min(kAutodiffChunk, 3 * nv - c0);
  for (int s = 0; s < width; ++s) {
    const int c = c0 + s, part = c / nv, k = c % nv;
    (part == 0 ? delta : part == 1 ? dq : ddq)[k].v[s] = 1.0;
  }
  return width;
}
}  // namespace

JacobianResult autodiffJacobian(const Model& model, const State& state, const Quantity& q) {
  validateState(model, state);
  const int nv = model.nv();
  JacobianResult r;
  {
    RneaData<double> ws(model);
    referenceInverseDynamics<double>(model, state.q, state.dq, state.ddq, VectorXd(), ws);
    referenceQuantityValue<double>(model, q, ws, r.value);
  }
  r.jacobian.resize(jacobianRows(model, q), 3 * nv);
  RneaData<Jet> ws(model);
  VecX<Jet> delta(nv), dq(nv), ddq(nv), raw;
  VectorXd d(r.value.size());
  for (int c0 = 0; c0 < 3 * nv; c0 += kAutodiffChunk) {
    const int width = seedChunk(state, c0, delta, dq, ddq);
    referenceInverseDynamics<Jet>(model, state.q, dq, ddq, delta, ws);
    referenceQuantityValue<Jet>(model, q, ws, raw);
    for (int s = 0; s < width; ++s) {
      for (int i = 0; i < raw.size(); ++i) d[i] = raw[i].v[s];
      rowsFromRawDerivative(model, q, r.value, d, r.jacobian.col(c0 + s));
    }
  }
  return r;
}


double autodiffGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient) {
  validateState(model, state);
  checkCostModel(model, cost);
  const int nv = model.nv();
  gradient.resize(3 * nv);
  RneaData<Jet> ws(model);
  VecX<Jet> delta(nv), dq(nv), ddq(nv);
  double h = 0.0;
  for (int c0 = 0; c0 < 3 * nv; c0 += kAutodiffChunk) {
    const int width = seedChunk(state, c0, delta, dq, ddq);
    referenceInverseDynamics<Jet>(model, state.q, dq, ddq, delta, ws);
    const Jet value = referenceCostValue<Jet>(model, cost, ws);
    h = value.a;
    for (int s = 0; s < width; ++s) gradient[c0 + s] = value.v[s];
  }
  return h;
}

}  // namespace cmtm
