// Forward-mode automatic differentiation of the reference dynamics with ceres::Jet (kAutodiffChunk directions per
// sweep, so 3 nv / kAutodiffChunk sweeps per result): exact to rounding, independent of the CMTM algebra. The
// Jet instantiation of the reference templates lives in this target (cmtm_reference), so cmtm_core needs no Ceres.
#pragma once

#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/gradient/cost.hpp"

namespace cmtm {

// Directions propagated per forward sweep.
inline constexpr int kAutodiffChunk = 8;

// Jacobian of quantity `q` at `state` (rows x 3 nv) and its value.
JacobianResult autodiffJacobian(const Model& model, const State& state, const Quantity& q);

// ddq = FD(q, dq, tau) by the reference forward dynamics and its Jacobian (nv x 3 nv, [delta q | delta dq | delta tau]).
JacobianResult autodiffForwardDynamicsJacobian(const Model& model, const VectorXd& q, const VectorXd& dq,
                                               const VectorXd& tau);

// Value of `cost` at `state`; fills `gradient` (3 nv), resizing it.
double autodiffGradient(const Model& model, const State& state, const Cost& cost, VectorXd& gradient);

// The Hessian (3 nv x 3 nv) of `cost` at `state`, that of h(q (+) delta, dq, ddq) at delta = 0, by forward over
// forward mode (a dual number of ceres::Jet through the reference dynamics; 3 nv x 3 nv / kAutodiffChunk sweeps): the reference of
// gradient/hessian.hpp. Not symmetrized: both triangles are computed.
Eigen::MatrixXd autodiffCostHessian(const Model& model, const State& state, const Cost& cost);
// The same for lambda^T tau(state).
Eigen::MatrixXd autodiffTorqueHessian(const Model& model, const State& state, const VectorXd& lambda);

}  // namespace cmtm
