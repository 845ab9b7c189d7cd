#include "cmtm/dynamics/simulation_step.hpp"

#include <cmath>
#include <string>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/multibody/configuration.hpp"

namespace cmtm {

void validateStepSize(double h) {
  if (!std::isfinite(h) || !(h > 0)) throw Error("h: the step size must be finite and positive, got " + formatNumber(h));
}

void semiImplicitEulerStep(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                           AbaData& data, VectorXd& q_next, VectorXd& v_next) {
  validateStepSize(h);
  const VectorXd& ddq = forwardDynamics(model, q, v, tau, data);
  v_next = v + h * ddq;
  q_next = eulerConfigurationUpdate(model, q, h * v_next);
}

void simulateRollout(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus, double h,
                     AbaData& data, Eigen::MatrixXd& qs, Eigen::MatrixXd& vs) {
  validateStepSize(h);
  if (taus.rows() != model.nv())
    throw Error("taus: expected " + std::to_string(model.nv()) + " rows (one torque vector per column), got " +
                std::to_string(taus.rows()));
  const Eigen::Index K = taus.cols();
  qs.resize(model.nq(), K + 1);
  vs.resize(model.nv(), K + 1);
  qs.col(0) = q0;
  vs.col(0) = v0;
  VectorXd q = q0, v = v0, tau, q_next, v_next;
  for (Eigen::Index k = 0; k < K; ++k) {
    tau = taus.col(k);
    try {
      semiImplicitEulerStep(model, q, v, tau, h, data, q_next, v_next);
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
