// The CMTM passes as named steps (Pinocchio's ForwardStep/BackwardStep), templated on a pitfall policy so that the
// negative-control tests (docs/theory.md §9) can inject deliberate mistakes without the release pass carrying any
// test code: the library instantiates NoPitfalls only, whose checks are discarded at compile time by if constexpr.
// Private header: included by cmtm_derivatives.cpp and by the negative-control test.
#pragma once

#include "derivatives/cmtm_data_internals.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_data.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {
namespace detail {

// The release policy: no mistake is injected.
struct NoPitfalls {
  static constexpr bool enabled = false;
};

// Deliberate mistakes of docs/theory.md §9, for the negative-control tests only.
struct PitfallInjection {
  static constexpr bool enabled = true;
  bool drop_torque_correction = false;   // N2: forget D_j
  bool naive_joint_jet = false;          // N3/N4: Sbar = diag(S, S, S/2) for every joint
  bool drop_joint_frame_motion = false;  // N1: drop bar(fJ_j) E0
  bool unprimed_composite = false;       // N6: M_k instead of M'_k = M_k - bar(f_k) E0
  bool drop_gravity_term = false;        // N7: forget -M [g_j x]
};

// N3/N4 of docs/theory.md §9 (negative controls only): Sbar = diag(S, S, S/2) whatever the joint.
inline void makeNaiveJointJet(int n, JointJet& jet) {
  jet.Sbar.setZero(18, 3 * n);
  jet.Sbar.block(0, 0, 6, n) = jet.S;
  jet.Sbar.block(6, n, 6, n) = jet.S;
  jet.Sbar.block(12, 2 * n, 6, n) = 0.5 * jet.S;
}

// Kinematics forward step of link j (§3.1, §7 FK): joint motion and jet, relative CMTM, chain product.
template <class P>
void kinematicsForwardStep(const Model& model, const State& x, int j, CmtmData& data, const P& pit) {
  const size_t u = static_cast<size_t>(j);
  const Link& L = model.link(j);
  const double *q = x.q.data() + L.q_index, *dq = x.dq.data() + L.v_index, *ddq = x.ddq.data() + L.v_index;
  Cmtm& X = data.liXi[u];
  computeJointPlacement(L, q, dq, ddq, data.joint[u], X.T);
  if (isConstantAxisJoint(L) || isTangentJoint(L)) {
    // S alone: the rest of a constant-axis jet is implied, a tangent jet map is formed by the preparation pass
    // when it is needed (cmtm_data.hpp).
    constantJointSubspace(L, data.jet[u].S);
  } else {
    computeJointJet(L, q, dq, ddq, data.joint[u], data.jet[u]);
  }
  if constexpr (P::enabled)
    if (pit.naive_joint_jet && !isConstantAxisJoint(L) && !isTangentJoint(L) && L.nv > 0) makeNaiveJointJet(L.nv, data.jet[u]);
  X.v = data.joint[u].nu;
  X.a = data.joint[u].nudot;
  if (L.parent < 0) {
    data.oXi[u] = X;
    return;
  }
  // oXi = oXi_parent * X (Cmtm::operator*) with the joint's own v x nu (addCrossJointMotion).
  const Cmtm& Cp = data.oXi[static_cast<size_t>(L.parent)];
  Cmtm& C = data.oXi[u];
  C.T = Cp.T * X.T;
  const Vector6d v1 = X.T.actMotionInverse(Cp.v);
  C.v = v1 + X.v;
  C.a = X.T.actMotionInverse(Cp.a) + X.a;
  addCrossJointMotion(L, v1, X.v, C.a);
}

// Inertial force of link j, body frame (§4): f_j = M_j (a_j - g_j) + v_j x* M_j v_j; fJ_j starts as f_j.
inline void inertialForceStep(const Model& model, int j, CmtmData& data) {
  const size_t u = static_cast<size_t>(j);
  const Cmtm& C = data.oXi[u];
  const RigidInertia& in = model.link(j).inertia;
  data.h[u] = in.apply<double>(C.v);
  data.f[u] = in.apply<double>(Vector6d(C.a - bodyGravity<double>(C.T.R, model.gravity()))) + crossForce<double>(C.v, data.h[u]);
  data.fJ[u] = data.f[u];
}

// Force backward step of link j (§4): fJ_lambda += lambdaX_j^* fJ_j (or the world wrench at a root), tau_j.
inline void forceBackwardStep(const Model& model, int j, CmtmData& data) {
  const size_t u = static_cast<size_t>(j);
  const Link& L = model.link(j);
  if (L.parent >= 0)
    data.fJ[static_cast<size_t>(L.parent)] += data.liXi[u].T.actForce(data.fJ[u]);
  else
    data.fw += data.oXi[u].T.actForce(data.fJ[u]);
  projectJointForce<double>(L, data.joint[u], data.fJ[u], data.tau.data() + L.v_index);
}

// Products of skew matrices by a^ b^ = b a^T - (a . b) I.
inline Matrix3d skewProduct(const Vector3d& a, const Vector3d& b) {
  Matrix3d ab = b * a.transpose();
  ab.diagonal().array() -= a.dot(b);
  return ab;
}

// Per-link world operator X_k^* M'_k X_k^-1 acting on world jets [xi; w1; w2] (§7, docs/derivations.md), kept as
// the terms it is linear in (CmtmDataInternals::WorldComposite). With the spatial inertia M_w about the world origin,
// v = X v_k = [nu; w], h_v = M_w v = [hF; hn] and f_w = X^* f_k, the operator is
//   [-bar(f_w) - M_w [g x],  [v x]* M_w - M_w [v x] - bar(h_v),  2 M_w]
// whose middle block reduces to [0, -2 hF^; 0, C] with C = -m (c nu^T + nu c^T - 2 (nu . c) I) - hn^ + w^ I_o - I_o w^
// (its (0, 6) and (3, 6) blocks are m (nu + w x c) - hF = 0: theory.md §7). compositeOperatorStep assembles oW.
inline void linkOperatorStep(const Model& model, int j, CmtmData& data) {
  const size_t u = static_cast<size_t>(j);
  const RigidInertia& in = model.link(j).inertia;
  const Cmtm& Cj = data.oXi[u];
  const double m = in.mass;
  const Matrix3d& R = Cj.T.R;
  const Vector3d c = R * in.com + Cj.T.p;  // world COM
  CmtmDataInternals::WorldComposite& K = CmtmDataInternals::composites(data)[u];
  K.m = m;
  K.mc = m * c;
  // Rotational inertia about the world origin, R I_c R^T + m (|c|^2 I - c c^T): symmetric, so its upper triangle
  // only (the rows of R I_c against the rows of R).
  const Matrix3d RI = R * in.inertia_com;
  const double mcc = K.mc.dot(c);
  for (int r = 0; r < 3; ++r)
    for (int k = r; k < 3; ++k) {
      const double e = RI.row(r).dot(R.row(k)) - K.mc[r] * c[k] + (r == k ? mcc : 0.0);
      K.Io(r, k) = e;
      K.Io(k, r) = e;
    }
  const Vector6d v = Cj.T.actMotion(Cj.v);
  const Vector3d nu = linear(v), w = angular(v);
  K.fw = Cj.T.actForce(data.f[u]);
  K.hF = m * (nu + w.cross(c));
  const Vector3d hn = K.mc.cross(nu) + K.Io * w;
  // C = -m (nu^ c^ + c^ nu^) - hn^ + [w^, I_o] with nu^ c^ + c^ nu^ = c nu^T + nu c^T - 2 (nu . c) I and, I_o being
  // symmetric, [w^, I_o] = w^ I_o + (w^ I_o)^T: one product (w crossed with I_o's columns) and two symmetric sums.
  Matrix3d P;  // w^ I_o - m c nu^T
  for (int k = 0; k < 3; ++k) P.col(k) = w.cross(Vector3d(K.Io.col(k))) - (m * nu[k]) * c;
  K.C = P + P.transpose() - skew<double>(hn);
  K.C.diagonal().array() += 2.0 * m * nu.dot(c);
}

// Composite backward step (§5.3 Eq. 42 in world coordinates): the sub(j) terms added to the parent's, a plain sum.
inline void compositeBackwardStep(const Model& model, int j, CmtmData& data) {
  const int p = model.link(j).parent;
  if (p < 0) return;
  std::vector<CmtmDataInternals::WorldComposite>& K = CmtmDataInternals::composites(data);
  const CmtmDataInternals::WorldComposite& a = K[static_cast<size_t>(j)];
  CmtmDataInternals::WorldComposite& b = K[static_cast<size_t>(p)];
  b.m += a.m;
  b.mc += a.mc;
  b.Io += a.Io;
  b.fw += a.fw;
  b.hF += a.hF;
  b.C += a.C;
}

// oW_j = X_j^* I_j X_j^-1 (6 x 18) from the composite terms of sub(j) (linkOperatorStep's formula, summed):
//   [0, -F^ - m g^; -F^, -N^ - (m c)^ g^ | 0, -2 hF^; 0, C | 2 m I, -2 (m c)^; 2 (m c)^, 2 I_o], f_w = [F; N].
template <class P>
void compositeOperatorStep(const Model& model, int j, CmtmData& data, const P& pit) {
  const size_t u = static_cast<size_t>(j);
  const CmtmDataInternals::WorldComposite& K = CmtmDataInternals::composites(data)[u];
  bool gravity = true, primed = true;
  if constexpr (P::enabled) {
    gravity = !pit.drop_gravity_term;  // N7
    primed = !pit.unprimed_composite;  // N6: M_k instead of M'_k
  }
  const Vector3d g = gravity ? model.gravity() : Vector3d::Zero();
  const Matrix3d Fw = primed ? skew<double>(linear(K.fw)) : Matrix3d::Zero();
  const Matrix3d Nw = primed ? skew<double>(angular(K.fw)) : Matrix3d::Zero();
  const Matrix3d MC = skew<double>(K.mc);
  Matrix6x18d& W = data.oW[u];
  W.block<3, 3>(0, 0).setZero();
  W.block<3, 3>(0, 3) = -Fw - K.m * skew<double>(g);
  W.block<3, 3>(3, 0) = -Fw;
  W.block<3, 3>(3, 3) = -Nw - skewProduct(K.mc, g);
  W.block<3, 3>(0, 6).setZero();
  W.block<3, 3>(0, 9) = -2.0 * skew<double>(K.hF);
  W.block<3, 3>(3, 6).setZero();
  W.block<3, 3>(3, 9) = K.C;
  W.block<3, 3>(0, 12) = 2.0 * K.m * Matrix3d::Identity();
  W.block<3, 3>(0, 15) = -2.0 * MC;
  W.block<3, 3>(3, 12) = 2.0 * MC;
  W.block<3, 3>(3, 15) = 2.0 * K.Io;
}

// X [s; 0; 0] (Cmtm::applyFirstBlock) for s = [0; sign e_K], a revolute joint about a coordinate axis
// (Link::axis_coordinate = K): v x s and a x s are entries of v and a (x x e_K = x_J e_I - x_I e_J for (K, I, J)
// cyclic), and R s is a column of R, so the three motion transforms share one 3x3 by 3x4 product.
template <int K>
CMTM_INLINE Vector18d coordinateAxisWorldJet(const Cmtm& C, double sign) {
  constexpr int I = (K + 1) % 3, J = (K + 2) % 3;
  const auto crossAxis = [&](const double* x, double* out) {  // out = x x (sign e_K)
    out[K] = 0.0;
    out[I] = sign * x[J];
    out[J] = -sign * x[I];
  };
  Vector6d vs, as;  // v x s, a x s
  crossAxis(C.v.data(), vs.data());
  crossAxis(C.v.data() + 3, vs.data() + 3);
  crossAxis(C.a.data(), as.data());
  crossAxis(C.a.data() + 3, as.data() + 3);
  const Vector6d c2 = 0.5 * (as + crossMotion<double>(C.v, vs));
  Eigen::Matrix<double, 3, 4> B;  // linear and angular parts of v x s and c2
  B.col(0) = linear(vs);
  B.col(1) = linear(c2);
  B.col(2) = angular(vs);
  B.col(3) = angular(c2);
  const Eigen::Matrix<double, 3, 4> RB = C.T.R * B;
  const Vector3d Rs = sign * C.T.R.col(K);
  Vector18d z;
  z.segment<3>(0) = C.T.p.cross(Rs);
  z.segment<3>(3) = Rs;
  z.segment<3>(6) = RB.col(0) + C.T.p.cross(Vector3d(RB.col(2)));
  z.segment<3>(9) = RB.col(2);
  z.segment<3>(12) = RB.col(1) + C.T.p.cross(Vector3d(RB.col(3)));
  z.segment<3>(15) = RB.col(3);
  return z;
}

// X [s; 0; 0] for a constant-axis joint's S = s (coordinateAxisWorldJet where it applies).
inline Vector18d constantAxisWorldJet(const Link& L, const Cmtm& C, const Vector6d& s) {
  switch (L.axis_coordinate) {
    case 0: return coordinateAxisWorldJet<0>(C, L.axis[0]);
    case 1: return coordinateAxisWorldJet<1>(C, L.axis[1]);
    case 2: return coordinateAxisWorldJet<2>(C, L.axis[2]);
    default: return C.applyFirstBlock(s);
  }
}

// Joint operators of link j (§7): oZ = X Sbar, oF = oW oZ, oS = X S, oSG = oS^T (oW + bar(X^* fJ) E0), D.
template <class P>
void jointOperatorStep(const Model& model, const State& x, int j, CmtmData& data, const P& pit) {
  const size_t u = static_cast<size_t>(j);
  const Link& L = model.link(j);
  const Cmtm& C = data.oXi[u];
  compositeOperatorStep(model, j, data, pit);
  // A root free joint in tangent coordinates moves the body itself (nu = v, nudot = a), so its world jets
  // X L(nu, nudot) blkdiag(I, I, I) have the closed form [X0 0 0; 0 X0 0; 0 X0 [v x]/2 X0/2] (docs/theory.md §7):
  // neither its jet map nor 18 jet products are needed.
  bool root_free = L.type == JointType::Free && L.param == Parameterization::Tangent && L.parent < 0;
  if constexpr (P::enabled) root_free = root_free && !pit.naive_joint_jet;
  if (isTangentJoint(L) && !root_free) {  // the jet map the light pass left out
    computeJointJet(L, x.q.data() + L.q_index, x.dq.data() + L.v_index, x.ddq.data() + L.v_index, data.joint[u], data.jet[u]);
    if constexpr (P::enabled)
      if (pit.naive_joint_jet) makeNaiveJointJet(L.nv, data.jet[u]);
  }
  const JointJet& jt = data.jet[u];
  const int n = L.nv;
  data.oZ[u].resize(18, 3 * n);
  data.oF[u].resize(6, 3 * n);
  data.oS[u].resize(6, n);
  if (isConstantAxisJoint(L)) {
    // Sbar = diag(S, S, S/2): oZ's columns are z = X (S, 0, 0), its shift [0; z_0; z_1] and [0; 0; z_0 / 2], and
    // oS = X S = z_0.
    const Vector18d z = constantAxisWorldJet(L, C, jt.S.col(0));
    // (segment assignments: GCC does not inline Eigen's comma initializer here)
    data.oZ[u].col(0) = z;
    data.oZ[u].col(1).head<6>().setZero();
    data.oZ[u].col(1).tail<12>() = z.head<12>();
    data.oZ[u].col(2).head<12>().setZero();
    data.oZ[u].col(2).tail<6>() = 0.5 * z.head<6>();
    data.oS[u] = z.head<6>();
    data.oF[u].col(0).noalias() = data.oW[u] * z;
    data.oF[u].col(1).noalias() = data.oW[u].rightCols<12>() * z.head<12>();
    data.oF[u].col(2).noalias() = 0.5 * (data.oW[u].rightCols<6>() * z.head<6>());
  } else if (root_free) {
    const Matrix6d X0 = motionTransform(C.T);
    const Matrix6d X0V = 0.5 * X0 * motionCrossMatrix(C.v);
    Eigen::Map<Eigen::Matrix<double, 18, 18>> Z(data.oZ[u].data());
    Z.setZero();
    Z.block<6, 6>(0, 0) = X0;
    Z.block<6, 6>(6, 6) = X0;
    Z.block<6, 6>(12, 6) = X0V;
    Z.block<6, 6>(12, 12) = 0.5 * X0;
    Eigen::Map<Matrix6d>(data.oS[u].data()) = X0;
    const Matrix6x18d& W = data.oW[u];
    Eigen::Map<Eigen::Matrix<double, 6, 18>> F(data.oF[u].data());
    F.leftCols<6>().noalias() = W.leftCols<6>() * X0;
    F.middleCols<6>(6).noalias() = W.middleCols<6>(6) * X0;
    F.middleCols<6>(6).noalias() += W.rightCols<6>() * X0V;
    F.rightCols<6>().noalias() = W.rightCols<6>() * (0.5 * X0);
  } else {
    for (int c = 0; c < n; ++c) {
      // oZ = X Sbar with Sbar's zero blocks skipped; oF = oW oZ with oZ's zero blocks skipped (fixed-size products).
      data.oZ[u].col(c) = C.apply(jt.Sbar.col(c));
      data.oZ[u].col(n + c) = C.applyLowerBlocks(jt.Sbar.col(n + c));
      data.oZ[u].col(2 * n + c) = C.applyLastBlock(jt.Sbar.col(2 * n + c));
      data.oF[u].col(c).noalias() = data.oW[u] * Vector18d(data.oZ[u].col(c));
      data.oF[u].col(n + c).noalias() =
          data.oW[u].rightCols<12>() * Eigen::Matrix<double, 12, 1>(data.oZ[u].col(n + c).tail<12>());
      data.oF[u].col(2 * n + c).noalias() = data.oW[u].rightCols<6>() * Vector6d(data.oZ[u].col(2 * n + c).tail<6>());
      data.oS[u].col(c) = C.T.actMotion(jt.S.col(c));
    }
  }
  // Torque row operator oS^T (oW + bar(X^* fJ) E0), without forming the sum: since bar(h)^T = -bar(h),
  // s^T bar(h) = -(bar(h) s)^T, which corrects the first block of oS^T oW.
  data.oSG[u].resize(n, 18);
  bool frame_motion = true;
  if constexpr (P::enabled) frame_motion = !pit.drop_joint_frame_motion;  // N1
  const Vector6d ofJ = C.T.actForce(data.fJ[u]);
  for (int r = 0; r < n; ++r) {
    const Vector6d s = data.oS[u].col(r);
    data.oSG[u].row(r).noalias() = s.transpose() * data.oW[u];
    if (frame_motion) data.oSG[u].row(r).head<6>() -= applyForceBar(ofJ, s).transpose();
  }
  if (hasTorqueCorrection(L))
    computeTorqueCorrection(L, x.q.data() + L.q_index, data.fJ[u], data.D[u]);
  else
    data.D[u].setZero(n, n);  // S does not depend on q
  if constexpr (P::enabled)
    if (pit.drop_torque_correction) data.D[u].setZero();  // N2
  // The stacked copies of torqueJacobian (cmtm_data_internals.hpp), written element by element: with fixed 18 and 6
  // the compiler unrolls them, where dynamic-size block assignments cost several times more.
  double* panels = CmtmDataInternals::rowOperatorPanels(data).data();
  Eigen::MatrixXd& Ft = CmtmDataInternals::stackedForces(data);
  const int nv = model.nv();
  for (int r = 0; r < n; ++r) {
    double* dst = panels + CmtmDataInternals::panelRowOffset(L.v_index + r);
    const double* src = data.oSG[u].data() + r;  // row r of the column-major n x 18 operator
    for (int c = 0; c < 18; ++c) dst[2 * c] = src[c * n];
  }
  const Eigen::Index ld = Ft.outerStride();
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < n; ++c) {
      double* dst = Ft.data() + k * nv + L.v_index + c;
      const double* src = data.oF[u].data() + 6 * (k * n + c);  // column k n + c of the 6 x 3n force map
      for (int m = 0; m < 6; ++m) dst[m * ld] = src[m];
    }
}

// The light pass: kinematics root to leaf, inertial forces, joint forces and torques leaf to root.
template <class P>
void computeCmtmDynamicsWith(const Model& model, const State& x, CmtmData& data, const P& pit) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  validateState(model, x);
  const int N = model.numLinks();
  for (int j = 0; j < N; ++j) kinematicsForwardStep(model, x, j, data, pit);
  for (int j = 0; j < N; ++j) inertialForceStep(model, j, data);
  data.fw.setZero();
  for (int j = N - 1; j >= 0; --j) forceBackwardStep(model, j, data);
}

// The light pass, then the per-link operators, their composite sums leaf to root, and the joint operators.
template <class P>
void computeCmtmDerivativesWith(const Model& model, const State& x, CmtmData& data, const P& pit) {
  computeCmtmDynamicsWith(model, x, data, pit);
  const int N = model.numLinks();
  for (int j = 0; j < N; ++j) linkOperatorStep(model, j, data);
  for (int j = N - 1; j >= 0; --j) compositeBackwardStep(model, j, data);
  for (int j = 0; j < N; ++j) jointOperatorStep(model, x, j, data, pit);
}

}  // namespace detail
}  // namespace cmtm
