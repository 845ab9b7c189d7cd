#include "cmtm/gradient/jacobian_route.hpp"

namespace cmtm {

const char* toString(GradientRoute route) {
  switch (route) {
    case GradientRoute::Dgc: return "dgc";
    case GradientRoute::Jacobian: return "jacobian";
    case GradientRoute::Generated: return "generated";
  }
  return "";
}

JacobianRouteData::JacobianRouteData(const Model& model)
    : seeds(model),
      torque_row(6, 3 * model.nv()),
      torque(model.nv(), 3 * model.nv()),
      J6(6, 3 * model.nv()),
      J18(18, 3 * model.nv()),
      gradient(3 * model.nv()) {}

double jacobianRouteGradient(const Model& model, const State& state, const Cost& cost, CmtmData& data,
                             JacobianRouteData& route) {
  computeCmtmDerivatives(model, state, data);
  const double h = evaluateCost(model, data, cost, route.seeds);
  jacobianRouteFromSeeds(model, data, route);
  return h;
}

void jacobianRouteFromSeeds(const Model& model, const CmtmData& data, JacobianRouteData& ws) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  model.requireOwnFingerprint(ws.seeds.model_fingerprint, "JacobianRouteData");
  const CostSeeds& s = ws.seeds;
  VectorXd& gradient = ws.gradient;
  gradient.setZero();
  // Torques: the rows that have a partial (one row as in Fig. 4, or the full Jacobian as in Fig. 5).
  int rows_used = 0, only = -1;
  for (int j = 0; j < model.numLinks(); ++j)
    if (model.link(j).nv && s.g_tau.segment(model.link(j).v_index, model.link(j).nv).any()) {
      ++rows_used;
      only = j;
    }
  if (rows_used == 1) {
    const Link& L = model.link(only);
    auto row = ws.torque_row.topRows(L.nv);
    torqueRowJacobian(model, data, only, row);
    gradient.noalias() += row.transpose() * s.g_tau.segment(L.v_index, L.nv);
  } else if (rows_used > 1) {
    torqueJacobian(model, data, ws.torque);
    gradient.noalias() += ws.torque.transpose() * s.g_tau;
  }
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    if (s.g_J[u].any()) {
      jointForceJacobian(model, data, j, ws.J6);
      gradient.noalias() += ws.J6.transpose() * s.g_J[u];
    }
    if (s.g_f[u].any()) {
      inertialForceJacobian(model, data, j, ws.J6);
      gradient.noalias() += ws.J6.transpose() * s.g_f[u];
    }
    if (s.g_x[u].any() || s.g_v[u].any() || s.g_a[u].any()) {
      linkJacobian(model, data, Frame{std::string(), j, Pose3d::identity()}, ws.J18);
      Vector18d g18;
      g18 << s.g_x[u], s.g_v[u], s.g_a[u];
      gradient.noalias() += ws.J18.transpose() * g18;
    }
  }
  if (s.g_w.any()) {
    wrenchJacobian(model, data, ws.J6);
    gradient.noalias() += ws.J6.transpose() * s.g_w;
  }
}

}  // namespace cmtm
