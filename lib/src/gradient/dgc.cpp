#include "cmtm/gradient/dgc.hpp"

namespace cmtm {

DgcData::DgcData(const Model& model)
    : seeds(model),
      eta(static_cast<size_t>(model.numLinks()), Vector6d::Zero()),
      Gamma(eta.size(), Vector18d::Zero()),
      gradient(VectorXd::Zero(3 * model.nv())) {}

namespace {

// bar(h) z = [F x z_w; F x z_v + n x z_w] (docs/theory.md §1), without forming the matrix.
Vector6d applyBar(const Vector6d& h, const Vector6d& z) {
  const Vector3d F = linear(h), n = angular(h);
  return stack<double>(F.cross(angular(z)), F.cross(linear(z)) + n.cross(angular(z)));
}

// M_j^T z for the inertial-force operator of docs/theory.md §5.2, structured (no 6x18 matrix).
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

double dgcGradient(const Model& model, const State& state, const Cost& cost, CmtmData& cmtm, DgcData& dgc) {
  computeCmtmDynamics(model, state, cmtm);
  const double h = evaluateCost(model, cmtm, cost, dgc.seeds);
  dgcGradientFromSeeds(model, state, cmtm, dgc);
  return h;
}

void dgcGradientFromSeeds(const Model& model, const State& state, const CmtmData& c, DgcData& ws) {
  CostSeeds& s = ws.seeds;
  const int N = model.numLinks(), nv = model.nv();
  const bool forces = s.any_joint_force || s.any_wrench || s.g_tau.any();
  const Vector3d g = model.gravity();
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const Cmtm& C = c.oXi[u];
    if (L.nv) s.g_J[u] += c.jet[u].S * s.g_tau.segment(L.v_index, L.nv);  // torques act through g_J = S g_tau
    // Root to leaf (docs/theory.md §6, 5.3): eta_j = g^J_j + jX_lambda eta_lambda; the wrench seed X_j^-1 g^w joins it.
    if (forces) {
      const Vector6d up = L.parent < 0 ? Vector6d::Zero() : c.liXi[u].T.actMotionInverse(ws.eta[static_cast<size_t>(L.parent)]);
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
      const Vector6d gB = bodyGravity<double>(C.T.R, g);
      G += inertialOperatorTranspose(L.inertia, C, gB, z);
    }
    if (forces) G.segment<6>(0) += applyBar(c.f[u], y) - applyBar(c.fJ[u], s.g_J[u]);
  }
  // Leaf to root (docs/theory.md §6): Gamma_j += (lambda X_c^-1)^T Gamma_c; then dh/dxi_j = Sbar_j^T Gamma_j (+ D_j^T g^tau_j).
  for (int j = N - 1; j >= 0; --j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    if (L.parent >= 0) ws.Gamma[static_cast<size_t>(L.parent)] += c.liXi[u].inverse().applyTranspose(ws.Gamma[u]);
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

}  // namespace cmtm
