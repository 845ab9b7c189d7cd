#include "cmtm/gradient/dgc.hpp"

#include <cstdint>
#include <cstring>

#include "cmtm/core/error.hpp"

namespace cmtm {

DgcData::DgcData(const Model& model)
    : seeds(model),
      eta(static_cast<size_t>(model.numLinks()), Vector6d::Zero()),
      Gamma(eta.size(), Vector18d::Zero()),
      eta_live(eta.size(), 0),
      gamma_live(eta.size(), 0),
      gradient(VectorXd::Zero(3 * model.nv())) {}

namespace {

// M_j^T z for the inertial-force operator of docs/theory.md §5.2, structured (no 6x18 matrix), with the momentum
// h = M v of the light pass: A_a^T z = M z, A_v^T z = bar(h) z - M (v x z), A_x^T z = g_B x* (M z), and
// M^T z = [A_x^T z - v x* (A_v^T z) - a x* (M z); A_v^T z - v x* (M z); 2 M z] (derivations.md). Written on
// 3-vectors (linear parts F, angular parts n) to keep the 19 cross products free of 6-vector temporaries.
CMTM_INLINE Vector18d inertialOperatorTranspose(const RigidInertia& in, const Cmtm& C, const Vector6d& h,
                                                const Vector3d& gB, const Vector6d& z) {
  const Vector3d zv = linear(z), zw = angular(z), nu = linear(C.v), w = angular(C.v);
  const Vector3d al = linear(C.a), aw = angular(C.a), hF = linear(h), hn = angular(h);
  const Vector3d& c = in.com;
  // M z and M (v x z), M y = [m (y_v + y_w x c); I_c y_w + c x m (y_v + y_w x c)]
  const Vector3d MzF = in.mass * (zv + zw.cross(c));
  const Vector3d Mzn = in.inertia_com * zw + c.cross(MzF);
  const Vector3d uv = w.cross(zv) + nu.cross(zw), uw = w.cross(zw);
  const Vector3d MuF = in.mass * (uv + uw.cross(c));
  const Vector3d Mun = in.inertia_com * uw + c.cross(MuF);
  // A_v^T z = bar(h) z - M (v x z)
  const Vector3d AF = hF.cross(zw) - MuF;
  const Vector3d An = hF.cross(zv) + hn.cross(zw) - Mun;
  Vector18d r;
  r.segment<3>(0) = -w.cross(AF) - aw.cross(MzF);
  r.segment<3>(3) = -nu.cross(AF) - w.cross(An) + (gB - al).cross(MzF) - aw.cross(Mzn);
  r.segment<3>(6) = AF - w.cross(MzF);
  r.segment<3>(9) = An - nu.cross(MzF) - w.cross(Mzn);
  r.segment<3>(12) = 2.0 * MzF;
  r.segment<3>(15) = 2.0 * Mzn;
  return r;
}

// Whether any entry of the 6-vectors is not +0.0, by OR-ing their bits (the compiler vectorizes it) where Eigen's
// any() compares entry by entry. A -0.0 counts as set: it only costs the terms it would have skipped, never a wrong
// result.
template <class... V>
CMTM_INLINE bool anyBitsSet(const V&... vectors) {
  std::uint64_t bits = 0;
  for (int k = 0; k < 6; ++k) {
    for (const Vector6d* v : {&vectors...}) {
      std::uint64_t word;
      std::memcpy(&word, v->data() + k, sizeof word);
      bits |= word;
    }
  }
  return bits != 0;
}

// w e_K x* f = [w e_K x f_F; w e_K x f_n] for an angular motion along +-e_K (e_K x x = x_I e_J - x_J e_I, (K, I, J)
// cyclic): four products where crossForce takes eighteen.
template <int K>
CMTM_INLINE Vector6d axisCrossForce(double w, const Vector6d& f) {
  constexpr int I = (K + 1) % 3, J = (K + 2) % 3;
  Vector6d r;
  r[K] = 0.0;
  r[I] = -w * f[J];
  r[J] = w * f[I];
  r[3 + K] = 0.0;
  r[3 + I] = -w * f[3 + J];
  r[3 + J] = w * f[3 + I];
  return r;
}

// (liXi^-1)^T G, the co-jet passed to the parent (Cmtm::applyInverseTranspose), for a revolute joint about +-e_K:
// liXi's v = nu and a = nudot are angular along e_K (coordinateAxisJointPlacement), and each of its four v x* and
// a x* is axisCrossForce.
template <int K>
CMTM_INLINE Vector18d coordinateAxisCoJetToParent(const Cmtm& X, const Vector18d& G) {
  const double w = X.v[3 + K], al = X.a[3 + K];
  const Vector6d g1 = G.segment<6>(6), g2 = G.segment<6>(12);
  const Vector6d vg2 = axisCrossForce<K>(w, g2);
  const Vector6d c0 =
      G.segment<6>(0) + axisCrossForce<K>(w, g1) + 0.5 * (axisCrossForce<K>(al, g2) + axisCrossForce<K>(w, vg2));
  return X.applyForceTransforms(c0, g1 + vg2, g2);
}

CMTM_INLINE Vector18d coJetToParent(const Link& L, const Cmtm& X, const Vector18d& G) {
  switch (L.axis_coordinate) {
    case 0: return coordinateAxisCoJetToParent<0>(X, G);
    case 1: return coordinateAxisCoJetToParent<1>(X, G);
    case 2: return coordinateAxisCoJetToParent<2>(X, G);
    default: return X.applyInverseTranspose(G);
  }
}

}  // namespace

double dgcGradient(const Model& model, const State& state, const Cost& cost, CmtmData& data, DgcData& dgc) {
  computeCmtmDynamics(model, state, data);
  const double h = evaluateCost(model, data, cost, dgc.seeds);
  dgcGradientFromSeeds(model, state, data, dgc);
  return h;
}

void torqueRowAdjoint(const Model& model, const State& state, int link, CmtmData& data, DgcData& dgc,
                      Eigen::Ref<Eigen::MatrixXd> out) {
  const Link& L = model.link(link);
  if (out.rows() != L.nv || out.cols() != 3 * model.nv())
    throw Error("torqueRowAdjoint: output must be " + std::to_string(L.nv) + " x " + std::to_string(3 * model.nv()));
  computeCmtmDynamics(model, state, data);
  for (int r = 0; r < L.nv; ++r) {
    dgc.seeds.clear();
    dgc.seeds.g_tau[L.v_index + r] = 1.0;
    dgcGradientFromSeeds(model, state, data, dgc);
    out.row(r) = dgc.gradient.transpose();
  }
}

void dgcGradientFromSeeds(const Model& model, const State& state, const CmtmData& data, DgcData& ws) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  model.requireOwnFingerprint(ws.seeds.model_fingerprint, "DgcData");
  CostSeeds& s = ws.seeds;
  const int N = model.numLinks(), nv = model.nv();
  const bool wrench = s.any_wrench || s.g_w.any();
  const bool forces = s.any_joint_force || wrench || s.g_tau.any();
  const Vector3d g = model.gravity();
  // Root to leaf: the seeds gamma_j (docs/theory.md §6), with the joint-force recursion eta_j = g^J_j + jX_lambda
  // eta_lambda and the wrench seed X_j^-1 g^w folded into y_j. Zero seeds cost nothing but a test.
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const Cmtm& C = data.oXi[u];
    if (L.nv == 1)  // torques act through g^J = S g^tau
      s.g_J[u] += data.jet[u].S.col(0) * s.g_tau[L.v_index];
    else if (L.nv)
      s.g_J[u] += data.jet[u].S * s.g_tau.segment(L.v_index, L.nv);
    // gamma_j = M^T (g^f + y) + E0^T (bar(f_j) y - bar(fJ_j) g^J_j) + L^-T [g^x; g^v; g^a], written straight into
    // Gamma_j; terms whose seeds are zero are skipped.
    Vector18d& G = ws.Gamma[u];
    Vector6d z = s.g_f[u];
    Vector6d frame_terms = Vector6d::Zero();  // E0^T (bar(f_j) y - bar(fJ_j) g^J_j)
    bool live = false;                        // whether gamma_j may be non-zero
    ws.eta_live[u] = 0;
    if (forces) {
      const bool g_J = anyBitsSet(s.g_J[u]);
      if (L.parent >= 0 && ws.eta_live[static_cast<size_t>(L.parent)]) {
        ws.eta[u] = s.g_J[u] + data.liXi[u].T.actMotionInverse(ws.eta[static_cast<size_t>(L.parent)]);
        ws.eta_live[u] = 1;
      } else {
        ws.eta[u] = s.g_J[u];
        ws.eta_live[u] = g_J;
      }
      if (ws.eta_live[u] || wrench) {
        const Vector6d y = wrench ? Vector6d(ws.eta[u] + C.T.actMotionInverse(s.g_w)) : ws.eta[u];
        z += y;
        frame_terms = applyForceBar(data.f[u], y);
        live = true;
      }
      if (g_J) frame_terms -= applyForceBar(data.fJ[u], s.g_J[u]);
    }
    if (anyBitsSet(z)) {
      G = inertialOperatorTranspose(L.inertia, C, data.h[u], Vector3d(C.T.R.transpose() * g), z);
      G.segment<6>(0) += frame_terms;
      live = true;
    } else {
      G.setZero();
      G.segment<6>(0) = frame_terms;
      live = live || frame_terms.any();
    }
    if (anyBitsSet(s.g_x[u], s.g_v[u], s.g_a[u])) {
      live = true;
      G.segment<6>(0) += s.g_x[u] - crossForce<double>(C.v, s.g_v[u]) - crossForce<double>(C.a, s.g_a[u]);
      G.segment<6>(6) += s.g_v[u] - crossForce<double>(C.v, s.g_a[u]);
      G.segment<6>(12) += 2.0 * s.g_a[u];
    }
    ws.gamma_live[u] = live;
  }
  // Leaf to root (docs/theory.md §6): Gamma_lambda += (liXi_j^-1)^T Gamma_j; dh/dxi_j = Sbar_j^T Gamma_j (+ D_j^T g^tau_j).
  for (int j = N - 1; j >= 0; --j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const Vector18d& G = ws.Gamma[u];
    const int n = L.nv;
    if (!ws.gamma_live[u]) {  // Gamma_j = 0: nothing to propagate, a zero gradient block
      for (int k = 0; k < 3; ++k) ws.gradient.segment(k * nv + L.v_index, n).setZero();
      continue;
    }
    if (L.parent >= 0) {
      ws.Gamma[static_cast<size_t>(L.parent)] += coJetToParent(L, data.liXi[u], G);
      ws.gamma_live[static_cast<size_t>(L.parent)] = 1;
    }
    if (n == 0) continue;
    if (L.axis_coordinate >= 0) {  // Sbar = diag(S, S, S/2), S = [0; +-e_k]
      const int k = L.axis_coordinate;
      const double sign = L.axis[k];
      ws.gradient[L.v_index] = sign * G[3 + k];
      ws.gradient[nv + L.v_index] = sign * G[9 + k];
      ws.gradient[2 * nv + L.v_index] = 0.5 * sign * G[15 + k];
      continue;
    }
    if (isConstantAxisJoint(L)) {  // Sbar = diag(S, S, S/2)
      const Eigen::Map<const Vector6d> S(data.jet[u].S.data());
      ws.gradient[L.v_index] = S.dot(G.segment<6>(0));
      ws.gradient[nv + L.v_index] = S.dot(G.segment<6>(6));
      ws.gradient[2 * nv + L.v_index] = 0.5 * S.dot(G.segment<6>(12));
      continue;
    }
    if (isTangentJoint(L)) {
      // Sbar^T Gamma = blkdiag(S, S, S)^T L(nu, nudot)^T Gamma with L^T Gamma = [G0 + nu x* G1 + 1/2 (nudot x* G2 +
      // nu x* (nu x* G2)); G1 + 1/2 nu x* G2; 1/2 G2] (docs/theory.md §2.3, §3.2); S = I or [0; I].
      const Vector6d &nu = data.joint[u].nu, &nudot = data.joint[u].nudot;
      const Vector6d G1 = G.segment<6>(6), G2 = G.segment<6>(12);
      const Vector6d nG2 = crossForce<double>(nu, G2);
      const Vector6d b0 = G.segment<6>(0) + crossForce<double>(nu, G1) +
                          0.5 * (crossForce<double>(nudot, G2) + crossForce<double>(nu, nG2));
      const Vector6d b1 = G1 + 0.5 * nG2;
      ws.gradient.segment(L.v_index, n) = b0.tail(n);
      ws.gradient.segment(nv + L.v_index, n) = b1.tail(n);
      ws.gradient.segment(2 * nv + L.v_index, n) = 0.5 * G2.tail(n);
      continue;
    }
    const JointJetMap& Sbar = data.jet[u].Sbar;
    for (int k = 0; k < 3; ++k)
      ws.gradient.segment(k * nv + L.v_index, n).noalias() = Sbar.middleCols(k * n, n).transpose() * G;
    if (hasTorqueCorrection(L)) {
      computeTorqueCorrection(L, state.q.data() + L.q_index, data.fJ[u], ws.D);
      ws.gradient.segment(L.v_index, n).noalias() += ws.D.transpose() * s.g_tau.segment(L.v_index, n);
    }
  }
}

}  // namespace cmtm
