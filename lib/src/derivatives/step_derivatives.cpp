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

// The transposes of the maps above on co-vectors (reverse mode), accumulating into the outputs.

// lambda_q += Phi_q^T lu, lambda_v += Phi_v^T lu at (q, v).
void ratesTransposed(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& lu, VectorXd& lambda_q,
                     Eigen::Ref<VectorXd> lambda_v) {
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index;
    if (!tangentFreeJoint(L)) {
      lambda_v.segment(k, L.nv) += lu.segment(k, L.nv);
      continue;
    }
    const Vector3d back = rotationAt(q, L).transpose() * lu.segment<3>(k);
    lambda_v.segment<3>(k) += back;
    lambda_v.segment<3>(k + 3) += lu.segment<3>(k + 3);
    lambda_q.segment<3>(k + 3) += skew<double>(v.segment<3>(k)) * back;
  }
}

// lambda_q += Psi_q^T lud, lambda_v += Psi_v^T lud, lambda_a += Psi_a^T lud at (q, v, ddq).
void rateDerivativesTransposed(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq,
                               const VectorXd& lud, VectorXd& lambda_q, VectorXd& lambda_v, VectorXd& lambda_a) {
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index;
    if (!tangentFreeJoint(L)) {
      lambda_a.segment(k, L.nv) += lud.segment(k, L.nv);
      continue;
    }
    const Vector3d nu = v.segment<3>(k), omega = v.segment<3>(k + 3);
    const Vector3d linear = ddq.segment<3>(k) + omega.cross(nu);
    const Vector3d back = rotationAt(q, L).transpose() * lud.segment<3>(k);
    lambda_a.segment<3>(k) += back;
    lambda_a.segment<3>(k + 3) += lud.segment<3>(k + 3);
    lambda_v.segment<3>(k) -= skew<double>(omega) * back;
    lambda_v.segment<3>(k + 3) += skew<double>(nu) * back;
    lambda_q.segment<3>(k + 3) += skew<double>(linear) * back;
  }
}

// lambda_q += (Phi^-1_q)^T lv, lambda_u += (Phi^-1_U)^T lv at (q, v = Phi^-1(q, U)).
void velocityTransposed(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& lv,
                        VectorXd& lambda_q, VectorXd& lambda_u) {
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index;
    if (!tangentFreeJoint(L)) {
      lambda_u.segment(k, L.nv) += lv.segment(k, L.nv);
      continue;
    }
    lambda_u.segment<3>(k) += rotationAt(q, L) * lv.segment<3>(k);
    lambda_u.segment<3>(k + 3) += lv.segment<3>(k + 3);
    lambda_q.segment<3>(k + 3) -= skew<double>(v.segment<3>(k)) * lv.segment<3>(k);
  }
}

// Of q_s = advanceConfiguration(q, s): lambda_q += G_q^T lq_s and ls = G_s^T lq_s.
void advancedTransposed(const Model& model, const VectorXd& q_s, const VectorXd& s, const VectorXd& lq_s,
                        Eigen::Ref<VectorXd> lambda_q, VectorXd& ls) {
  ls = lq_s;
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index;
    if (tangentSphericalJoint(L)) {
      const Vector3d phi = s.segment<3>(k);
      lambda_q.segment<3>(k) += expSO3<double>(phi) * lq_s.segment<3>(k);
      ls.segment<3>(k) = rightJacobian<double>(phi).transpose() * lq_s.segment<3>(k);
    } else if (tangentFreeJoint(L)) {
      const Vector3d phi = s.segment<3>(k + 3);
      const Matrix3d E = expSO3<double>(phi);
      lambda_q.segment<3>(k) += E * lq_s.segment<3>(k);
      lambda_q.segment<3>(k + 3) += E * lq_s.segment<3>(k + 3);
      ls.segment<3>(k) = rotationAt(q_s, L) * lq_s.segment<3>(k);
      ls.segment<3>(k + 3) = rightJacobian<double>(phi).transpose() * lq_s.segment<3>(k + 3);
    } else {
      lambda_q.segment(k, L.nv) += lq_s.segment(k, L.nv);
    }
  }
}

}  // namespace

RungeKutta4AdjointData::RungeKutta4AdjointData(const Model& model)
    : forward(model),
      lambda_qi(model.nv()),
      lambda_vi(model.nv()),
      lambda_a(model.nv()),
      product(3 * model.nv()),
      increment(model.nv()),
      lambda_increment(model.nv()),
      lambda_u_next(model.nv()) {}

void rungeKutta4VectorJacobian(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                               const Eigen::Ref<const VectorXd>& gq, const Eigen::Ref<const VectorXd>& gv,
                               RungeKutta4AdjointData& data, Eigen::Ref<VectorXd> out_q, Eigen::Ref<VectorXd> out_v,
                               Eigen::Ref<VectorXd> out_tau) {
  const int nv = model.nv();
  if (gq.size() != nv || gv.size() != nv || out_q.size() != nv || out_v.size() != nv || out_tau.size() != nv)
    throw Error("rungeKutta4VectorJacobian: co-vectors and outputs must have nv = " + std::to_string(nv) + " entries");
  rungeKutta4Step(model, q, v, tau, h, data.forward.aba, data.stages, data.q_next, data.v_next);
  const RungeKutta4Stages& st = data.stages;
  for (size_t i = 0; i < 4; ++i) {
    data.lambda_u[i].setZero(nv);
    data.lambda_udot[i].setZero(nv);
  }
  out_q.setZero();
  out_v.setZero();
  out_tau.setZero();
  // The step: q' = q (+) s with s = h sum_j b_j U_j, v' = Phi^-1(q', U'), U' = U_0 + h sum_j b_j udot_j.
  VectorXd &s = data.increment, &ls = data.lambda_increment, &lu_next = data.lambda_u_next;
  s.setZero(nv);
  lu_next.setZero(nv);
  for (size_t j = 0; j < 4; ++j) s += h * kRungeKutta4B[j] * st.u[j];
  data.lambda_qi = gq;
  velocityTransposed(model, data.q_next, data.v_next, gv, data.lambda_qi, lu_next);
  advancedTransposed(model, data.q_next, s, data.lambda_qi, out_q, ls);
  for (size_t j = 0; j < 4; ++j) {
    data.lambda_u[j] += h * kRungeKutta4B[j] * ls;
    data.lambda_udot[j] += h * kRungeKutta4B[j] * lu_next;
  }
  data.lambda_u[0] += lu_next;
  // The stages backwards: stage i's adjoints are complete once stages i + 1 .. 3 are done.
  for (int stage = 3; stage >= 0; --stage) {
    const size_t i = static_cast<size_t>(stage);
    data.lambda_qi.setZero(nv);
    data.lambda_vi.setZero(nv);
    data.lambda_a.setZero(nv);
    rateDerivativesTransposed(model, st.q[i], st.v[i], st.ddq[i], data.lambda_udot[i], data.lambda_qi, data.lambda_vi,
                              data.lambda_a);
    forwardDynamicsVectorJacobian(model, st.q[i], st.v[i], tau, data.lambda_a, data.forward, data.product);
    data.lambda_qi += data.product.head(nv);
    data.lambda_vi += data.product.segment(nv, nv);
    out_tau += data.product.tail(nv);
    if (stage == 0) {  // (q_0, v_0) = (q, v)
      out_q += data.lambda_qi;
      out_v += data.lambda_vi;
      break;
    }
    const double ha = h * kRungeKutta4A[i - 1];
    velocityTransposed(model, st.q[i], st.v[i], data.lambda_vi, data.lambda_qi, data.lambda_u[i]);
    data.lambda_u[0] += data.lambda_u[i];                // U_i = U_0 + h a_i udot_{i-1}
    data.lambda_udot[i - 1] += ha * data.lambda_u[i];
    s = ha * st.u[i - 1];                                // q_i = q (+) h a_i U_{i-1}
    advancedTransposed(model, st.q[i], s, data.lambda_qi, out_q, ls);
    data.lambda_u[i - 1] += ha * ls;
  }
  data.lambda_qi.setZero(nv);  // U_0 = Phi(q, v)
  ratesTransposed(model, q, v, data.lambda_u[0], data.lambda_qi, out_v);
  out_q += data.lambda_qi;
}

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
                           Eigen::MatrixXd& grad_taus, Integrator integrator) {
  if (!cost) throw Error("rolloutCostGradient: no state cost given");
  simulateRollout(model, q0, v0, taus, h, data.forward.aba, data.qs, data.vs, data.accelerations, integrator);
  if (integrator == Integrator::RungeKutta4 && !data.rk4) data.rk4 = std::make_unique<RungeKutta4AdjointData>(model);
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
    if (integrator == Integrator::RungeKutta4) {
      rungeKutta4VectorJacobian(model, q, v, tau, h, data.lambda_q, data.lambda_v, *data.rk4, data.through_q,
                                data.through_v, grad_taus.col(k));
      data.lambda_q = data.through_q;
      data.lambda_v = data.through_v;
    } else {
      eulerStepMaps(model, v, data.accelerations.col(k), h, data.maps);
      eulerStepTransposedProducts(model, data.maps, data.lambda_q, data.lambda_v, data.through_q, data.through_v,
                                  data.mu);
      forwardDynamicsVectorJacobian(model, q, v, tau, data.mu, data.forward, data.product);
      data.lambda_q = data.through_q + data.product.head(nv);
      data.lambda_v = data.through_v + data.product.segment(nv, nv);
      grad_taus.col(k) = data.product.tail(nv);
    }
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
