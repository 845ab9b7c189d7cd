// Joint jet maps (docs/theory.md §3.2): the motion subspace S(q) with its time derivatives, the 18 x 3n map
// Sbar: [dq; d(dq); d(ddq)] -> jet of the joint pose variation, and the torque correction D = d(S^T f)/dq.
// Sizes are bounded (n <= 6), so these fixed-capacity Eigen types never allocate.
#pragma once

#include "cmtm/multibody/joint_model.hpp"

namespace cmtm {

using JointSubspace = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;      // 6 x n
using JointJetMap = Eigen::Matrix<double, 18, Eigen::Dynamic, 0, 18, 18>;     // 18 x 3n
using JointForceMap = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 18>;     // 6 x 3n
using JointSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;  // n x n
using JointRowMap = Eigen::Matrix<double, Eigen::Dynamic, 18, 0, 6, 18>;      // n x 18

struct JointJet {
  JointSubspace S, Sd, Sdd;  // S, dS/dt, d2S/dt2 in the child frame
  JointJetMap Sbar;          // columns: [delta q (n), delta dq (n), delta ddq (n)]
};

// Joint jet of `link` at (q, dq, ddq); `m` is the joint motion computed for the same state.
void computeJointJet(const Link& link, const double* q, const double* dq, const double* ddq,
                     const JointMotion<double>& m, JointJet& jet);

// Revolute and prismatic joints: one DOF, constant S, Sdot = Sddot = 0 and Sbar = diag(S, S, S/2).
inline bool isConstantAxisJoint(const Link& L) {
  return L.type == JointType::Revolute || L.type == JointType::Prismatic;
}
// Spherical and free joints in the tangent parameterization: constant S (I or [0; I]), Sdot = Sddot = 0 and
// Sbar = L(nu, nudot) blkdiag(S, S, S) (docs/theory.md §3.2).
inline bool isTangentJoint(const Link& L) {
  return (L.type == JointType::Spherical || L.type == JointType::Free) && L.param == Parameterization::Tangent;
}
// Spherical and free joints in rotation-vector coordinates: S depends on q, so the torque has a correction D.
inline bool hasTorqueCorrection(const Link& L) {
  return (L.type == JointType::Spherical || L.type == JointType::Free) && L.param == Parameterization::Coordinates;
}

// S of a joint whose motion subspace does not depend on q (constant-axis and tangent joints), 6 x n. Inline: the
// light pass calls it for every such link.
inline void constantJointSubspace(const Link& L, JointSubspace& S) {
  if (L.type == JointType::Revolute || L.type == JointType::Prismatic) {  // [0; s] or [s; 0], written entry-wise
    S.resize(6, 1);
    const int axis_row = L.type == JointType::Revolute ? 3 : 0, zero_row = 3 - axis_row;
    for (int k = 0; k < 3; ++k) {
      S(axis_row + k, 0) = L.axis[k];
      S(zero_row + k, 0) = 0.0;
    }
    return;
  }
  S.setZero(6, L.nv);
  if (L.type == JointType::Spherical) S.bottomRows<3>().setIdentity();  // tangent: child-frame angular velocity
  if (L.type == JointType::Free) S.setIdentity();                        // tangent: body twist
}


// D = d(S(q)^T f)/dq at fixed f (n x n): nonzero only for spherical and free joints in coordinates.
void computeTorqueCorrection(const Link& link, const double* q, const Vector6d& f, JointSquare& D);

}  // namespace cmtm
