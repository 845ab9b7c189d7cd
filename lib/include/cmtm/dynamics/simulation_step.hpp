// One step of a contact-free simulation by the semi-implicit (symplectic) Euler rule of MuJoCo's default integrator
// (docs/theory.md §14), and a rollout of K such steps under given torques. Per joint, with ddq = FD(q, v, tau):
//   coordinate joints     v' = v + h ddq,  q' = q + h v'   (their dq is the coordinates' rate);
//   tangent spherical     omega' = omega + h omegadot,  R' = R exp(h omega'^);
//   tangent free          omega' as above, w = nu + h (nudot + omega x nu) (MuJoCo's new world-frame linear
//                         velocity R w, seen in the old body frame), p' = p + h R w, R' = R exp(h omega'^),
//                         nu' = E^T w with E = exp(h omega'^);
// which is MuJoCo's mj_step with integrator Euler and no damping for hinges, slides, balls and free joints.
#pragma once

#include <vector>

#include "cmtm/dynamics/forward_dynamics.hpp"

namespace cmtm {

// Throws cmtm::Error unless h is finite and positive ("h: ..."): a zero or negative step is not a simulation.
void validateStepSize(double h);

// The kinematic half of the step: (q', v') from (q, v) and the accelerations ddq by the rule above.
void eulerStepKinematics(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& ddq, double h,
                         VectorXd& q_next, VectorXd& v_next);

// One semi-implicit Euler step from (q, v) under tau with step h. Uses model and the inputs (validated like
// forwardDynamics, h by validateStepSize). Fills data (the forward dynamics at (q, v, tau)), q_next (nq) and v_next (nv).
void semiImplicitEulerStep(const Model& model, const VectorXd& q, const VectorXd& v, const VectorXd& tau, double h,
                           AbaData& data, VectorXd& q_next, VectorXd& v_next);

// The linear maps of the kinematic half, per joint (blocks nv_j x nv_j, the top-left corner of each 6 x 6), in the
// delta convention of multibody/configuration.hpp for q and q':
//   delta q' = Pq delta q + Qv dv + Qa d(ddq),   dv' = Vv dv + Va d(ddq).
// Coordinate joints: Pq = Vv = I, Qv = Va = h I, Qa = h^2 I. Tangent spherical (E = exp(h omega'^), J = J_r(h omega')):
// Pq = E^T, Qv = h J, Qa = h^2 J, Vv = I, Va = h I. Tangent free: docs/theory.md §14. Depends on v, ddq and h only.
struct EulerStepMaps {
  std::vector<Matrix6d> Pq, Qv, Qa, Vv, Va;  // per link
};
void eulerStepMaps(const Model& model, const VectorXd& v, const VectorXd& ddq, double h, EulerStepMaps& maps);

// The transposed products of the maps with the co-vectors (gq', gv') of (delta q', v'), joint block by joint block,
// O(nv): out_q = Pq^T gq', out_v = Qv^T gq' + Vv^T gv', out_ddq = Qa^T gq' + Va^T gv'.
void eulerStepTransposedProducts(const Model& model, const EulerStepMaps& maps, const Eigen::Ref<const VectorXd>& gq,
                                 const Eigen::Ref<const VectorXd>& gv, Eigen::Ref<VectorXd> out_q,
                                 Eigen::Ref<VectorXd> out_v, Eigen::Ref<VectorXd> out_ddq);

// K = taus.cols() steps from (q0, v0) with the torques of column k at step k: the configurations (nq x (K + 1)),
// velocities (nv x (K + 1)), column 0 the start, and the accelerations of each step (nv x K).
void simulateRollout(const Model& model, const VectorXd& q0, const VectorXd& v0, const Eigen::MatrixXd& taus, double h,
                     AbaData& data, Eigen::MatrixXd& qs, Eigen::MatrixXd& vs, Eigen::MatrixXd& accelerations);

}  // namespace cmtm
