// The semi-implicit Euler step and its per-joint linear maps (docs/theory.md §14).
#include "cmtm/dynamics/simulation_step.hpp"

#include <cmath>
#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/multibody/configuration.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

bool coordinateRule(const Link& L) {
  return L.param == Parameterization::Coordinates || L.type == JointType::Revolute || L.type == JointType::Prismatic;
}

}  // namespace

void validateStepSize(double h) {
  if (!std::isfinite(h) || !(h > 0)) throw Error("h: the step size must be finite and positive, got " + formatNumber(h));
}

void eulerStepKinematics(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq, double h,
                         VectorXd& q_next, VectorXd& v_next) {
  q_next = q;
  v_next.resize(model.nv());
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index, iq = L.q_index;
    if (coordinateRule(L)) {
      v_next.segment(k, L.nv) = v.segment(k, L.nv) + h * ddq.segment(k, L.nv);
      q_next.segment(iq, L.nq) = q.segment(iq, L.nq) + h * v_next.segment(k, L.nv);
    } else if (L.type == JointType::Spherical) {
      v_next.segment<3>(k) = v.segment<3>(k) + h * ddq.segment<3>(k);
      rotateQuaternion(q.data() + iq, h * v_next.segment<3>(k), q_next.data() + iq);
    } else {  // tangent free: MuJoCo's world-frame linear velocity, in our body-frame variables
      const Vector3d nu = v.segment<3>(k), omega = v.segment<3>(k + 3);
      const Vector3d omega_next = omega + h * ddq.segment<3>(k + 3);
      const Vector3d w = nu + h * (ddq.segment<3>(k) + omega.cross(nu));
      const Matrix3d R = quaternionToRotation<double>(q.data() + iq + 3);
      q_next.segment<3>(iq) = q.segment<3>(iq) + h * (R * w);
      rotateQuaternion(q.data() + iq + 3, h * omega_next, q_next.data() + iq + 3);
      v_next.segment<3>(k) = expSO3<double>(Vector3d(h * omega_next)).transpose() * w;
      v_next.segment<3>(k + 3) = omega_next;
    }
  }
}

void semiImplicitEulerStep(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                           AbaData& data, VectorXd& q_next, VectorXd& v_next) {
  validateStepSize(h);
  const VectorXd& ddq = forwardDynamics(model, q, v, tau, data);
  eulerStepKinematics(model, q, v, ddq, h, q_next, v_next);
}

void eulerStepMaps(const Model& model, const VectorXd& v, const VectorXd& ddq, double h, EulerStepMaps& maps) {
  const size_t n = static_cast<size_t>(model.numLinks());
  for (std::vector<Matrix6d>* m : {&maps.Pq, &maps.Qv, &maps.Qa, &maps.Vv, &maps.Va}) m->resize(n);
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    const size_t ui = static_cast<size_t>(i);
    Matrix6d &Pq = maps.Pq[ui], &Qv = maps.Qv[ui], &Qa = maps.Qa[ui], &Vv = maps.Vv[ui], &Va = maps.Va[ui];
    for (Matrix6d* m : {&Pq, &Qv, &Qa, &Vv, &Va}) m->setZero();
    if (L.nv == 0) continue;
    const int k = L.v_index;
    if (coordinateRule(L)) {
      const int n_j = L.nv;
      Pq.topLeftCorner(n_j, n_j).setIdentity();
      Vv.topLeftCorner(n_j, n_j).setIdentity();
      Qv.topLeftCorner(n_j, n_j).diagonal().setConstant(h);
      Va.topLeftCorner(n_j, n_j).diagonal().setConstant(h);
      Qa.topLeftCorner(n_j, n_j).diagonal().setConstant(h * h);
    } else if (L.type == JointType::Spherical) {
      const Vector3d u = h * (v.segment<3>(k) + h * ddq.segment<3>(k));
      const Matrix3d J = rightJacobian<double>(u);
      Pq.topLeftCorner<3, 3>() = expSO3<double>(u).transpose();
      Qv.topLeftCorner<3, 3>() = h * J;
      Qa.topLeftCorner<3, 3>() = h * h * J;
      Vv.topLeftCorner<3, 3>().setIdentity();
      Va.topLeftCorner<3, 3>().diagonal().setConstant(h);
    } else {  // tangent free, docs/theory.md §14
      const Vector3d nu = v.segment<3>(k), omega = v.segment<3>(k + 3);
      const Vector3d omega_next = omega + h * ddq.segment<3>(k + 3);
      const Vector3d w = nu + h * (ddq.segment<3>(k) + omega.cross(nu));
      const Vector3d u = h * omega_next;
      const Matrix3d Et = expSO3<double>(u).transpose(), J = rightJacobian<double>(u);
      const Vector3d nu_next = Et * w;
      const Matrix3d I = Matrix3d::Identity();
      const Matrix3d dw_dnu = I + h * skew<double>(omega), dw_domega = -h * skew<double>(nu);
      const Matrix3d spin = skew<double>(nu_next) * J;  // d nu' / d omega' / h through E^T
      Pq.block<3, 3>(0, 0) = Et;
      Pq.block<3, 3>(0, 3) = -h * Et * skew<double>(w);
      Pq.block<3, 3>(3, 3) = Et;
      Qv.block<3, 3>(0, 0) = h * Et * dw_dnu;
      Qv.block<3, 3>(0, 3) = h * Et * dw_domega;
      Qv.block<3, 3>(3, 3) = h * J;
      Qa.block<3, 3>(0, 0) = h * h * Et;
      Qa.block<3, 3>(3, 3) = h * h * J;
      Vv.block<3, 3>(0, 0) = Et * dw_dnu;
      Vv.block<3, 3>(0, 3) = Et * dw_domega + h * spin;
      Vv.block<3, 3>(3, 3) = I;
      Va.block<3, 3>(0, 0) = h * Et;
      Va.block<3, 3>(0, 3) = h * h * spin;
      Va.block<3, 3>(3, 3) = h * I;
    }
  }
}

void eulerStepTransposedProducts(const Model& model, const EulerStepMaps& maps, const Eigen::Ref<const VectorXd>& gq,
                                 const Eigen::Ref<const VectorXd>& gv, Eigen::Ref<VectorXd> out_q,
                                 Eigen::Ref<VectorXd> out_v, Eigen::Ref<VectorXd> out_ddq) {
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& L = model.link(i);
    if (L.nv == 0) continue;
    const size_t ui = static_cast<size_t>(i);
    const int k = L.v_index, n = L.nv;
    const auto a = gq.segment(k, n), b = gv.segment(k, n);
    out_q.segment(k, n).noalias() = maps.Pq[ui].topLeftCorner(n, n).transpose() * a;
    out_v.segment(k, n).noalias() = maps.Qv[ui].topLeftCorner(n, n).transpose() * a;
    out_v.segment(k, n).noalias() += maps.Vv[ui].topLeftCorner(n, n).transpose() * b;
    out_ddq.segment(k, n).noalias() = maps.Qa[ui].topLeftCorner(n, n).transpose() * a;
    out_ddq.segment(k, n).noalias() += maps.Va[ui].topLeftCorner(n, n).transpose() * b;
  }
}


const char* integratorName(Integrator integrator) {
  return integrator == Integrator::RungeKutta4 ? "rk4" : "euler";
}

std::optional<Integrator> parseIntegrator(const std::string& name) {
  if (name == "euler") return Integrator::SemiImplicitEuler;
  if (name == "rk4") return Integrator::RungeKutta4;
  return std::nullopt;
}

namespace {

bool tangentFree(const Link& L) { return L.nv > 0 && !coordinateRule(L) && L.type == JointType::Free; }

}  // namespace

void integrationRates(const Model& model, const VectorXd& q, const VectorXd& v, VectorXd& u) {
  u = v;
  for (const Link& L : model.links()) {
    if (!tangentFree(L)) continue;
    const Matrix3d R = quaternionToRotation<double>(q.data() + L.q_index + 3);
    u.segment<3>(L.v_index) = R * v.segment<3>(L.v_index);
  }
}

void integrationRateDerivatives(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq,
                                VectorXd& udot) {
  udot = ddq;
  for (const Link& L : model.links()) {
    if (!tangentFree(L)) continue;
    const int k = L.v_index;
    const Matrix3d R = quaternionToRotation<double>(q.data() + L.q_index + 3);
    const Vector3d nu = v.segment<3>(k), omega = v.segment<3>(k + 3);
    udot.segment<3>(k) = R * (ddq.segment<3>(k) + omega.cross(nu));
  }
}

void velocityFromRates(const Model& model, const VectorXd& q, const VectorXd& u, VectorXd& v) {
  v = u;
  for (const Link& L : model.links()) {
    if (!tangentFree(L)) continue;
    const Matrix3d R = quaternionToRotation<double>(q.data() + L.q_index + 3);
    v.segment<3>(L.v_index) = R.transpose() * u.segment<3>(L.v_index);
  }
}

void advanceConfiguration(const Model& model, const VectorXd& q, const VectorXd& s, VectorXd& q_next) {
  q_next = q;
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    const int k = L.v_index, iq = L.q_index;
    if (coordinateRule(L)) {
      q_next.segment(iq, L.nq) += s.segment(k, L.nv);
    } else if (L.type == JointType::Spherical) {
      rotateQuaternion(q.data() + iq, s.segment<3>(k), q_next.data() + iq);
    } else {
      q_next.segment<3>(iq) += s.segment<3>(k);
      rotateQuaternion(q.data() + iq + 3, s.segment<3>(k + 3), q_next.data() + iq + 3);
    }
  }
}

void rungeKutta4Step(const Model& model, const VectorXd& q, const VectorXd& v, double h, const StepDynamics& dynamics,
                     RungeKutta4Stages& stages, VectorXd& q_next, VectorXd& v_next) {
  validateStepSize(h);
  const auto evaluate = [&](int i) {
    dynamics(stages.q[i], stages.v[i], stages.ddq[i]);
    integrationRateDerivatives(model, stages.q[i], stages.v[i], stages.ddq[i], stages.udot[i]);
  };
  stages.q[0] = q;
  stages.v[0] = v;
  integrationRates(model, q, v, stages.u[0]);
  evaluate(0);
  VectorXd s;
  for (int i = 1; i < 4; ++i) {
    const double ha = h * kRungeKutta4A[static_cast<size_t>(i - 1)];
    s = ha * stages.u[i - 1];
    advanceConfiguration(model, q, s, stages.q[i]);
    stages.u[i] = stages.u[0] + ha * stages.udot[i - 1];
    velocityFromRates(model, stages.q[i], stages.u[i], stages.v[i]);
    evaluate(i);
  }
  s.setZero(model.nv());
  VectorXd u_next = stages.u[0];
  for (int j = 0; j < 4; ++j) {
    const double hb = h * kRungeKutta4B[static_cast<size_t>(j)];
    s += hb * stages.u[j];
    u_next += hb * stages.udot[j];
  }
  advanceConfiguration(model, q, s, q_next);
  velocityFromRates(model, q_next, u_next, v_next);
}

void rungeKutta4Step(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                     AbaData& data, RungeKutta4Stages& stages, VectorXd& q_next, VectorXd& v_next) {
  const auto dynamics = [&](const VectorXd& qi, const VectorXd& vi, VectorXd& ddq) {
    ddq = forwardDynamics(model, qi, vi, tau, data);
  };
  rungeKutta4Step(model, q, v, h, dynamics, stages, q_next, v_next);
}

void simulateRollout(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus, double h,
                     AbaData& data, Eigen::MatrixXd& qs, Eigen::MatrixXd& vs, Eigen::MatrixXd& accelerations,
                     Integrator integrator) {
  validateStepSize(h);
  if (taus.rows() != model.nv())
    throw Error("taus: expected " + std::to_string(model.nv()) + " rows (one torque vector per column), got " +
                std::to_string(taus.rows()));
  const Eigen::Index K = taus.cols();
  qs.resize(model.nq(), K + 1);
  vs.resize(model.nv(), K + 1);
  accelerations.resize(model.nv(), K);
  qs.col(0) = q0;
  vs.col(0) = v0;
  VectorXd q = q0, v = v0, tau, q_next, v_next;
  RungeKutta4Stages stages;
  for (Eigen::Index k = 0; k < K; ++k) {
    tau = taus.col(k);
    try {
      if (integrator == Integrator::RungeKutta4) {
        rungeKutta4Step(model, q, v, tau, h, data, stages, q_next, v_next);
        accelerations.col(k) = stages.ddq[0];
      } else {
        semiImplicitEulerStep(model, q, v, tau, h, data, q_next, v_next);
        accelerations.col(k) = data.ddq;
      }
    } catch (const Error& e) {
      throw Error("rollout step " + std::to_string(k) + ": " + e.what());
    }
    q = q_next;
    v = v_next;
    qs.col(k + 1) = q;
    vs.col(k + 1) = v;
  }
}

}  // namespace cmtm
