// Definitions of the reference dynamics templates. Include only in the .cpp that instantiates a scalar type.
#pragma once

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"

namespace cmtm {

template <class S>
RneaData<S>::RneaData(const Model& model)
    : joint(static_cast<size_t>(model.numLinks())),
      liMi(joint.size()),
      oMi(joint.size()),
      v(joint.size(), Vec6<S>::Zero()),
      a(joint.size(), Vec6<S>::Zero()),
      f(joint.size(), Vec6<S>::Zero()),
      fJ(joint.size(), Vec6<S>::Zero()),
      tau(VecX<S>::Zero(model.nv())) {}

namespace detail {
template <class S>
void checkSizes(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq, const VecX<S>& delta) {
  if (q.size() != model.nq() || dq.size() != model.nv() || ddq.size() != model.nv() ||
      (delta.size() != 0 && delta.size() != model.nv()))
    throw Error("state size mismatch: model '" + model.name() + "' has nq = " + std::to_string(model.nq()) +
                ", nv = " + std::to_string(model.nv()));
}
// docs/theory.md §4, leaf to root: f^J_lambda += lambdaX_j^* f^J_j, the world wrench at the roots, tau_j = S_j^T f^J_j.
// Uses liMi, joint, fJ (starting as f); fills fJ, tau, fw. Shared by the reference and the RNEA unit.
template <class S>
void forceBackwardPass(const Model& model, RneaData<S>& ws) {
  ws.fw.setZero();
  for (int j = model.numLinks() - 1; j >= 0; --j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    if (L.parent >= 0)
      ws.fJ[static_cast<size_t>(L.parent)] += ws.liMi[u].actForce(ws.fJ[u]);
    else
      ws.fw += ws.liMi[u].actForce(ws.fJ[u]);  // a root's pose in the world is its liMi
    projectJointForce<S>(L, ws.joint[u], ws.fJ[u], ws.tau.data() + L.v_index);
  }
}
}  // namespace detail

// docs/theory.md §3.1: v_j = jX_p v_p + nu_j, a_j = jX_p a_p + nudot_j + v_j x nu_j.
template <class S>
void referenceForwardKinematics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq,
                                const VecX<S>& delta, RneaData<S>& ws) {
  detail::checkSizes(model, q, dq, ddq, delta);
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    const size_t u = static_cast<size_t>(j);
    JointMotion<S>& m = ws.joint[u];
    computeJointMotion<S>(L, q.data() + L.q_index, dq.data() + L.v_index, ddq.data() + L.v_index,
                          delta.size() ? delta.data() + L.v_index : nullptr, m);
    ws.liMi[u] = L.offset.template cast<S>() * m.T;
    if (L.parent < 0) {
      ws.oMi[u] = ws.liMi[u];
      ws.v[u] = m.nu;
      ws.a[u] = m.nudot;
    } else {
      const size_t p = static_cast<size_t>(L.parent);
      ws.oMi[u] = ws.oMi[p] * ws.liMi[u];
      ws.v[u] = ws.liMi[u].actMotionInverse(ws.v[p]) + m.nu;
      ws.a[u] = ws.liMi[u].actMotionInverse(ws.a[p]) + m.nudot + crossMotion<S>(ws.v[u], m.nu);
    }
  }
}

namespace detail {
// docs/theory.md §4: f_j = M_j(a_j - g_j) + v_j x* M_j v_j;  f^J_j = f_j + sum_c X*_c f^J_c;  tau_j = S_j^T f^J_j,
// in the gravity field `gravity` (the model's, or zero for the columns of the mass matrix).
template <class S>
void referenceInverseDynamicsIn(const Model& model, const Vector3d& gravity, const VectorXd& q, const VecX<S>& dq,
                                const VecX<S>& ddq, const VecX<S>& delta, RneaData<S>& ws) {
  referenceForwardKinematics<S>(model, q, dq, ddq, delta, ws);
  const Vec3<S> g = gravity.cast<S>();
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    const RigidInertia& M = model.link(j).inertia;
    const Vec6<S> gj = bodyGravity<S>(ws.oMi[u].R, g);
    ws.f[u] = M.apply<S>(Vec6<S>(ws.a[u] - gj)) + crossForce<S>(ws.v[u], M.apply<S>(ws.v[u]));
    ws.fJ[u] = ws.f[u];
  }
  forceBackwardPass<S>(model, ws);
}
}  // namespace detail

template <class S>
void referenceInverseDynamics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq,
                              const VecX<S>& delta, RneaData<S>& ws) {
  detail::referenceInverseDynamicsIn<S>(model, model.gravity(), q, dq, ddq, delta, ws);
}

// docs/theory.md §13, the reference route: b = RNEA(q, dq, 0) with gravity, column k of M = RNEA(q, 0, e_k) without
// gravity (exact, no difference of two torques), then a dense Cholesky solve M ddq = tau - b. O(N^2) RNEA calls and
// O(nv^3) in all: a reference, independent of the articulated-body algorithm.
template <class S>
void referenceForwardDynamics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& tau,
                              const VecX<S>& delta, RneaData<S>& ws, VecX<S>& ddq) {
  using std::sqrt;
  const int nv = model.nv();
  if (tau.size() != nv) throw Error("reference forward dynamics: tau must have nv = " + std::to_string(nv) + " entries");
  const VecX<S> zero = VecX<S>::Zero(nv);
  detail::referenceInverseDynamicsIn<S>(model, model.gravity(), q, dq, zero, delta, ws);
  VecX<S> rhs = tau - ws.tau;
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> M(nv, nv), L = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>::Zero(nv, nv);
  VecX<S> unit = zero;
  for (int k = 0; k < nv; ++k) {
    unit[k] = S(1);
    detail::referenceInverseDynamicsIn<S>(model, Vector3d::Zero(), q, zero, unit, delta, ws);
    M.col(k) = ws.tau;
    unit[k] = S(0);
  }
  for (int k = 0; k < nv; ++k) {  // M = L L^T
    S d = M(k, k);
    for (int m = 0; m < k; ++m) d -= L(k, m) * L(k, m);
    if (!(d > S(0))) throw Error("reference forward dynamics: the mass matrix of model '" + model.name() +
                                 "' is not positive definite (pivot " + std::to_string(k) + ")");
    L(k, k) = sqrt(d);
    for (int r = k + 1; r < nv; ++r) {
      S s = M(r, k);
      for (int m = 0; m < k; ++m) s -= L(r, m) * L(k, m);
      L(r, k) = s / L(k, k);
    }
  }
  for (int r = 0; r < nv; ++r) {  // L y = rhs
    for (int m = 0; m < r; ++m) rhs[r] -= L(r, m) * rhs[m];
    rhs[r] /= L(r, r);
  }
  for (int r = nv - 1; r >= 0; --r) {  // L^T ddq = y
    for (int m = r + 1; m < nv; ++m) rhs[r] -= L(m, r) * rhs[m];
    rhs[r] /= L(r, r);
  }
  ddq = rhs;
}

template <class S>
S kineticEnergy(const Model& model, const RneaData<S>& ws) {
  S e = S(0);
  for (int j = 0; j < model.numLinks(); ++j) {
    const Vec6<S>& v = ws.v[static_cast<size_t>(j)];
    e += S(0.5) * v.dot(model.link(j).inertia.apply<S>(v));
  }
  return e;
}

template <class S>
S potentialEnergy(const Model& model, const RneaData<S>& ws) {
  S e = S(0);
  const Vec3<S> g = model.gravity().cast<S>();
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    const Pose<S>& T = ws.oMi[static_cast<size_t>(j)];
    e -= S(L.inertia.mass) * g.dot(T.R * L.inertia.com.cast<S>() + T.p);
  }
  return e;
}

}  // namespace cmtm
