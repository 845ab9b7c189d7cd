#include "cmtm/derivatives/cmtm_derivatives.hpp"

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "derivatives/cmtm_pass.hpp"

namespace cmtm {

CmtmData::CmtmData(const Model& model)
    : model_fingerprint(model.structureFingerprint()),
      joint(static_cast<size_t>(model.numLinks())),
      jet(joint.size()),
      liXi(joint.size()),
      oXi(joint.size()),
      h(joint.size()),
      f(joint.size()),
      fJ(joint.size()),
      tau(VectorXd::Zero(model.nv())),
      oW(joint.size()),
      oSG(joint.size()),
      oZ(joint.size()),
      oF(joint.size()),
      oS(joint.size()),
      D(joint.size()),
      composite_(joint.size()),
      row_operator_panels_(Eigen::MatrixXd::Zero(36, (model.nv() + 1) / 2)),
      stacked_forces_(3 * model.nv(), 6) {}

namespace {

// Writes the 3 n_i columns of joint i (a rows x 3n_i block) into the full-width Jacobian at row offset `row`.
template <class Block>
void scatter(Eigen::Ref<Eigen::MatrixXd> out, int row, const Model& model, const Link& Li, const Block& block) {
  const int nv = model.nv(), n = Li.nv, rows = static_cast<int>(block.rows());
  for (int k = 0; k < 3; ++k) out.block(row, k * nv + Li.v_index, rows, n) = block.middleCols(k * n, n);
}

// rowOperatorTimesJet for R rows against an N-DOF joint, with fixed sizes: the delta-q, delta-dq and delta-ddq column
// blocks read Z's rows from 0, 6 and 12 (its structural zeros above).
template <int R, int N>
void fixedRowOperatorTimesJet(const double* A, const double* Z, int nv, int v_index, int row0, Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Map<const Eigen::Matrix<double, R, 18>> a(A);
  const Eigen::Map<const Eigen::Matrix<double, 18, 3 * N>> z(Z);
  out.block<R, N>(row0, v_index).noalias() = a * z.template leftCols<N>();
  out.block<R, N>(row0, nv + v_index).noalias() = a.template rightCols<12>() * z.template block<12, N>(6, N);
  out.block<R, N>(row0, 2 * nv + v_index).noalias() = a.template rightCols<6>() * z.template block<6, N>(12, 2 * N);
}

// out(row0 + r, joint i's columns) = A * Z_i for a row operator A (rows x 18) and the world jet Z_i (18 x 3 n_i),
// skipping Z's structural zeros: its delta-dq columns vanish in the first 6 rows, its delta-ddq columns in the
// first 12 (docs/theory.md §7). This is the inner loop of the torque Jacobian: about 36 multiply-adds per 1-DOF pair.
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
  // The pairs with a free joint (a 1-DOF row against its columns, its rows against 1-DOF or its own columns):
  // fixed-size block products.
  if (rows == 1 && n == 6) return fixedRowOperatorTimesJet<1, 6>(A.data(), Z.data(), nv, v_index, row0, out);
  if (rows == 6 && n == 6) return fixedRowOperatorTimesJet<6, 6>(A.data(), Z.data(), nv, v_index, row0, out);
  if (rows == 6 && n == 1) return fixedRowOperatorTimesJet<6, 1>(A.data(), Z.data(), nv, v_index, row0, out);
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
  if (n == 1 && sw.cols() == 6) {  // a free joint's rows against a 1-DOF joint's columns: fixed-size products
    const Eigen::Map<const Matrix6d> s(sw.data());
    for (int k = 0; k < 3; ++k)
      out.col(k * nv + v_index).segment<6>(row0).noalias() = s.transpose() * Eigen::Map<const Vector6d>(F.data() + 6 * k);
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

void checkOut(const Model& model, const Eigen::Ref<Eigen::MatrixXd>& out, int rows, const char* what) {
  if (out.rows() != rows || out.cols() != 3 * model.nv())
    throw Error(std::string(what) + ": output must be " + std::to_string(rows) + " x " + std::to_string(3 * model.nv()));
}

}  // namespace

void computeCmtmDynamics(const Model& model, const State& state, CmtmData& data) {
  detail::computeCmtmDynamicsWith(model, state, data, detail::NoPitfalls{});
}

void computeCmtmDerivatives(const Model& model, const State& state, CmtmData& data) {
  detail::computeCmtmDerivativesWith(model, state, data, detail::NoPitfalls{});
}

Cmtm frameCmtm(const CmtmData& data, const Frame& frame) {
  return data.oXi[static_cast<size_t>(frame.link)] * Cmtm{frame.offset, Vector6d::Zero(), Vector6d::Zero()};
}

// docs/theory.md §5.1: delta X_f = sum_{i in anc} X_f^-1 Z_i delta xi_i, then [dx; dv; da] = L(v_f, a_f)^-1 delta X_f.
// Calls visit(link i, its 18 x 3n_i block) for each moving ancestor i of the frame (itself included), leaf to root;
// the block has a fixed capacity (no allocation).
template <class Visit>
void forEachLinkJacobianBlock(const Model& model, const CmtmData& data, const Frame& frame, Visit&& visit) {
  const Cmtm Cf = frameCmtm(data, frame), inv = Cf.inverse();
  JointJetMap block;
  for (int i = frame.link; i >= 0; i = model.link(i).parent) {
    const JointJetMap& Zi = data.oZ[static_cast<size_t>(i)];
    block.resize(18, Zi.cols());
    for (int c = 0; c < Zi.cols(); ++c) block.col(c) = applyVariationMapInverse(Cf.v, Cf.a, inv.apply(Zi.col(c)));
    visit(model.link(i), block);
  }
}

void linkJacobian(const Model& model, const CmtmData& data, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 18, "linkJacobian");
  out.setZero();
  forEachLinkJacobianBlock(model, data, frame, [&](const Link& Li, const JointJetMap& block) { scatter(out, 0, model, Li, block); });
}

// World origin position p, velocity R nu and acceleration R l, l = nudot + w x nu (docs/theory.md §5.1 conversion),
// applied to each ancestor's block of the body-frame Jacobian.
void linkWorldJacobian(const Model& model, const CmtmData& data, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 9, "linkWorldJacobian");
  out.setZero();
  const Cmtm Cf = frameCmtm(data, frame);
  const Matrix3d& R = Cf.T.R;
  const Vector3d nu = linear(Cf.v), w = angular(Cf.v);
  const Vector3d l = linear(Cf.a) + w.cross(nu);
  const Matrix3d Nu = skew<double>(nu), W = skew<double>(w), Lh = skew<double>(l);
  using WorldBlock = Eigen::Matrix<double, 9, Eigen::Dynamic, 0, 9, 18>;
  using Rows3 = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 18>;
  WorldBlock world;
  Rows3 dl;
  forEachLinkJacobianBlock(model, data, frame, [&](const Link& Li, const JointJetMap& body) {
    world.resize(9, body.cols());
    dl.resize(3, body.cols());
    const auto dphi = body.middleRows<3>(3);
    const auto dnu = body.middleRows<3>(6), dw = body.middleRows<3>(9), dnud = body.middleRows<3>(12);
    world.topRows<3>().noalias() = R * body.topRows<3>();
    world.middleRows<3>(3).noalias() = R * (dnu - Nu * dphi);
    dl = dnud + W * dnu - Nu * dw;
    world.bottomRows<3>().noalias() = R * (dl - Lh * dphi);
    scatter(out, 0, model, Li, world);
  });
}

Matrix6x18d inertialForceOperator(const Model& model, const CmtmData& data, int link) {
  // docs/theory.md §5.2: M_j = [A_x + A_v [v x] + A_a [a x], A_v + A_a [v x], 2 A_a], A_a = M, A_v = [v x]* M - bar(M v),
  // A_x = -M [g_j x].
  const RigidInertia& in = model.link(link).inertia;
  const Cmtm& C = data.oXi[static_cast<size_t>(link)];
  const Vector6d gj = bodyGravity<double>(C.T.R, model.gravity());
  const Matrix6d Aa = in.matrix();
  const Matrix6d Av = forceCrossMatrix(C.v) * Aa - forceBar(in.apply<double>(C.v));
  const Matrix6d Ax = -Aa * motionCrossMatrix(gj);
  const Matrix6d V = motionCrossMatrix(C.v);
  Matrix6x18d M;
  M.leftCols<6>() = Ax + Av * V + Aa * motionCrossMatrix(C.a);
  M.middleCols<6>(6) = Av + Aa * V;
  M.rightCols<6>() = 2.0 * Aa;
  return M;
}

// docs/theory.md §5.2: delta f_j = M_j delta X_j.
void inertialForceJacobian(const Model& model, const CmtmData& data, int link, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 6, "inertialForceJacobian");
  out.setZero();
  const Cmtm& C = data.oXi[static_cast<size_t>(link)];
  const Matrix6x18d Mw = C.inverse().rightMultiply(inertialForceOperator(model, data, link));  // M_j X_j^-1
  JointForceMap block;
  for (int i = link; i >= 0; i = model.link(i).parent) {
    block.noalias() = Mw.lazyProduct(data.oZ[static_cast<size_t>(i)]);
    scatter(out, 0, model, model.link(i), block);
  }
}

// docs/theory.md §5.3 (Eq. 41, 48) in the world arrangement of §7: G_j Z_i on ancestors, X_j^T F_i on descendants.
void jointForceJacobian(const Model& model, const CmtmData& data, int link, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 6, "jointForceJacobian");
  out.setZero();
  const size_t u = static_cast<size_t>(link);
  const Pose3d& Tj = data.oXi[u].T;
  Matrix6x18d Gw = data.oW[u];  // W_j + bar(X_j^* fJ_j) E0 on world jets
  Gw.leftCols<6>() += forceBar(Tj.actForce(data.fJ[u]));
  Matrix6x18d G;  // X_j^T (W_j + bar(X_j^* fJ_j) E0) = (I_j + bar(fJ_j) E0) X_j^-1
  for (int c = 0; c < 18; ++c) G.col(c) = Tj.actForceInverse(Gw.col(c));
  JointForceMap block;
  for (int i = link; i >= 0; i = model.link(i).parent) {
    block.noalias() = G.lazyProduct(data.oZ[static_cast<size_t>(i)]);
    scatter(out, 0, model, model.link(i), block);
  }
  for (int i = link + 1; i < model.numLinks(); ++i) {
    if (!model.inSubtree(i, link)) continue;
    const JointForceMap& Fi = data.oF[static_cast<size_t>(i)];
    block.resize(6, Fi.cols());
    for (int c = 0; c < Fi.cols(); ++c) block.col(c) = Tj.actForceInverse(Fi.col(c));
    scatter(out, 0, model, model.link(i), block);
  }
}

// docs/theory.md §5.4: delta tau_j = S_j^T delta fJ_j + D_j delta q_j, one row block in O(N).
void torqueRowJacobian(const Model& model, const CmtmData& data, int link, Eigen::Ref<Eigen::MatrixXd> out) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  const size_t u = static_cast<size_t>(link);
  const Link& Lj = model.link(link);
  checkOut(model, out, Lj.nv, "torqueRowJacobian");
  out.setZero();
  if (Lj.nv == 0) return;
  const int nv = model.nv();
  for (int i = link; i >= 0; i = model.link(i).parent) {
    const Link& Li = model.link(i);
    rowOperatorTimesJet(data.oSG[u], data.oZ[static_cast<size_t>(i)], Li.nv, nv, Li.v_index, 0, out);
  }
  for (int i = link + 1; i < model.numLinks(); ++i)
    if (model.inSubtree(i, link))
      subspaceTimesForces(data.oS[u], data.oF[static_cast<size_t>(i)], nv, model.link(i).v_index, 0, out);
  out.block(0, Lj.v_index, Lj.nv, Lj.nv) += data.D[u];
}

namespace {

// The three columns of a 1-DOF joint i against the rows b .. b+len of its subtree (docs/theory.md §7): with oZ_i's
// columns z, [0; z_0; z_1] and [0; 0; z_0 / 2], column q = A z, dq = A[:, 6:] z[:12], ddq = A[:, 12:] z[:6] / 2
// for the stacked row operators A in row-pair panels (cmtm_data_internals.hpp). Two rows at a time in SSE2 packets,
// the column loop unrolled and z's entries pre-broadcast: each operator entry is loaded once for its (up to) three
// products, the sums stay in registers, and a panel is 36 contiguous doubles.
void oneDofJointColumns(const double* panels, int b, int len, const double* z, double* yq, double* ydq, double* yddq) {
  using Pair = Eigen::Array2d;
  const auto row = [&](int r) {  // one row alone (an odd start or end of the block)
    const double* a = panels + detail::CmtmDataInternals::panelRowOffset(r);
    double q = 0, d = 0, m = 0;
    for (int k = 0; k < 18; ++k) q += a[2 * k] * z[k];
    for (int k = 6; k < 18; ++k) d += a[2 * k] * z[k - 6];
    for (int k = 12; k < 18; ++k) m += a[2 * k] * (0.5 * z[k - 12]);
    yq[r - b] = q;
    ydq[r - b] = d;
    yddq[r - b] = m;
  };
  const int end = b + len;
  int r = b;
  if (r < end && (r & 1)) row(r++);
  if (r + 2 <= end) {
    Pair zq[18], zh[6];
    for (int k = 0; k < 18; ++k) zq[k] = Pair::Constant(z[k]);
    for (int k = 0; k < 6; ++k) zh[k] = Pair::Constant(0.5 * z[k]);
    for (; r + 2 <= end; r += 2) {
      const double* a = panels + detail::CmtmDataInternals::panelRowOffset(r);  // r even
      // Two partial sums per output (even and odd k): chains of 9, 6 and 3 dependent additions instead of 18, 12
      // and 6, which the add latency, not the instruction count, would set the pace of.
      Pair q0 = Pair::Zero(), q1 = Pair::Zero(), d0 = Pair::Zero(), d1 = Pair::Zero(), m0 = Pair::Zero(), m1 = Pair::Zero();
      for (int k = 0; k < 6; k += 2) {
        q0 += Eigen::Map<const Pair, Eigen::Aligned16>(a + 2 * k) * zq[k];
        q1 += Eigen::Map<const Pair, Eigen::Aligned16>(a + 2 * k + 2) * zq[k + 1];
      }
      for (int k = 6; k < 18; k += 2) {  // unrolled: the k >= 12 test is resolved at compile time
        const Pair ak = Eigen::Map<const Pair, Eigen::Aligned16>(a + 2 * k);
        const Pair al = Eigen::Map<const Pair, Eigen::Aligned16>(a + 2 * k + 2);
        q0 += ak * zq[k];
        q1 += al * zq[k + 1];
        d0 += ak * zq[k - 6];
        d1 += al * zq[k - 5];
        if (k >= 12) {
          m0 += ak * zh[k - 12];
          m1 += al * zh[k - 11];
        }
      }
      Eigen::Map<Pair>(yq + (r - b)) = q0 + q1;
      Eigen::Map<Pair>(ydq + (r - b)) = d0 + d1;
      Eigen::Map<Pair>(yddq + (r - b)) = m0 + m1;
    }
  }
  if (r < end) row(r);
}

// y = A[:, M0:] w for the rows b .. b+len of the stacked row operators in row-pair panels, w of length 18 - M0: one
// column of a multi-DOF joint (M0 = 0, 6, 12 for its delta-q, delta-dq and delta-ddq columns, which skip oZ's
// structural zeros). Two rows at a time, like oneDofJointColumns.
template <int M0>
void panelRowsTimesVector(const double* panels, int b, int len, const double* w, double* y) {
  using Pair = Eigen::Array2d;
  constexpr int K = 18 - M0;
  const auto row = [&](int r) {
    const double* a = panels + detail::CmtmDataInternals::panelRowOffset(r) + 2 * M0;
    double t = 0;
    for (int k = 0; k < K; ++k) t += a[2 * k] * w[k];
    y[r - b] = t;
  };
  const int end = b + len;
  int r = b;
  if (r < end && (r & 1)) row(r++);
  if (r + 2 <= end) {
    Pair wp[K];
    for (int k = 0; k < K; ++k) wp[k] = Pair::Constant(w[k]);
    for (; r + 2 <= end; r += 2) {
      const double* a = panels + detail::CmtmDataInternals::panelRowOffset(r) + 2 * M0;  // r even
      Pair t = Eigen::Map<const Pair, Eigen::Aligned16>(a) * wp[0];
      for (int k = 1; k < K; ++k) t += Eigen::Map<const Pair, Eigen::Aligned16>(a + 2 * k) * wp[k];
      Eigen::Map<Pair>(y + (r - b)) = t;
    }
  }
  if (r < end) row(r);
}

// y(c * incy) = s . Ft(b + c, :) for c < len: one motion subspace column s (6) against the stacked force rows Ft
// (column-major, leading dimension ldf), two rows at a time; y is a row of the Jacobian (stride incy).
void subspaceTimesStackedForces(const double* s, const double* Ft, Eigen::Index ldf, int b, int len, double* y,
                                Eigen::Index incy) {
  using Pair = Eigen::Array2d;
  Pair sp[6];
  for (int k = 0; k < 6; ++k) sp[k] = Pair::Constant(s[k]);
  int c = 0;
  for (; c + 2 <= len; c += 2) {
    const double* f = Ft + b + c;
    Pair t = Eigen::Map<const Pair>(f) * sp[0];
    for (int k = 1; k < 6; ++k) t += Eigen::Map<const Pair>(f + k * ldf) * sp[k];
    y[c * incy] = t[0];
    y[(c + 1) * incy] = t[1];
  }
  for (; c < len; ++c) {
    const double* f = Ft + b + c;
    double t = 0;
    for (int k = 0; k < 6; ++k) t += f[k * ldf] * s[k];
    y[c * incy] = t;
  }
}

}  // namespace

// All rows (docs/theory.md §7, "The full Jacobian by subtree blocks"): for every joint i, the rows of its whole
// subtree against its own columns, (j, i) = oSG_j oZ_i for j in sub(i), are one block product of the stacked row
// operators (contiguous in velocity order) with oZ_i's non-zero blocks; and its own rows against its strict
// descendants' columns, (i, j) = oS_i^T oF_j, are one product with the stacked force columns. The d/dddq entries of
// the second kind are the mass-matrix entries of the first (M is symmetric): copied, not recomputed, so that the
// mass matrix comes out exactly symmetric. A subtree that is not contiguous (links not in depth-first order) is
// walked run by run.
void torqueJacobian(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> out) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  checkOut(model, out, model.nv(), "torqueJacobian");
  out.setZero();
  const int nv = model.nv();
  const Eigen::MatrixXd& panels = detail::CmtmDataInternals::rowOperatorPanels(data);
  const Eigen::MatrixXd& Ft = detail::CmtmDataInternals::stackedForces(data);
  const Eigen::Index ld = out.outerStride();
  for (int i = 0; i < model.numLinks(); ++i) {
    const Link& Li = model.link(i);
    const int n = Li.nv, vi = Li.v_index;
    if (n == 0) continue;
    const size_t u = static_cast<size_t>(i);
    const JointJetMap& Z = data.oZ[u];
    for (const Model::VelocityRun& run : model.subtreeVelocityRuns(i)) {
      const int b = run.begin, len = run.end - run.begin;
      if (n == 1) {
        oneDofJointColumns(panels.data(), b, len, Z.data(), &out(b, vi), &out(b, nv + vi), &out(b, 2 * nv + vi));
      } else {
        // A multi-DOF joint (free, spherical): its n_i columns of each kind one by one; oZ_i's delta-dq columns
        // vanish in its first 6 rows, its delta-ddq columns in the first 12 (§7).
        for (int c = 0; c < n; ++c) {
          panelRowsTimesVector<0>(panels.data(), b, len, Z.col(c).data(), &out(b, vi + c));
          panelRowsTimesVector<6>(panels.data(), b, len, Z.col(n + c).data() + 6, &out(b, nv + vi + c));
          panelRowsTimesVector<12>(panels.data(), b, len, Z.col(2 * n + c).data() + 12, &out(b, 2 * nv + vi + c));
        }
      }
      const int c0 = b == vi ? b + n : b;  // strict descendants: the first run starts with i's own columns
      const int clen = run.end - c0;
      if (clen == 0) continue;
      for (int r = 0; r < n; ++r) {
        for (int k = 0; k < 2; ++k)
          subspaceTimesStackedForces(data.oS[u].col(r).data(), Ft.data(), Ft.outerStride(), k * nv + c0, clen,
                                     &out(vi + r, k * nv + c0), ld);
        for (int c = 0; c < clen; ++c) out(vi + r, 2 * nv + c0 + c) = out(c0 + c, 2 * nv + vi + r);
      }
    }
    out.block(vi, vi, n, n) += data.D[u];
  }
}

// docs/theory.md §5.5: delta fw = sum_i F_i delta xi_i.
void wrenchJacobian(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> out) {
  checkOut(model, out, 6, "wrenchJacobian");
  out.setZero();
  for (int i = 0; i < model.numLinks(); ++i) scatter(out, 0, model, model.link(i), data.oF[static_cast<size_t>(i)]);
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

void zmpJacobian(const Model& model, const CmtmData& data, double h, Eigen::Ref<Eigen::MatrixXd> out, double min_fz) {
  checkOut(model, out, 2, "zmpJacobian");
  const Eigen::Matrix<double, 2, 6> P = zmpPartial(data.fw, h, min_fz);
  out.setZero();
  for (int i = 0; i < model.numLinks(); ++i) {
    const JointForceMap& Fi = data.oF[static_cast<size_t>(i)];
    const Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, 18> block = P.lazyProduct(Fi);
    scatter(out, 0, model, model.link(i), block);
  }
}

}  // namespace cmtm
