// The CMTM method (paper §3-4, docs/theory.md §3-5, §7): Jacobians of link motion, inertial forces, joint
// constraint forces, joint torques, the external wrench and the ZMP with respect to xi = [q; dq; ddq].
// compute* passes (O(N)) fill a CmtmData (cmtm_data.hpp); the get-style functions below read Jacobians out of it
// and write only their `out` argument, so they may run concurrently on one CmtmData.
//
// Column layout of every Jacobian (3 nv columns): [delta q (nv) | delta dq (nv) | delta ddq (nv)], where delta q
// is the tangent variation (q (+) delta) for tangent joints. Pose rows are body-frame variations
// delta x = [R^T dp; (R^T dR)^vee]. Every `out` must already be rows x 3 nv (checked; cmtm::Error otherwise).
// None of these functions allocates (tests/derivatives/test_no_allocation.cpp calls every one).
#pragma once

#include "cmtm/derivatives/cmtm_data.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// The light pass, O(N) and about one RNEA: CMTM chain-product forward kinematics, joint jets, inertial and joint
// forces, torques and the external wrench. Enough for DGC gradients (gradient/dgc.hpp).
// Uses model, state (validated: cmtm::Error on wrong sizes or non-finite entries). Fills joint, jet, liXi, oXi, f,
// fJ, tau, fw of `data`.
void computeCmtmDynamics(const Model& model, const State& state, CmtmData& data);

// computeCmtmDynamics, then the Jacobian preparation (§7): per-link operators X_k^* M'_k X_k^-1 summed leaf to root
// into the composites oW, and per joint oZ, oF, oS, oSG, D and the stacked copies of the full Jacobian. Fills every
// member of `data`.
void computeCmtmDerivatives(const Model& model, const State& state, CmtmData& data);

// CMTM of a named frame (link j with a constant offset c): oXi_j (c, 0, 0). Uses data.oXi.
Cmtm frameCmtm(const CmtmData& data, const Frame& frame);

// The inertial-force operator M_j of §5.2 (6 x 18, body frame j): delta f_j = M_j delta x_j (jet variation).
// M_j = [A_x + A_v [v x] + A_a [a x], A_v + A_a [v x], 2 A_a]. Uses data.oXi.
Matrix6x18d inertialForceOperator(const Model& model, const CmtmData& data, int link);

// Link jet variation [delta x; delta v; delta a] of a frame, body frame (18 rows, §5.1):
// delta jet_f = sum_{i in anc} X_f^-1 oZ_i delta xi_i, then L(v_f, a_f)^-1. Uses data.oXi, oZ.
void linkJacobian(const Model& model, const CmtmData& data, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out);
// World position, velocity and acceleration of the frame origin (9 rows, §5.1 conversion): delta p = R delta x_lin,
// delta dp = R (delta nu - nu^ delta phi), delta ddp = R (delta l - l^ delta phi). Uses data.oXi, oZ.
void linkWorldJacobian(const Model& model, const CmtmData& data, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out);
// Inertial force f_j, body frame (6 rows, §5.2): M_j X_j^-1 oZ_i on the ancestors i. Uses data.oXi, oZ.
void inertialForceJacobian(const Model& model, const CmtmData& data, int link, Eigen::Ref<Eigen::MatrixXd> out);
// Joint constraint force fJ_j, body frame j (6 rows, §5.3): X_j^T (oW_j + bar(X_j^* fJ_j) E0) oZ_i on ancestors,
// X_j^T oF_i on descendants. Uses data.oXi, fJ, oW, oZ, oF.
void jointForceJacobian(const Model& model, const CmtmData& data, int link, Eigen::Ref<Eigen::MatrixXd> out);
// The torque rows of the joint of `link` (nv_j rows, §5.4), O(N): oSG_j oZ_i on ancestors, oS_j^T oF_i on
// descendants, plus D_j. Uses data.oSG, oZ, oS, oF, D.
void torqueRowJacobian(const Model& model, const CmtmData& data, int link, Eigen::Ref<Eigen::MatrixXd> out);
// All torques (nv rows), O(N^2): the row blocks of torqueRowJacobian for every joint.
void torqueJacobian(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> out);
// External wrench, world frame, moment about the origin (6 rows, §5.5): column block i is oF_i.
void wrenchJacobian(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> out);
// ZMP on the plane z = h (2 rows, §5.5): P(fw) oF_i. Throws cmtm::Error if |F_z| < min_fz.
void zmpJacobian(const Model& model, const CmtmData& data, double h, Eigen::Ref<Eigen::MatrixXd> out,
                 double min_fz = 1e-6);

// Partial derivative P = d(zmp)/d(fw) (2 x 6, §4). Throws cmtm::Error if |F_z| < min_fz.
Eigen::Matrix<double, 2, 6> zmpPartial(const Vector6d& fw, double h, double min_fz = 1e-6);

}  // namespace cmtm
