// Derivatives of the semi-implicit Euler step and the discrete adjoint of a rollout (docs/theory.md §14).
#include "cmtm/derivatives/step_derivatives.hpp"

#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {

StepDerivativesData::StepDerivativesData(const Model& model)
    : forward(model),
      q_next(model.nq()),
      v_next(model.nv()),
      A(2 * model.nv(), 2 * model.nv()),
      B(2 * model.nv(), model.nv()),
      model_fingerprint(model.structureFingerprint()) {}

void computeStepDerivatives(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                            StepDerivativesData& data) {
  model.requireOwnFingerprint(data.model_fingerprint, "StepDerivativesData");
  validateStepSize(h);
  computeForwardDynamicsDerivatives(model, q, v, tau, data.forward);
  const int nv = model.nv();
  const VectorXd& ddq = data.forward.aba.ddq;
  eulerStepKinematics(model, q, v, ddq, h, data.q_next, data.v_next);
  eulerStepMaps(model, v, ddq, h, data.maps);
  const auto& F = data.forward.jacobian;  // nv x 3 nv: [F_q | F_v | F_tau]
  // Per joint block: the rows of A and B are the maps' acceleration blocks times F's rows, plus the direct blocks.
  for (int link = 0; link < model.numLinks(); ++link) {
    const Link& L = model.link(link);
    if (L.nv == 0) continue;
    const size_t i = static_cast<size_t>(link);
    const int k = L.v_index, n = L.nv;
    const auto Qa = data.maps.Qa[i].topLeftCorner(n, n), Va = data.maps.Va[i].topLeftCorner(n, n);
    const auto F_row = F.middleRows(k, n);
    data.A.block(k, 0, n, 2 * nv).noalias() = Qa * F_row.leftCols(2 * nv);
    data.A.block(nv + k, 0, n, 2 * nv).noalias() = Va * F_row.leftCols(2 * nv);
    data.B.block(k, 0, n, nv).noalias() = Qa * F_row.rightCols(nv);
    data.B.block(nv + k, 0, n, nv).noalias() = Va * F_row.rightCols(nv);
    data.A.block(k, k, n, n) += data.maps.Pq[i].topLeftCorner(n, n);
    data.A.block(k, nv + k, n, n) += data.maps.Qv[i].topLeftCorner(n, n);
    data.A.block(nv + k, nv + k, n, n) += data.maps.Vv[i].topLeftCorner(n, n);
  }
}

namespace {

using Jacobian = Eigen::MatrixXd;

bool tangentFreeJoint(const Link& L) {
  return L.type == JointType::Free && L.param != Parameterization::Coordinates;
}
bool tangentSphericalJoint(const Link& L) {
  return L.type == JointType::Spherical && L.param != Parameterization::Coordinates;
}
Matrix3d rotationAt(const VectorXd& q, const Link& L) { return quaternionToRotation<double>(q.data() + L.q_index + 3); }

// The linear maps of docs/theory.md §14 applied to the rows of derivative matrices (nv x 3 nv), joint by joint; every
// joint but a tangent free one has identity rates (Phi = I), so its rows are copied.

// dU = Phi_q d(delta q) + Phi_v dv at (q, v): a free joint's d(R nu) = R dnu - R nu^ d(delta phi).
void ratesDerivative(const Model& model, const VectorXd& q, const VectorXd& v, const Jacobian& dq, const Jacobian& dv,
                     Jacobian& du) {
  du = dv;
  for (const Link& L : model.links()) {
    if (!tangentFreeJoint(L)) continue;
    const int k = L.v_index;
    const Matrix3d R = rotationAt(q, L);
    du.middleRows<3>(k) = R * dv.middleRows<3>(k) - R * skew<double>(v.segment<3>(k)) * dq.middleRows<3>(k + 3);
  }
}

// dudot = Psi_q d(delta q) + Psi_v dv + Psi_a d(ddq) at (q, v, ddq): a free joint's d(R (nudot + omega x nu)).
void rateDerivativesDerivative(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq,
                               const Jacobian& dq, const Jacobian& dv, const Jacobian& da, Jacobian& dudot) {
  dudot = da;
  for (const Link& L : model.links()) {
    if (!tangentFreeJoint(L)) continue;
    const int k = L.v_index;
    const Matrix3d R = rotationAt(q, L);
    const Vector3d nu = v.segment<3>(k), omega = v.segment<3>(k + 3);
    const Vector3d linear = ddq.segment<3>(k) + omega.cross(nu);
    dudot.middleRows<3>(k) = R * (da.middleRows<3>(k) + skew<double>(omega) * dv.middleRows<3>(k) -
                                  skew<double>(nu) * dv.middleRows<3>(k + 3)) -
                             R * skew<double>(linear) * dq.middleRows<3>(k + 3);
  }
}

// dv = Phi^-1_q d(delta q) + Phi^-1_U dU at (q, v = Phi^-1(q, U)): a free joint's d(R^T U_lin) = R^T dU_lin + nu^ d(delta phi).
void velocityDerivative(const Model& model, const VectorXd& q, const VectorXd& v, const Jacobian& dq,
                        const Jacobian& du, Jacobian& dv) {
  dv = du;
  for (const Link& L : model.links()) {
    if (!tangentFreeJoint(L)) continue;
    const int k = L.v_index;
    const Matrix3d R = rotationAt(q, L);
    dv.middleRows<3>(k) = R.transpose() * du.middleRows<3>(k) + skew<double>(v.segment<3>(k)) * dq.middleRows<3>(k + 3);
  }
}

// d(delta q_s) of q_s = advanceConfiguration(q, s) with respect to x, from d(delta q) = [I 0 0] and ds:
// coordinates I and I; spherical E^T and J_r(s) (E = exp(s^)); free (E^T, E^T) and (R_s^T, J_r(s_ang)).
void advancedDerivative(const Model& model, const VectorXd& q_s, const VectorXd& s, const Jacobian& ds, Jacobian& dq_s) {
  dq_s = ds;
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index;
    if (tangentSphericalJoint(L)) {
      const Vector3d phi = s.segment<3>(k);
      dq_s.middleRows<3>(k) = rightJacobian<double>(phi) * ds.middleRows<3>(k);
      dq_s.block<3, 3>(k, k) += expSO3<double>(phi).transpose();
    } else if (tangentFreeJoint(L)) {
      const Vector3d phi = s.segment<3>(k + 3);
      const Matrix3d Et = expSO3<double>(phi).transpose();
      dq_s.middleRows<3>(k) = rotationAt(q_s, L).transpose() * ds.middleRows<3>(k);
      dq_s.middleRows<3>(k + 3) = rightJacobian<double>(phi) * ds.middleRows<3>(k + 3);
      dq_s.block<3, 3>(k, k) += Et;
      dq_s.block<3, 3>(k + 3, k + 3) += Et;
    } else {
      dq_s.block(k, k, L.nv, L.nv).diagonal().array() += 1.0;
    }
  }
}

}  // namespace

RungeKutta4DerivativesData::RungeKutta4DerivativesData(const Model& model)
    : forward(model),
      q_next(model.nq()),
      v_next(model.nv()),
      A(2 * model.nv(), 2 * model.nv()),
      B(2 * model.nv(), model.nv()),
      model_fingerprint(model.structureFingerprint()) {
  const int nv = model.nv();
  for (int i = 0; i < 4; ++i)
    for (auto* m : {&dq[static_cast<size_t>(i)], &dv[static_cast<size_t>(i)], &du[static_cast<size_t>(i)],
                    &dudot[static_cast<size_t>(i)]})
      m->setZero(nv, 3 * nv);
}

void computeRungeKutta4Derivatives(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau,
                                   double h, RungeKutta4DerivativesData& data) {
  model.requireOwnFingerprint(data.model_fingerprint, "RungeKutta4DerivativesData");
  const int nv = model.nv();
  // The step calls the dynamics once per stage, in order; each call also carries that stage's derivatives forward
  // from the previous stages' (the rates and increments it needs are the step's own values up to that stage).
  int stage = 0;
  VectorXd s;
  const auto dynamics = [&](const VectorXd& qi, const VectorXd& vi, VectorXd& ddq) {
    const size_t i = static_cast<size_t>(stage);
    if (stage == 0) {
      data.dq[0].setZero(nv, 3 * nv);
      data.dq[0].leftCols(nv).setIdentity();
      data.dv[0].setZero(nv, 3 * nv);
      data.dv[0].middleCols(nv, nv).setIdentity();
      ratesDerivative(model, qi, vi, data.dq[0], data.dv[0], data.du[0]);
    } else {
      const double ha = h * kRungeKutta4A[i - 1];
      s = ha * data.stages.u[i - 1];
      data.d_increment = ha * data.du[i - 1];
      advancedDerivative(model, qi, s, data.d_increment, data.dq[i]);
      data.du[i] = data.du[0] + ha * data.dudot[i - 1];
      velocityDerivative(model, qi, vi, data.dq[i], data.du[i], data.dv[i]);
    }
    computeForwardDynamicsDerivatives(model, qi, vi, tau, data.forward);
    ddq = data.forward.aba.ddq;
    const auto& F = data.forward.jacobian;
    data.d_acceleration.noalias() = F.leftCols(nv) * data.dq[i];
    data.d_acceleration.noalias() += F.middleCols(nv, nv) * data.dv[i];
    data.d_acceleration.rightCols(nv) += F.rightCols(nv);
    rateDerivativesDerivative(model, qi, vi, ddq, data.dq[i], data.dv[i], data.d_acceleration, data.dudot[i]);
    ++stage;
  };
  rungeKutta4Step(model, q, v, h, dynamics, data.stages, data.q_next, data.v_next);
  // The step: s = h sum_j b_j u_j, U' = U_0 + h sum_j b_j udot_j.
  s.setZero(nv);
  data.d_increment.setZero(nv, 3 * nv);
  Jacobian du_next = data.du[0];
  for (size_t j = 0; j < 4; ++j) {
    const double hb = h * kRungeKutta4B[j];
    s += hb * data.stages.u[j];
    data.d_increment += hb * data.du[j];
    du_next += hb * data.dudot[j];
  }
  Jacobian dq_next, dv_next;
  advancedDerivative(model, data.q_next, s, data.d_increment, dq_next);
  velocityDerivative(model, data.q_next, data.v_next, dq_next, du_next, dv_next);
  data.A << dq_next.leftCols(2 * nv), dv_next.leftCols(2 * nv);
  data.B << dq_next.rightCols(nv), dv_next.rightCols(nv);
}

RolloutData::RolloutData(const Model& model)
    : forward(model),
      lambda_q(model.nv()),
      lambda_v(model.nv()),
      mu(model.nv()),
      product(3 * model.nv()),
      through_q(model.nv()),
      through_v(model.nv()),
      cost_q(model.nv()),
      cost_v(model.nv()) {}

double rolloutCostGradient(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus,
                           double h, const RolloutStateCost& cost, RolloutData& data, VectorXd& grad_start,
                           Eigen::MatrixXd& grad_taus) {
  if (!cost) throw Error("rolloutCostGradient: no state cost given");
  simulateRollout(model, q0, v0, taus, h, data.forward.aba, data.qs, data.vs, data.accelerations);
  const int nv = model.nv();
  const int K = static_cast<int>(taus.cols());
  grad_taus.resize(nv, K);
  const auto stateCost = [&](int k) {
    data.cost_q.setZero();
    data.cost_v.setZero();
    const double c = cost(k, data.qs.col(k), data.vs.col(k), data.cost_q, data.cost_v);
    if (!std::isfinite(c) || !data.cost_q.allFinite() || !data.cost_v.allFinite())
      throw Error("rolloutCostGradient: the state cost at step " + std::to_string(k) + " is not finite");
    return c;
  };
  double total = 0;
  data.lambda_q.setZero();
  data.lambda_v.setZero();
  if (K > 0) {
    total += stateCost(K);
    data.lambda_q = data.cost_q;
    data.lambda_v = data.cost_v;
  }
  VectorXd q, v, tau;
  for (int k = K - 1; k >= 0; --k) {
    q = data.qs.col(k);
    v = data.vs.col(k);
    tau = taus.col(k);
    eulerStepMaps(model, v, data.accelerations.col(k), h, data.maps);
    eulerStepTransposedProducts(model, data.maps, data.lambda_q, data.lambda_v, data.through_q, data.through_v,
                                data.mu);
    forwardDynamicsVectorJacobian(model, q, v, tau, data.mu, data.forward, data.product);
    data.lambda_q = data.through_q + data.product.head(nv);
    data.lambda_v = data.through_v + data.product.segment(nv, nv);
    grad_taus.col(k) = data.product.tail(nv);
    if (k > 0) {
      total += stateCost(k);
      data.lambda_q += data.cost_q;
      data.lambda_v += data.cost_v;
    }
  }
  grad_start.resize(2 * nv);
  grad_start << data.lambda_q, data.lambda_v;
  return total;
}

}  // namespace cmtm
