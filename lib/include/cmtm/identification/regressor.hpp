// The inertial-parameter regressor of the base-link (floating-base) dynamics, for humanoid parameter identification
// (paper §6.4; Ayusawa, Venture & Nakamura, IJRR 2014; docs/theory.md §10). The external wrench of the whole robot
// is linear in the ten inertial parameters of every link, f_w = Y_B(q, dq, ddq) phi, and needs no joint torque.
// Also: the DGC seeds of a scalar <W, Y_B> (W fixed), which make the gradient of any function of Y_B cost one DGC
// pass per sample (dgcGradientFromSeeds), or, through the same seeds, CMTM link Jacobians (jacobianRouteFromSeeds).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "cmtm/derivatives/cmtm_data.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

// phi = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz], I about the link origin: I_c - m c^ c^.
using InertialParameters = Eigen::Matrix<double, 10, 1>;
using LinkRegressor = Eigen::Matrix<double, 6, 10>;

InertialParameters inertialParameters(const RigidInertia& inertia);
// phi of every link, stacked in link order (10 N).
VectorXd modelInertialParameters(const Model& model);
// Names "link:m", "link:mcx", ..., "link:Izz" of the 10 N parameters, in the order above.
std::vector<std::string> inertialParameterNames(const Model& model);

// A with f = A phi for one link, frame of the link: column p is M_p (a - g) + v x* M_p v, M_p = M(e_p)
// (docs/theory.md §10). `a_minus_g` is the body acceleration minus the body-frame gravity.
LinkRegressor inertialForceRegressor(const Vector6d& v, const Vector6d& a_minus_g);

// Y_B (6 x 10 N, world frame, moment about the world origin): column block j is X_j^* A_j, so Y_B phi = f_w.
// From the light pass (uses data.oXi after computeCmtmDynamics) or from the reference RNEA's kinematics.
void baseRegressor(const Model& model, const CmtmData& data, Eigen::Ref<Eigen::MatrixXd> Y);
void baseRegressor(const Model& model, const RneaData<double>& data, Eigen::Ref<Eigen::MatrixXd> Y);

// h = <W, Y_B(xi)> = sum_j,p W_jp^T X_j^* f_jp for a fixed W (6 x 10 N), and its DGC seeds, added to seeds.g_x,
// g_v, g_a (docs/theory.md §10): with b_p = X_j^*T W_jp, g^a = sum_p M_p b_p, g^v = sum_p (bar(M_p v) - M_p [v x]) b_p,
// g^x = sum_p bar(f_p) b_p - [g_j x]^T g^a. Uses data.oXi (light pass). Returns h. No allocation.
double addRegressorSeeds(const Model& model, const CmtmData& data, const Eigen::Ref<const Eigen::MatrixXd>& W,
                         CostSeeds& seeds);

// --- The whole-body regressor: the base rows above plus one row per joint-torque coordinate (docs/theory.md §10) ---
// Rows of joint i, coordinate k (every moving joint but a free root, in v order): block j of the row is
// (X_i S_i e_k)^T B_j for j in sub(i), B_j = X_j^* A_j the block j of Y_B, and 0 elsewhere, so that
// Y_tau phi = tau of the floating-base RNEA (the joint torques with the whole external wrench on the base).
// The number of torque rows: nv less a free root's 6.
int torqueRegressorRows(const Model& model);
// Y_tau (torqueRegressorRows x 10 N) from Y_B of the same state (uses data.oXi and data.jet of the light pass).
void torqueRegressor(const Model& model, const CmtmData& data, const Eigen::Ref<const Eigen::MatrixXd>& YB,
                     Eigen::Ref<Eigen::MatrixXd> Yt);
// The same from the reference RNEA's kinematics at `state` (S_i(q) from the joint jet).
void torqueRegressor(const Model& model, const RneaData<double>& data, const VectorXd& q,
                     const Eigen::Ref<const Eigen::MatrixXd>& YB, Eigen::Ref<Eigen::MatrixXd> Yt);

// h = <Wt, Y_tau(xi)> for a fixed Wt (torqueRegressorRows x 10 N), split so that one DGC pass takes it: the part with
// X_i S_i held fixed is a weight on Y_B, added to WB (6 x 10 N; give WB to addRegressorSeeds afterwards); the part
// through X_i S_i is a link-pose seed of link i, +(S_i e_k) x* (X_i^T c_ik) with c_ik = sum_j B_j Wt_ik,j, and for
// joints whose S depends on q (spherical and free in coordinates) a direct partial w.r.t. q, d(S^T c)/dq, added to
// direct_q (nv). Returns h. No allocation.
double addTorqueRegressorSeeds(const Model& model, const CmtmData& data, const Eigen::Ref<const Eigen::MatrixXd>& YB,
                               const Eigen::Ref<const Eigen::MatrixXd>& Wt, const double* q,
                               Eigen::Ref<Eigen::MatrixXd> WB, CostSeeds& seeds, double* direct_q);

}  // namespace cmtm
