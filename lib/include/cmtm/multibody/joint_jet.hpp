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

// D = d(S(q)^T f)/dq at fixed f (n x n): nonzero only for spherical and free joints in coordinates.
void computeTorqueCorrection(const Link& link, const double* q, const Vector6d& f, JointSquare& D);

}  // namespace cmtm
