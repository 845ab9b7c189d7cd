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

}  // namespace cmtm
