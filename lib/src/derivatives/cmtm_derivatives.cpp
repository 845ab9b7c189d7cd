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
      packed_(joint.size()) {}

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

// All rows: for every link j, its ancestors i give (j, i) = s_j^T G_j Z_i and (i, j) = s_i^T F_j. One walk up the
// path per joint; the common pair of two 1-DOF joints is written with fixed-size dot products straight into the
// three column blocks (36 + 12 multiply-adds: the d/dddq entry of (i, j) is the mass-matrix entry already found
// for (j, i), by symmetry).
void torqueJacobian(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> out) {
  model.requireOwnFingerprint(data.model_fingerprint, "CmtmData");
  checkOut(model, out, model.nv(), "torqueJacobian");
  out.setZero();
  const int nv = model.nv();
  for (int j = 0; j < model.numLinks(); ++j) {
    const size_t u = static_cast<size_t>(j);
    const Link& Lj = model.link(j);
    if (Lj.nv == 0) continue;
    const int vj = Lj.v_index;
    if (Lj.nv != 1) {  // multi-DOF joint: the general blocks
      for (int i = j; i >= 0; i = model.link(i).parent) {
        const Link& Li = model.link(i);
        rowOperatorTimesJet(data.oSG[u], data.oZ[static_cast<size_t>(i)], Li.nv, nv, Li.v_index, vj, out);
        if (i != j && Li.nv > 0) subspaceTimesForces(data.oS[static_cast<size_t>(i)], data.oF[u], nv, vj, Li.v_index, out);
      }
      out.block(vj, vj, Lj.nv, Lj.nv) += data.D[u];
      continue;
    }
    const std::vector<detail::CmtmDataInternals::Packed>& packed = detail::CmtmDataInternals::packed(data);
    const Eigen::Matrix<double, 54, 1>& pj = packed[u];
    const auto A = pj.segment<18>(18);
    const auto Fq = pj.segment<6>(36), Fdq = pj.segment<6>(42);
    for (int i = j; i >= 0; i = model.link(i).parent) {
      const Link& Li = model.link(i);
      const size_t w = static_cast<size_t>(i);
      if (Li.nv == 1) {
        // oZ_i's columns are z, [0; z_0; z_1] and [0; 0; z_0 / 2] (cmtm_data.hpp), and oS_i = z_0.
        const auto z = packed[w].segment<18>(0);
        const double m = 0.5 * A.tail<6>().dot(z.head<6>());
        out(vj, Li.v_index) = A.dot(z);
        out(vj, nv + Li.v_index) = A.tail<12>().dot(z.head<12>());
        out(vj, 2 * nv + Li.v_index) = m;
        if (i != j) {
          const auto s = z.head<6>();
          out(Li.v_index, vj) = s.dot(Fq);
          out(Li.v_index, nv + vj) = s.dot(Fdq);
          out(Li.v_index, 2 * nv + vj) = m;
        }
      } else if (Li.nv > 0) {
        rowOperatorTimesJet(data.oSG[u], data.oZ[w], Li.nv, nv, Li.v_index, vj, out);
        subspaceTimesForces(data.oS[w], data.oF[u], nv, vj, Li.v_index, out);
      }
    }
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
