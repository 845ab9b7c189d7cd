// Moving a configuration along a velocity and back, per joint type (docs/theory.md §14):
//   - integrateConfiguration(q, delta) = q (+) delta, the perturbation of the finite-difference protocol
//     (docs/theory.md §9) and of every derivative column "delta q": additive for coordinate joints,
//     R exp(delta^) for a tangent spherical joint, T exp(delta^) on SE(3) for a tangent free joint;
//   - differenceConfiguration(q0, q1) = q1 (-) q0, its exact inverse (q0 (+) (q1 (-) q0) = q1, rotation angles below pi);
//   - eulerConfigurationUpdate(q, u): the position update of one semi-implicit Euler step, q' = q (+)_step u with
//     u = h v': additive for coordinate joints (their dq is the coordinates' rate), R exp(u^) for a tangent spherical
//     joint, and for a tangent free joint MuJoCo's update (mj_integratePos): the rotation by the body angular part,
//     the position by the world-frame velocity R u_lin at the old rotation. Its Jacobians in the delta convention
//     are eulerUpdateJacobians.
#pragma once

#include "cmtm/multibody/model.hpp"

namespace cmtm {

// q (+) delta (nq, nv in; nq out). Quaternions [qx, qy, qz, qw] composed as quaternions and renormalized.
VectorXd integrateConfiguration(const Model& model, const VectorXd& q, const VectorXd& delta);

// The delta with q0 (+) delta = q1 (nv): rotation parts log(R0^T R1), a tangent free joint's linear part
// J_l(phi)^-1 R0^T (p1 - p0).
VectorXd differenceConfiguration(const Model& model, const VectorXd& q0, const VectorXd& q1);

// q' = q (+)_step u, the position update of one semi-implicit Euler step with u = h v' (nv).
VectorXd eulerConfigurationUpdate(const Model& model, const VectorXd& q, const VectorXd& u);

// The Jacobians of q' = q (+)_step u in the delta convention on both sides, block diagonal per joint and stored as
// nv x nv matrices (zero outside the joints' blocks): dq'/dq (`by_configuration`) and dq'/du (`by_increment`).
//   coordinate joints  I, I;
//   tangent spherical  E^T, J_r(u)                                        (E = exp(u^));
//   tangent free       [E^T, -E^T w^; 0, E^T], [E^T, 0; 0, J_r(u_ang)]    (E = exp(u_ang^), w = u_lin).
// Derived in docs/theory.md §14; checked against finite differences of eulerConfigurationUpdate.
struct EulerUpdateJacobians {
  Eigen::MatrixXd by_configuration, by_increment;
};
void eulerUpdateJacobians(const Model& model, const VectorXd& u, EulerUpdateJacobians& out);

// The transposed products of those Jacobians with a row vector g (nv), joint block by joint block, O(nv):
// gq = (dq'/dq)^T g and gu = (dq'/du)^T g. The backward sweep of a rollout uses them (no nv x nv matrix).
void eulerUpdateTransposedProducts(const Model& model, const VectorXd& u, const Eigen::Ref<const VectorXd>& g,
                                   Eigen::Ref<VectorXd> gq, Eigen::Ref<VectorXd> gu);

}  // namespace cmtm
