// Derivatives of the semi-implicit Euler step and the discrete adjoint of a rollout (docs/theory.md §14).
#include "cmtm/derivatives/step_derivatives.hpp"

#include <string>

#include "cmtm/core/error.hpp"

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
