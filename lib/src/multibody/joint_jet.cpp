#include "cmtm/multibody/joint_jet.hpp"

#include "cmtm/spatial/cmtm_algebra.hpp"

namespace cmtm {

void computeJointJet(const Link& L, const double* q, const double* dq, const double* ddq, const JointMotion<double>& m,
                     JointJet& jet) {
  const int n = L.nv;
  if (isConstantAxisJoint(L)) {
    // Constant S, so Sdot = Sddot = 0 and Sbar = diag(S, S, S/2) in both parameterizations (docs/theory.md §3.2).
    constantJointSubspace(L, jet.S);
    jet.Sd.setZero(6, 1);
    jet.Sdd.setZero(6, 1);
    jet.Sbar.setZero(18, 3);
    jet.Sbar.block<6, 1>(0, 0) = jet.S;
    jet.Sbar.block<6, 1>(6, 1) = jet.S;
    jet.Sbar.block<6, 1>(12, 2) = 0.5 * jet.S;
    return;
  }
  jet.S.setZero(6, n);
  jet.Sd.setZero(6, n);
  jet.Sdd.setZero(6, n);
  const bool tangent = L.param == Parameterization::Tangent;
  switch (L.type) {
    case JointType::Fixed: break;
    case JointType::Revolute: jet.S.block<3, 1>(3, 0) = L.axis; break;
    case JointType::Prismatic: jet.S.block<3, 1>(0, 0) = L.axis; break;
    case JointType::Spherical:
      if (tangent) {
        jet.S.bottomRows<3>().setIdentity();
      } else {
        const Vector3d phi(q[0], q[1], q[2]), phid(dq[0], dq[1], dq[2]), phidd(ddq[0], ddq[1], ddq[2]);
        jet.S.bottomRows<3>() = m.Jr;
        jet.Sd.bottomRows<3>() = m.Jrdot;
        jet.Sdd.bottomRows<3>() =
            rightJacobianSecondDerivative<double>(phi, phid, phid) + rightJacobianDerivative<double>(phi, phidd);
      }
      break;
    case JointType::Free:
      if (tangent) {
        jet.S.setIdentity();
      } else {
        const Vector3d phi(q[3], q[4], q[5]), phid(dq[3], dq[4], dq[5]), phidd(ddq[3], ddq[4], ddq[5]);
        const Matrix3d Rt = m.T.R.transpose();
        const Vector3d w = angular(m.nu), wd = m.Jrdot * phid + m.Jr * phidd;
        const Matrix3d W = skew<double>(w);
        // docs/theory.md §3.2: S = blkdiag(R^T, J_r), Sdot = blkdiag(-w^ R^T, Jrdot), Sddot = blkdiag((-wd^ + w^2) R^T, Jrddot)
        jet.S.topLeftCorner<3, 3>() = Rt;
        jet.S.bottomRightCorner<3, 3>() = m.Jr;
        jet.Sd.topLeftCorner<3, 3>() = -W * Rt;
        jet.Sd.bottomRightCorner<3, 3>() = m.Jrdot;
        jet.Sdd.topLeftCorner<3, 3>() = (-skew<double>(wd) + W * W) * Rt;
        jet.Sdd.bottomRightCorner<3, 3>() =
            rightJacobianSecondDerivative<double>(phi, phid, phid) + rightJacobianDerivative<double>(phi, phidd);
      }
      break;
  }
  jet.Sbar.setZero(18, 3 * n);
  if (n == 0) return;
  jet.Sbar.block(0, 0, 6, n) = jet.S;
  jet.Sbar.block(6, n, 6, n) = jet.S;
  jet.Sbar.block(12, 2 * n, 6, n) = 0.5 * jet.S;
  if (tangent) {
    // Sbar = L(nu, nudot) blkdiag(S, S, S), docs/theory.md §3.2.
    // Coefficient-based products: these are at most 6x6, where Eigen's general (GEMM) kernel costs more than it saves.
    const Matrix6d V = motionCrossMatrix(m.nu);
    if (L.type == JointType::Free) {  // S = I: the blocks are V's own
      jet.Sbar.block<6, 6>(6, 0) = -V;
      jet.Sbar.block<6, 6>(12, 0) = 0.5 * (V.lazyProduct(V) - motionCrossMatrix(m.nudot));
      jet.Sbar.block<6, 6>(12, 6) = -0.5 * V;
      return;
    }
    const JointSubspace VS = V.lazyProduct(jet.S);
    jet.Sbar.block(6, 0, 6, n) = -VS;
    jet.Sbar.block(12, 0, 6, n) = 0.5 * (-motionCrossMatrix(m.nudot).lazyProduct(jet.S) + V.lazyProduct(VS));
    jet.Sbar.block(12, n, 6, n) = -0.5 * VS;
  } else {
    // Sbar = [S 0 0; Sd S 0; Sdd/2 Sd S/2], docs/theory.md §3.2.
    jet.Sbar.block(6, 0, 6, n) = jet.Sd;
    jet.Sbar.block(12, 0, 6, n) = 0.5 * jet.Sdd;
    jet.Sbar.block(12, n, 6, n) = jet.Sd;
  }
}

void computeTorqueCorrection(const Link& L, const double* q, const Vector6d& f, JointSquare& D) {
  D.setZero(L.nv, L.nv);
  if (L.param != Parameterization::Coordinates) return;
  const auto sphericalPart = [](const Vector3d& phi, const Vector3d& n, auto&& block) {
    for (int k = 0; k < 3; ++k) block.col(k) = rightJacobianDerivative<double>(phi, Vector3d::Unit(k)).transpose() * n;
  };
  if (L.type == JointType::Spherical) {
    sphericalPart(Vector3d(q[0], q[1], q[2]), angular(f), D.block(0, 0, 3, 3));
  } else if (L.type == JointType::Free) {
    // rows [R F; J_r^T n], columns [p; phi] (docs/theory.md §3.2)
    const Vector3d phi(q[3], q[4], q[5]);
    D.block(0, 3, 3, 3) = -expSO3<double>(phi) * skew<double>(linear(f)) * rightJacobian<double>(phi);
    sphericalPart(phi, angular(f), D.block(3, 3, 3, 3));
  }
}

}  // namespace cmtm
