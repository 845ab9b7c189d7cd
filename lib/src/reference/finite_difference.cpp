// Central finite differences of the reference dynamics (docs/theory.md §9): coordinate joints are perturbed additively,
// tangent joints by right multiplication, with the other state parts held fixed.
#include "cmtm/reference/finite_difference.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/dynamics/simulation_step.hpp"
#include "cmtm/multibody/configuration.hpp"
#include "reference/cost_reference.hpp"
#include "reference/quantity_reference.hpp"

namespace cmtm {

namespace {

// A step in [kMinFiniteDifferenceStep, 1]: below it q + h rounds to (nearly) q and the difference is noise (1e-300
// gave an all-zero Jacobian), above it the difference is no derivative.
void checkStep(double step) {
  if (!(step >= kMinFiniteDifferenceStep && step <= 1.0))
    throw Error("finite-difference step: must be in [1e-10, 1], got " + formatNumber(step));
}

}  // namespace

JacobianResult finiteDifferenceJacobian(const Model& model, const State& state, const Quantity& q, double step) {
  validateState(model, state);
  checkStep(step);
  if (isForwardDynamicsQuantity(q.kind)) {  // at tau = RNEA(state): the operating point's acceleration is state.ddq
    RneaData<double> ws(model);
    referenceInverseDynamics<double>(model, state.q, state.dq, state.ddq, VectorXd(), ws);
    const JacobianResult all = finiteDifferenceForwardDynamicsJacobian(model, state.q, state.dq, ws.tau, step);
    return forwardDynamicsQuantity(model, q, all.value, all.jacobian, "fd");
  }
  const int nv = model.nv();
  RneaData<double> ws(model);
  JacobianResult r;
  referenceInverseDynamics<double>(model, state.q, state.dq, state.ddq, VectorXd(), ws);
  referenceQuantityValue<double>(model, q, ws, r.value);
  r.jacobian.resize(jacobianRows(model, q), 3 * nv);
  VectorXd plus, minus, delta(nv), dq, ddq;
  for (int c = 0; c < 3 * nv; ++c) {
    const int part = c / nv, k = c % nv;
    const auto evaluate = [&](double h, VectorXd& out) {
      delta.setZero();
      dq = state.dq;
      ddq = state.ddq;
      (part == 0 ? delta : part == 1 ? dq : ddq)[k] += h;
      referenceInverseDynamics<double>(model, state.q, dq, ddq, delta, ws);
      referenceQuantityValue<double>(model, q, ws, out);
    };
    evaluate(step, plus);
    evaluate(-step, minus);
    rowsFromRawDerivative(model, q, r.value, (plus - minus) / (2.0 * step), r.jacobian.col(c));
  }
  return r;
}

JacobianResult finiteDifferenceForwardDynamicsJacobian(const Model& model, const VectorXd& q, const VectorXd& dq,
                                                       const VectorXd& tau, double step) {
  validateForwardDynamicsInput(model, q, dq, tau);
  checkStep(step);
  const int nv = model.nv();
  RneaData<double> ws(model);
  JacobianResult r;
  referenceForwardDynamics<double>(model, q, dq, tau, VectorXd(), ws, r.value);
  r.jacobian.resize(nv, 3 * nv);
  VectorXd plus, minus, delta(nv), v, t;
  for (int c = 0; c < 3 * nv; ++c) {
    const int part = c / nv, k = c % nv;
    const auto evaluate = [&](double h, VectorXd& out) {
      delta.setZero();
      v = dq;
      t = tau;
      (part == 0 ? delta : part == 1 ? v : t)[k] += h;
      referenceForwardDynamics<double>(model, q, v, t, delta, ws, out);
    };
    evaluate(step, plus);
    evaluate(-step, minus);
    r.jacobian.col(c) = (plus - minus) / (2.0 * step);
  }
  return r;
}

JacobianResult finiteDifferenceStepJacobian(const Model& model, const VectorXd& q, const VectorXd& v,
                                            const VectorXd& tau, double h, double step, Integrator integrator) {
  validateForwardDynamicsInput(model, q, v, tau);
  validateStepSize(h);
  checkStep(step);
  const int nv = model.nv(), nq = model.nq();
  RneaData<double> ws(model);
  const VectorXd none;
  VectorXd ddq;
  RungeKutta4Stages stages;
  // The step with the reference forward dynamics: Euler's kinematic half, or RK4's stages.
  const auto stepOf = [&](const VectorXd& qa, const VectorXd& va, const VectorXd& ta, VectorXd& q_next, VectorXd& v_next) {
    if (integrator == Integrator::SemiImplicitEuler) {
      referenceForwardDynamics<double>(model, qa, va, ta, none, ws, ddq);
      eulerStepKinematics(model, qa, va, ddq, h, q_next, v_next);
      return;
    }
    const auto dynamics = [&](const VectorXd& qi, const VectorXd& vi, VectorXd& out) {
      referenceForwardDynamics<double>(model, qi, vi, ta, none, ws, out);
    };
    rungeKutta4Step(model, qa, va, h, dynamics, stages, q_next, v_next);
  };
  JacobianResult r;
  VectorXd q_next, v_next;
  stepOf(q, v, tau, q_next, v_next);
  r.value.resize(nq + nv);
  r.value << q_next, v_next;
  r.jacobian.resize(2 * nv, 3 * nv);
  VectorXd delta(nv), va, ta, qp, vp, qm, vm;
  for (int c = 0; c < 3 * nv; ++c) {
    const int part = c / nv, k = c % nv;
    const auto evaluate = [&](double e, VectorXd& q_out, VectorXd& v_out) {
      delta.setZero();
      va = v;
      ta = tau;
      (part == 0 ? delta : part == 1 ? va : ta)[k] += e;
      stepOf(integrateConfiguration(model, q, delta), va, ta, q_out, v_out);
    };
    evaluate(step, qp, vp);
    evaluate(-step, qm, vm);
    r.jacobian.col(c) << (differenceConfiguration(model, q_next, qp) - differenceConfiguration(model, q_next, qm)) /
                             (2.0 * step),
        (vp - vm) / (2.0 * step);
  }
  return r;
}

double finiteDifferenceGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient,
                                double step) {
  validateState(model, state);
  checkStep(step);
  checkCostModel(model, cost);
  const int nv = model.nv();
  RneaData<double> ws(model);
  referenceInverseDynamics<double>(model, state.q, state.dq, state.ddq, VectorXd(), ws);
  const double h = referenceCostValue<double>(model, cost, ws);
  gradient.resize(3 * nv);
  VectorXd delta(nv), dq, ddq;
  for (int c = 0; c < 3 * nv; ++c) {
    const int part = c / nv, k = c % nv;
    const auto evaluate = [&](double e) {
      delta.setZero();
      dq = state.dq;
      ddq = state.ddq;
      (part == 0 ? delta : part == 1 ? dq : ddq)[k] += e;
      referenceInverseDynamics<double>(model, state.q, dq, ddq, delta, ws);
      return referenceCostValue<double>(model, cost, ws);
    };
    gradient[c] = (evaluate(step) - evaluate(-step)) / (2.0 * step);
  }
  return h;
}

Eigen::MatrixXd finiteDifferenceCostHessian(const Model& model, const State& state, const Cost& cost, double step) {
  validateState(model, state);
  checkStep(step);
  checkCostModel(model, cost);
  const int nv = model.nv(), n = 3 * nv;
  RneaData<double> ws(model);
  VectorXd delta(nv), dq, ddq;
  // h at x + a e_r + b e_c, the configuration moved once, q (+) (a e_r + b e_c) (the fixed chart of the Hessian).
  const auto value = [&](int r, double a, int c, double b) {
    delta.setZero();
    dq = state.dq;
    ddq = state.ddq;
    const auto add = [&](int i, double e) { (i < nv ? delta : i < 2 * nv ? dq : ddq)[i % nv] += e; };
    add(r, a);
    add(c, b);
    referenceInverseDynamics<double>(model, state.q, dq, ddq, delta, ws);
    return referenceCostValue<double>(model, cost, ws);
  };
  Eigen::MatrixXd H(n, n);
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r) {
      H(r, c) = H(c, r) = (value(r, step, c, step) - value(r, step, c, -step) - value(r, -step, c, step) +
                           value(r, -step, c, -step)) / (4.0 * step * step);
    }
  return H;
}

}  // namespace cmtm
