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
// Seeds input directions c0 .. c0 + width of [delta q | dq | third] (3 nv) into Jets around (dq0, third0); returns
// width. The third block is ddq for inverse dynamics and tau for forward dynamics.
int seedChunk(const VectorXd& dq0, const VectorXd& third0, int c0, VecX<Jet>& delta, VecX<Jet>& dq, VecX<Jet>& third) {
  const int nv = static_cast<int>(dq0.size());
  for (int k = 0; k < nv; ++k) {
    delta[k] = Jet(0.0);
    dq[k] = Jet(dq0[k]);
    third[k] = Jet(third0[k]);
  }
  const int width = std::min(kAutodiffChunk, 3 * nv - c0);
  for (int s = 0; s < width; ++s) {
    const int c = c0 + s, part = c / nv, k = c % nv;
    (part == 0 ? delta : part == 1 ? dq : third)[k].v[s] = 1.0;
  }
  return width;
}
}  // namespace

JacobianResult autodiffJacobian(const Model& model, const State& state, const Quantity& q) {
  validateState(model, state);
  if (isForwardDynamicsQuantity(q.kind)) {  // at tau = RNEA(state), like finiteDifferenceJacobian
    RneaData<double> ws(model);
    referenceInverseDynamics<double>(model, state.q, state.dq, state.ddq, VectorXd(), ws);
    const JacobianResult all = autodiffForwardDynamicsJacobian(model, state.q, state.dq, ws.tau);
    return forwardDynamicsQuantity(model, q, all.value, all.jacobian, "autodiff");
  }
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
    const int width = seedChunk(state.dq, state.ddq, c0, delta, dq, ddq);
    referenceInverseDynamics<Jet>(model, state.q, dq, ddq, delta, ws);
    referenceQuantityValue<Jet>(model, q, ws, raw);
    for (int s = 0; s < width; ++s) {
      for (int i = 0; i < raw.size(); ++i) d[i] = raw[i].v[s];
      rowsFromRawDerivative(model, q, r.value, d, r.jacobian.col(c0 + s));
    }
  }
  return r;
}

JacobianResult autodiffForwardDynamicsJacobian(const Model& model, const VectorXd& q, const VectorXd& dq,
                                               const VectorXd& tau) {
  validateForwardDynamicsInput(model, q, dq, tau);
  const int nv = model.nv();
  JacobianResult r;
  {
    RneaData<double> ws(model);
    referenceForwardDynamics<double>(model, q, dq, tau, VectorXd(), ws, r.value);
  }
  r.jacobian.resize(nv, 3 * nv);
  RneaData<Jet> ws(model);
  VecX<Jet> delta(nv), v(nv), t(nv), ddq;
  for (int c0 = 0; c0 < 3 * nv; c0 += kAutodiffChunk) {
    const int width = seedChunk(dq, tau, c0, delta, v, t);
    referenceForwardDynamics<Jet>(model, q, v, t, delta, ws, ddq);
    for (int s = 0; s < width; ++s)
      for (int i = 0; i < nv; ++i) r.jacobian(i, c0 + s) = ddq[i].v[s];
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
    const int width = seedChunk(state.dq, state.ddq, c0, delta, dq, ddq);
    referenceInverseDynamics<Jet>(model, state.q, dq, ddq, delta, ws);
    const Jet value = referenceCostValue<Jet>(model, cost, ws);
    h = value.a;
    for (int s = 0; s < width; ++s) gradient[c0 + s] = value.v[s];
  }
  return h;
}

}  // namespace cmtm
