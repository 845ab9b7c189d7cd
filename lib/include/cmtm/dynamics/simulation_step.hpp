// One step of a contact-free simulation by the semi-implicit (symplectic) Euler rule MuJoCo's default integrator
// uses (docs/theory.md §14): v' = v + h FD(q, v, tau), q' = q (+)_step h v' (multibody/configuration.hpp: additive
// for coordinate joints, quaternions rotated by the body angular velocity, a tangent free joint's position moved
// by its world-frame velocity), and a rollout of K such steps under given torques.
#pragma once

#include "cmtm/dynamics/forward_dynamics.hpp"

namespace cmtm {

// Throws cmtm::Error unless h is finite and positive ("h: ..."): a zero or negative step is not a simulation.
void validateStepSize(double h);

// One semi-implicit Euler step from (q, v) under tau with step h. Uses model and the inputs (validated like
// forwardDynamics, h by validateStepSize). Fills data (the forward dynamics at (q, v, tau)), q_next (nq) and v_next (nv).
void semiImplicitEulerStep(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                           AbaData& data, VectorXd& q_next, VectorXd& v_next);

// K = taus.cols() steps from (q0, v0) with the torques of column k at step k: the configurations (nq x (K + 1)) and
// velocities (nv x (K + 1)), column 0 the start.
void simulateRollout(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus, double h,
                     AbaData& data, Eigen::MatrixXd& qs, Eigen::MatrixXd& vs);

}  // namespace cmtm
