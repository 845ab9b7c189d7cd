// Moving a configuration along a velocity and back, per joint type (docs/theory.md §14):
//   - integrateConfiguration(q, delta) = q (+) delta, the perturbation of the finite-difference protocol
//     (docs/theory.md §9) and of every derivative column "delta q": additive for coordinate joints,
//     R exp(delta^) for a tangent spherical joint, T exp(delta^) on SE(3) for a tangent free joint;
//   - differenceConfiguration(q0, q1) = q1 (-) q0, its exact inverse (q0 (+) (q1 (-) q0) = q1, rotation angles below pi).
// The simulation step (dynamics/simulation_step.hpp) has its own update; its derivatives are written in these terms.
#pragma once

#include "cmtm/multibody/model.hpp"

namespace cmtm {

// q (+) delta (nq, nv in; nq out). Quaternions [qx, qy, qz, qw] composed as quaternions and renormalized.
VectorXd integrateConfiguration(const Model& model, const VectorXd& q, const VectorXd& delta);

// The delta with q0 (+) delta = q1 (nv): rotation parts log(R0^T R1), a tangent free joint's linear part
// J_l(phi)^-1 R0^T (p1 - p0).
VectorXd differenceConfiguration(const Model& model, const VectorXd& q0, const VectorXd& q1);

// The unit quaternion [x, y, z, w] of q exp(u^) (u in the body frame), renormalized; `out` may alias `q`.
void rotateQuaternion(const double* q, const Vector3d& u, double* out);

}  // namespace cmtm
