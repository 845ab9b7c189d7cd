#include "cmtm/dgc.hpp"

namespace cmtm {

DgcWorkspace::DgcWorkspace(const Model& model)
    : cmtm(model),
      seeds(model),
      eta(static_cast<size_t>(model.numLinks()), Vector6d::Zero()),
      Gamma(eta.size(), Vector18d::Zero()),
      gradient(VectorXd::Zero(3 * model.nv())) {}

namespace {

// bar(h) z = [F x z_w; F x z_v + n x z_w] (spec §1), without forming the matrix.
Vector6d applyBar(const Vector6d& h, const Vector6d& z) {
  const Vector3d F = linear(h), n = angular(h);
  return stack<double>(F.cross(angular(z)), F.cross(linear(z)) + n.cross(angular(z)));
}

// M_j^T z for the inertial-force operator of spec §5.2, structured (no 6x18 matrix).
Vector18d inertialOperatorTranspose(const RigidInertia& in, const Cmtm& C, const Vector6d& gB, const Vector6d& z) {
  const Vector6d Mz = in.apply<double>(z);
  const Vector6d Avz = applyBar(in.apply<double>(C.v), z) - in.apply<double>(crossMotion<double>(C.v, z));
  const Vector6d Axz = crossForce<double>(gB, Mz);
  Vector18d r;
  r.segment<6>(0) = Axz - crossForce<double>(C.v, Avz) - crossForce<double>(C.a, Mz);
  r.segment<6>(6) = Avz - crossForce<double>(C.v, Mz);
  r.segment<6>(12) = 2.0 * Mz;
  return r;
}

}  // namespace

double dgcGradient(const Model& model, const State& state, const Cost& cost, DgcWorkspace& ws) {
  computeCmtmDynamics(model, state, ws.cmtm);
  const double h = evaluateCost(model, ws.cmtm, cost, ws.seeds);
  dgcGradientFromSeeds(model, state, ws);
  return h;
}

void dgcGradientFromSeeds(const Model& model, const State& state, DgcWorkspace& ws) {
  CmtmWorkspace& c = ws.cmtm;
  CostSeeds& s = ws.seeds;
  const int N = model.numLinks(), nv = model.nv();
  const bool forces = s.any_joint_force || s.any_wrench || s.g_tau.any();
  const Vector3d g = model.gravity();
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const Cmtm& C = c.world[u];
    if (L.nv) s.g_J[u] += c.jet[u].S * s.g_tau.segment(L.v_index, L.nv);  // torques act through g_J = S g_tau
    // Root to leaf (spec §6, 5.3): eta_j = g^J_j + jX_lambda eta_lambda; the wrench seed X_j^-1 g^w joins it.
    if (forces) {
      const Vector6d up = L.parent < 0 ? Vector6d::Zero() : c.relative[u].T.actMotionInverse(ws.eta[static_cast<size_t>(L.parent)]);
      ws.eta[u] = s.g_J[u] + up;
    }
    const Vector6d y = forces ? Vector6d(ws.eta[u] + C.T.actMotionInverse(s.g_w)) : Vector6d::Zero();
    // gamma_j = L^-T [g^x; g^v; g^a] + M^T (g^f + y) + E0^T (bar(f_j) y - bar(fJ_j) g^J_j)
    Vector18d& G = ws.Gamma[u];
    G.segment<6>(0) = s.g_x[u] - crossForce<double>(C.v, s.g_v[u]) - crossForce<double>(C.a, s.g_a[u]);
    G.segment<6>(6) = s.g_v[u] - crossForce<double>(C.v, s.g_a[u]);
    G.segment<6>(12) = 2.0 * s.g_a[u];
    const Vector6d z = s.g_f[u] + y;
    if (!z.isZero(0.0)) {
      const Vector6d gB = stack<double>(C.T.R.transpose() * g, Vector3d::Zero());
      G += inertialOperatorTranspose(L.inertia, C, gB, z);
    }
    if (forces) G.segment<6>(0) += applyBar(c.f[u], y) - applyBar(c.fJ[u], s.g_J[u]);
  }
  // Leaf to root (spec §6): Gamma_j += (lambda X_c^-1)^T Gamma_c; then dh/dxi_j = Sbar_j^T Gamma_j (+ D_j^T g^tau_j).
  for (int j = N - 1; j >= 0; --j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    if (L.parent >= 0) ws.Gamma[static_cast<size_t>(L.parent)] += c.relative[u].inverse().applyTranspose(ws.Gamma[u]);
    const int n = L.nv;
    if (n == 0) continue;
    const JointJetMap& Sbar = c.jet[u].Sbar;
    for (int k = 0; k < 3; ++k)
      ws.gradient.segment(k * nv + L.v_index, n).noalias() = Sbar.middleCols(k * n, n).transpose() * ws.Gamma[u];
    if (L.param == Parameterization::Coordinates && (L.type == JointType::Spherical || L.type == JointType::Free)) {
      computeTorqueCorrection(L, state.q.data() + L.q_index, c.fJ[u], ws.D);
      ws.gradient.segment(L.v_index, n).noalias() += ws.D.transpose() * s.g_tau.segment(L.v_index, n);
    }
  }
}

JacobianRouteWorkspace::JacobianRouteWorkspace(const Model& model)
    : cmtm(model),
      seeds(model),
      torque_row(6, 3 * model.nv()),
      torque(model.nv(), 3 * model.nv()),
      J6(6, 3 * model.nv()),
      J18(18, 3 * model.nv()),
      gradient(3 * model.nv()) {}

double jacobianRouteGradient(const Model& model, const State& state, const Cost& cost, JacobianRouteWorkspace& ws) {
  computeCmtmDerivatives(model, state, ws.cmtm);
  const double h = evaluateCost(model, ws.cmtm, cost, ws.seeds);
  jacobianRouteFromSeeds(model, ws);
  return h;
}

void jacobianRouteFromSeeds(const Model& model, JacobianRouteWorkspace& ws) {
  const CostSeeds& s = ws.seeds;
  const CmtmWorkspace& c = ws.cmtm;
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
    torqueRowJacobian(model, c, only, row);
    gradient.noalias() += row.transpose() * s.g_tau.segment(L.v_index, L.nv);
  } else if (rows_used > 1) {
    torqueJacobian(model, c, ws.torque);
    gradient.noalias() += ws.torque.transpose() * s.g_tau;
  }
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    if (s.g_J[u].any()) {
      jointForceJacobian(model, c, j, ws.J6);
      gradient.noalias() += ws.J6.transpose() * s.g_J[u];
    }
    if (s.g_f[u].any()) {
      inertialForceJacobian(model, c, j, ws.J6);
      gradient.noalias() += ws.J6.transpose() * s.g_f[u];
    }
    if (s.g_x[u].any() || s.g_v[u].any() || s.g_a[u].any()) {
      linkJacobian(model, c, Frame{std::string(), j, Pose3d::identity()}, ws.J18);
      Vector18d g18;
      g18 << s.g_x[u], s.g_v[u], s.g_a[u];
      gradient.noalias() += ws.J18.transpose() * g18;
    }
  }
  if (s.g_w.any()) {
    wrenchJacobian(model, c, ws.J6);
    gradient.noalias() += ws.J6.transpose() * s.g_w;
  }
}

}  // namespace cmtm
