#include "cmtm/derivatives/cmtm_derivatives.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"

namespace cmtm {

CmtmWorkspace::CmtmWorkspace(const Model& model)
    : joint(static_cast<size_t>(model.numLinks())),
      jet(joint.size()),
      relative(joint.size()),
      world(joint.size()),
      f(joint.size()),
      fJ(joint.size()),
      tau(VectorXd::Zero(model.nv())),
      composite(joint.size()),
      G(joint.size()),
      SG(joint.size()),
      Z(joint.size()),
      F(joint.size()),
      s(joint.size()),
      D(joint.size()),
      in_subtree(joint.size(), 0) {}

namespace {

// Writes the 3 n_i columns of joint i (a rows x 3n_i block) into the full-width Jacobian at row offset `row`.
template <class Block>
void scatter(Eigen::Ref<Eigen::MatrixXd> out, int row, const Model& model, const Link& Li, const Block& block) {
  const int nv = model.nv(), n = Li.nv, rows = static_cast<int>(block.rows());
  for (int k = 0; k < 3; ++k) out.block(row, k * nv + Li.v_index, rows, n) = block.middleCols(k * n, n);
}

// out(row0 + r, joint i's columns) = A * Z_i for a row operator A (rows x 18) and the world jet Z_i (18 x 3 n_i),
// skipping Z's structural zeros: its delta-dq columns vanish in the first 6 rows, its delta-ddq columns in the
// first 12 (spec §7). This is the inner loop of the torque Jacobian: about 36 multiply-adds per 1-DOF pair.
template <class RowOp>
void rowOperatorTimesJet(const RowOp& A, const JointJetMap& Z, int n, int nv, int v_index, int row0,
                         Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index rows = A.rows();
  if (rows == 1 && n == 1) {  // the common 1-DOF pair, with fixed-size (vectorized) dot products
    const Eigen::Map<const Eigen::Matrix<double, 18, 1>> a(A.data()), z0(Z.data()), z1(Z.data() + 18), z2(Z.data() + 36);
    out(row0, v_index) = a.dot(z0);
    out(row0, nv + v_index) = a.tail<12>().dot(z1.tail<12>());
    out(row0, 2 * nv + v_index) = a.tail<6>().dot(z2.tail<6>());
    return;
  }
  for (int k = 0; k < 3; ++k) {
    const int m0 = 6 * k;
    for (int c = 0; c < n; ++c) {
      const double* z = Z.data() + static_cast<Eigen::Index>(k * n + c) * 18;
      double* o = &out(row0, static_cast<Eigen::Index>(k) * nv + v_index + c);
      for (Eigen::Index r = 0; r < rows; ++r) {
        double sum = 0.0;
        for (int m = m0; m < 18; ++m) sum += A(r, m) * z[m];
        o[r] = sum;
      }
    }
  }
}

// out(row0 + r, joint j's columns) = s^T F_j for a world motion subspace s (6 x n_i) and force columns F_j.
inline void subspaceTimesForces(const JointSubspace& sw, const JointForceMap& F, int nv, int v_index, int row0,
                                Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index n = F.cols() / 3;
  if (n == 1 && sw.cols() == 1) {
    const Eigen::Map<const Vector6d> sc(sw.data()), f0(F.data()), f1(F.data() + 6), f2(F.data() + 12);
    out(row0, v_index) = sc.dot(f0);
    out(row0, nv + v_index) = sc.dot(f1);
    out(row0, 2 * nv + v_index) = sc.dot(f2);
    return;
  }
  for (Eigen::Index col = 0; col < F.cols(); ++col) {
    const Eigen::Index k = col / n, c = col % n;
    const double* f = F.data() + col * 6;
    double* o = &out(row0, k * nv + v_index + c);
    for (Eigen::Index r = 0; r < sw.cols(); ++r) {
      const double* sc = sw.data() + r * 6;
      o[r] = sc[0] * f[0] + sc[1] * f[1] + sc[2] * f[2] + sc[3] * f[3] + sc[4] * f[4] + sc[5] * f[5];
    }
  }
}

// Membership of link i > j in sub(j), for i visited in increasing order after j: one forward sweep over the
// scratch marks (parents precede children), O(1) per link.
bool inSubtree(const Model& model, int j, int i, std::vector<char>& mark) {
  const int p = model.link(i).parent;
  mark[static_cast<size_t>(j)] = 1;
  const bool in = p == j || (p > j && mark[static_cast<size_t>(p)]);
  mark[static_cast<size_t>(i)] = in ? 1 : 0;
  return in;
}

void checkOut(const Model& model, const Eigen::Ref<Eigen::MatrixXd>& out, int rows, const char* what) {
  if (out.rows() != rows || out.cols() != 3 * model.nv())
    throw Error(std::string(what) + ": output must be " + std::to_string(rows) + " x " + std::to_string(3 * model.nv()));
}

}  // namespace

void computeCmtmDynamics(const Model& model, const State& x, CmtmWorkspace& ws) {
  validateState(model, x);
  const int N = model.numLinks();
  const Vector3d g = model.gravity();
  const PitfallInjection& pit = ws.pitfalls;
  // Forward kinematics as a chain of CMTM products (spec §3.1, §7 FK).
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const double *q = x.q.data() + L.q_index, *dq = x.dq.data() + L.v_index, *ddq = x.ddq.data() + L.v_index;
    computeJointMotion<double>(L, q, dq, ddq, nullptr, ws.joint[u]);
    computeJointJet(L, q, dq, ddq, ws.joint[u], ws.jet[u], pit.naive_joint_jet);
    ws.relative[u] = Cmtm{L.offset * ws.joint[u].T, ws.joint[u].nu, ws.joint[u].nudot};
    ws.world[u] = L.parent < 0 ? ws.relative[u] : ws.world[static_cast<size_t>(L.parent)] * ws.relative[u];
  }
  // Inverse dynamics (spec §4), leaf to root for the joint forces.
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Cmtm& C = ws.world[u];
    const Vector6d gj = stack<double>(C.T.R.transpose() * g, Vector3d::Zero());
    const RigidInertia& in = model.link(j).inertia;
    ws.f[u] = in.apply<double>(Vector6d(C.a - gj)) + crossForce<double>(C.v, in.apply<double>(C.v));
    ws.fJ[u] = ws.f[u];
  }
  ws.fw.setZero();
  for (int j = N - 1; j >= 0; --j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    if (L.parent >= 0)
      ws.fJ[static_cast<size_t>(L.parent)] += ws.relative[u].T.actForce(ws.fJ[u]);
    else
      ws.fw += ws.world[u].T.actForce(ws.fJ[u]);
    projectJointForce<double>(L, ws.joint[u], ws.fJ[u], ws.tau.data() + L.v_index);
  }
}

void computeCmtmDerivatives(const Model& model, const State& x, CmtmWorkspace& ws) {
  computeCmtmDynamics(model, x, ws);
  const int N = model.numLinks();
  const Vector3d g = model.gravity();
  const PitfallInjection& pit = ws.pitfalls;
  // Per-link world-frame operator W_k = X_k^* M'_k X_k^-1 acting on world jets [xi; w1; w2] (spec §5.3 composite,
  // rewritten in world coordinates; derivation in docs/derivations.md). With the spatial inertia M_w about the world
  // origin, spatial velocity v = X v_k, h_v = M_w v and the world inertial force f_w = X^* f_k:
  //   W = [-bar(f_w) - M_w [g x],  [v x]* M_w - M_w [v x] - bar(h_v),  2 M_w],
  // every block assembled from 3x3 pieces (no 6x6 product).
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const RigidInertia& in = model.link(j).inertia;
    const Cmtm& C = ws.world[u];
    const double m = in.mass;
    const Vector3d c = C.T.R * in.com + C.T.p;  // world COM
    const RigidInertia world_inertia{m, c, C.T.R * in.inertia_com * C.T.R.transpose()};
    const Matrix6d Mw = world_inertia.matrix();
    const Matrix3d Io = Mw.bottomRightCorner<3, 3>();  // rotational inertia about the world origin
    const Vector6d v = C.T.actMotion(C.v);
    const Vector3d nu = linear(v), w = angular(v);
    const Matrix3d Nu = skew<double>(nu), Wh = skew<double>(w), Ch = skew<double>(c);
    Matrix6x18d& W = ws.composite[u];
    W.leftCols<6>() = -forceBar(C.T.actForce(ws.f[u]));
    if (!pit.drop_gravity_term) {  // - M_w [g x], [g x] = [0 g^; 0 0]
      const Matrix3d G = skew<double>(g);
      W.block<3, 3>(0, 3) -= m * G;
      W.block<3, 3>(3, 3) -= m * Ch * G;
    }
    if (pit.unprimed_composite) W.leftCols<6>() += forceBar(C.T.actForce(ws.f[u]));  // M_k instead of M'_k
    W.block<3, 3>(0, 6).setZero();
    W.block<3, 3>(0, 9) = m * (skew<double>(Vector3d(c.cross(w))) - Nu);
    W.block<3, 3>(3, 6) = m * (Nu + skew<double>(Vector3d(w.cross(c))));
    W.block<3, 3>(3, 9) = -m * (Nu * Ch + Ch * Nu) + Wh * Io - Io * Wh;
    W.middleCols<6>(6) -= forceBar(world_inertia.apply<double>(v));
    W.rightCols<6>() = 2.0 * Mw;
  }
  // Leaf to root: the composite operators of Eq. 42 (spec §5.3). In the world frame,
  // X_j^* I_j X_j^-1 = sum_{k in sub(j)} X_k^* M'_k X_k^-1, so the recursion becomes a plain sum.
  for (int j = N - 1; j >= 0; --j) {
    const int p = model.link(j).parent;
    if (p >= 0) ws.composite[static_cast<size_t>(p)] += ws.composite[static_cast<size_t>(j)];
  }
  // World-frame arrangement (spec §7) with W_j = X_j^* I_j X_j^-1 (ws.composite):
  //   Z_i = X_i Sbar_i, F_i = W_i Z_i, s_j = X_j S_j, the joint-force row operator X_j^T (W_j + bar(X_j^* fJ_j) E0)
  //   (ws.G holds the part in parentheses) and the torque row operator S_j^T X_j^T (...) = s_j^T (...).
  for (int j = 0; j < N; ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& L = model.link(j);
    const Cmtm& C = ws.world[u];
    const JointJet& jt = ws.jet[u];
    const int n = L.nv;
    ws.Z[u].resize(18, 3 * n);
    ws.F[u].resize(6, 3 * n);
    for (int c = 0; c < n; ++c) {
      // Z = X Sbar with Sbar's zero blocks skipped; F = W Z with Z's zero blocks skipped (fixed-size products).
      ws.Z[u].col(c) = C.apply(jt.Sbar.col(c));
      ws.Z[u].col(n + c) = C.applyLowerBlocks(jt.Sbar.col(n + c));
      ws.Z[u].col(2 * n + c) = C.applyLastBlock(jt.Sbar.col(2 * n + c));
      ws.F[u].col(c).noalias() = ws.composite[u] * Vector18d(ws.Z[u].col(c));
      ws.F[u].col(n + c).noalias() =
          ws.composite[u].rightCols<12>() * Eigen::Matrix<double, 12, 1>(ws.Z[u].col(n + c).tail<12>());
      ws.F[u].col(2 * n + c).noalias() = ws.composite[u].rightCols<6>() * Vector6d(ws.Z[u].col(2 * n + c).tail<6>());
    }
    ws.s[u].resize(6, n);
    for (int c = 0; c < n; ++c) ws.s[u].col(c) = C.T.actMotion(jt.S.col(c));
    Matrix6x18d& rowOp = ws.G[u];  // W_j + bar(X_j^* fJ_j) E0; jointForceJacobian applies the X_j^T
    rowOp = ws.composite[u];
    if (!pit.drop_joint_frame_motion) rowOp.leftCols<6>() += forceBar(C.T.actForce(ws.fJ[u]));
    ws.SG[u].resize(n, 18);
    for (int r = 0; r < n; ++r) ws.SG[u].row(r).noalias() = Vector6d(ws.s[u].col(r)).transpose() * rowOp;
    computeTorqueCorrection(L, x.q.data() + L.q_index, ws.fJ[u], ws.D[u]);
    if (pit.drop_torque_correction) ws.D[u].setZero();
  }
}

Cmtm frameCmtm(const CmtmWorkspace& ws, const Frame& frame) {
  return ws.world[static_cast<size_t>(frame.link)] * Cmtm{frame.offset, Vector6d::Zero(), Vector6d::Zero()};
}

// spec §5.1: delta X_f = sum_{i in anc} X_f^-1 Z_i delta xi_i, then [dx; dv; da] = L(v_f, a_f)^-1 delta X_f.
void linkJacobian(const Model& model, const CmtmWorkspace& ws, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 18, "linkJacobian");
  out.setZero();
  const Cmtm Cf = frameCmtm(ws, frame), inv = Cf.inverse();
  JointJetMap block;
  for (int i = frame.link; i >= 0; i = model.link(i).parent) {
    const JointJetMap& Zi = ws.Z[static_cast<size_t>(i)];
    block.resize(18, Zi.cols());
    for (int c = 0; c < Zi.cols(); ++c) block.col(c) = applyVariationMapInverse(Cf.v, Cf.a, inv.apply(Zi.col(c)));
    scatter(out, 0, model, model.link(i), block);
  }
}

// World origin position p, velocity R nu and acceleration R l, l = nudot + w x nu (spec §5.1 conversion).
void linkWorldJacobian(const Model& model, const CmtmWorkspace& ws, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 9, "linkWorldJacobian");
  Eigen::MatrixXd body(18, 3 * model.nv());
  linkJacobian(model, ws, frame, body);
  const Cmtm Cf = frameCmtm(ws, frame);
  const Matrix3d& R = Cf.T.R;
  const Vector3d nu = linear(Cf.v), w = angular(Cf.v);
  const Vector3d l = linear(Cf.a) + w.cross(nu);
  const Matrix3d Nu = skew<double>(nu), W = skew<double>(w), Lh = skew<double>(l);
  const auto dphi = body.middleRows<3>(3);
  const auto dnu = body.middleRows<3>(6), dw = body.middleRows<3>(9), dnud = body.middleRows<3>(12);
  out.topRows<3>().noalias() = R * body.topRows<3>();
  out.middleRows<3>(3).noalias() = R * (dnu - Nu * dphi);
  const Eigen::MatrixXd dl = dnud + W * dnu - Nu * dw;
  out.bottomRows<3>().noalias() = R * (dl - Lh * dphi);
}

Matrix6x18d inertialForceOperator(const Model& model, const CmtmWorkspace& ws, int link) {
  // spec §5.2: M_j = [A_x + A_v [v x] + A_a [a x], A_v + A_a [v x], 2 A_a], A_a = M, A_v = [v x]* M - bar(M v),
  // A_x = -M [g_j x].
  const RigidInertia& in = model.link(link).inertia;
  const Cmtm& C = ws.world[static_cast<size_t>(link)];
  const Vector6d gj = stack<double>(C.T.R.transpose() * model.gravity(), Vector3d::Zero());
  const Matrix6d Aa = in.matrix();
  const Matrix6d Av = forceCrossMatrix(C.v) * Aa - forceBar(in.apply<double>(C.v));
  const Matrix6d Ax = ws.pitfalls.drop_gravity_term ? Matrix6d::Zero() : Matrix6d(-Aa * motionCrossMatrix(gj));
  const Matrix6d V = motionCrossMatrix(C.v);
  Matrix6x18d M;
  M.leftCols<6>() = Ax + Av * V + Aa * motionCrossMatrix(C.a);
  M.middleCols<6>(6) = Av + Aa * V;
  M.rightCols<6>() = 2.0 * Aa;
  return M;
}

// spec §5.2: delta f_j = M_j delta X_j.
void inertialForceJacobian(const Model& model, const CmtmWorkspace& ws, int link, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 6, "inertialForceJacobian");
  out.setZero();
  const Cmtm& C = ws.world[static_cast<size_t>(link)];
  const Matrix6x18d Mw = C.inverse().rightMultiply(inertialForceOperator(model, ws, link));  // M_j X_j^-1
  JointForceMap block;
  for (int i = link; i >= 0; i = model.link(i).parent) {
    block.noalias() = Mw.lazyProduct(ws.Z[static_cast<size_t>(i)]);
    scatter(out, 0, model, model.link(i), block);
  }
}

// spec §5.3 (Eq. 41, 48) in the world arrangement of §7: G_j Z_i on ancestors, X_j^T F_i on descendants.
void jointForceJacobian(const Model& model, const CmtmWorkspace& ws, int link, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 6, "jointForceJacobian");
  out.setZero();
  const size_t u = static_cast<size_t>(link);
  const Pose3d& Tj = ws.world[u].T;
  Matrix6x18d G;  // X_j^T (W_j + bar(X_j^* fJ_j) E0) = (I_j + bar(fJ_j) E0) X_j^-1
  for (int c = 0; c < 18; ++c) G.col(c) = Tj.actForceInverse(ws.G[u].col(c));
  JointForceMap block;
  for (int i = link; i >= 0; i = model.link(i).parent) {
    block.noalias() = G.lazyProduct(ws.Z[static_cast<size_t>(i)]);
    scatter(out, 0, model, model.link(i), block);
  }
  for (int i = link + 1; i < model.numLinks(); ++i) {
    if (!inSubtree(model, link, i, ws.in_subtree)) continue;
    const JointForceMap& Fi = ws.F[static_cast<size_t>(i)];
    block.resize(6, Fi.cols());
    for (int c = 0; c < Fi.cols(); ++c) block.col(c) = Tj.actForceInverse(Fi.col(c));
    scatter(out, 0, model, model.link(i), block);
  }
}

// spec §5.4: delta tau_j = S_j^T delta fJ_j + D_j delta q_j, one row block in O(N).
void torqueRowJacobian(const Model& model, const CmtmWorkspace& ws, int link, Eigen::Ref<Eigen::MatrixXd> out) {
  const size_t u = static_cast<size_t>(link);
  const Link& Lj = model.link(link);
  checkOut(model, out, Lj.nv, "torqueRowJacobian");
  out.setZero();
  if (Lj.nv == 0) return;
  const int nv = model.nv();
  for (int i = link; i >= 0; i = model.link(i).parent) {
    const Link& Li = model.link(i);
    rowOperatorTimesJet(ws.SG[u], ws.Z[static_cast<size_t>(i)], Li.nv, nv, Li.v_index, 0, out);
  }
  for (int i = link + 1; i < model.numLinks(); ++i)
    if (inSubtree(model, link, i, ws.in_subtree))
      subspaceTimesForces(ws.s[u], ws.F[static_cast<size_t>(i)], nv, model.link(i).v_index, 0, out);
  out.block(0, Lj.v_index, Lj.nv, Lj.nv) += ws.D[u];
}

// All rows: for every link j, its ancestors i give (j, i) = S_j^T G_j Z_i and (i, j) = s_i^T F_j.
void torqueJacobian(const Model& model, const CmtmWorkspace& ws, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, model.nv(), "torqueJacobian");
  out.setZero();
  const int nv = model.nv();
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& Lj = model.link(j);
    if (Lj.nv > 0) {
      for (int i = j; i >= 0; i = model.link(i).parent) {
        const Link& Li = model.link(i);
        rowOperatorTimesJet(ws.SG[u], ws.Z[static_cast<size_t>(i)], Li.nv, nv, Li.v_index, Lj.v_index, out);
      }
      out.block(Lj.v_index, Lj.v_index, Lj.nv, Lj.nv) += ws.D[u];
    }
    if (Lj.nv == 0) continue;
    for (int i = Lj.parent; i >= 0; i = model.link(i).parent) {
      const Link& Li = model.link(i);
      if (Li.nv > 0) subspaceTimesForces(ws.s[static_cast<size_t>(i)], ws.F[u], nv, Lj.v_index, Li.v_index, out);
    }
  }
}

// spec §5.5: delta fw = sum_i F_i delta xi_i.
void wrenchJacobian(const Model& model, const CmtmWorkspace& ws, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 6, "wrenchJacobian");
  out.setZero();
  for (int i = 0; i < model.numLinks(); ++i) scatter(out, 0, model, model.link(i), ws.F[static_cast<size_t>(i)]);
}

Eigen::Matrix<double, 2, 6> zmpPartial(const Vector6d& fw, double h, double min_fz) {
  const Eigen::Vector2d p = zmpOnPlane(fw, h, min_fz);
  const double Fz = fw[2];
  Eigen::Matrix<double, 2, 6> P = Eigen::Matrix<double, 2, 6>::Zero();
  P(0, 0) = h / Fz;
  P(0, 2) = -p.x() / Fz;
  P(0, 4) = -1.0 / Fz;
  P(1, 1) = h / Fz;
  P(1, 2) = -p.y() / Fz;
  P(1, 3) = 1.0 / Fz;
  return P;
}

void zmpJacobian(const Model& model, const CmtmWorkspace& ws, double h, Eigen::Ref<Eigen::MatrixXd> out, double min_fz) {
  checkOut(model, out, 2, "zmpJacobian");
  const Eigen::Matrix<double, 2, 6> P = zmpPartial(ws.fw, h, min_fz);
  out.setZero();
  for (int i = 0; i < model.numLinks(); ++i) {
    const JointForceMap& Fi = ws.F[static_cast<size_t>(i)];
    const Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, 18> block = P.lazyProduct(Fi);
    scatter(out, 0, model, model.link(i), block);
  }
}

}  // namespace cmtm
