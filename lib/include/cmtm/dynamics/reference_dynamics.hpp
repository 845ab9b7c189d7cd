// Reference forward kinematics and recursive Newton-Euler inverse dynamics in body frames (docs/theory.md §4).
// Templated on the scalar so that double and ceres::Jet share one implementation: the Jet instantiation is the
// autodiff reference the analytic Jacobians are checked against. Definitions: reference_dynamics_impl.hpp.
#pragma once

#include <vector>

#include "cmtm/multibody/joint_model.hpp"
#include "cmtm/multibody/model.hpp"

namespace cmtm {

// The data of the reference forward kinematics and RNEA: every buffer of one evaluation, sized once for a model
// (one entry per link, parent-before-child order) so that evaluations do not allocate. One per model and thread.
template <class S>
struct RneaData {
  explicit RneaData(const Model& model);

  std::vector<JointMotion<S>> joint;  // joint j in its child frame: T_J(q_j), nu_j = S_j dq_j, nudot_j (theory §3.2)
  std::vector<Pose<S>> liMi;          // pose of link i in its parent lambda(i): T_off,i T_J,i
  std::vector<Pose<S>> oMi;           // pose of link i in the world: oMi[lambda(i)] liMi[i]
  std::vector<Vec6<S>> v, a;          // body twist of link i and its body-frame derivative (frame i)
  std::vector<Vec6<S>> f;             // inertial force incl. gravity, frame i: M_i (a_i - g_i) + v_i x* M_i v_i
  std::vector<Vec6<S>> fJ;            // joint constraint force, frame i: f_i + sum_c iX_c^* fJ_c
  VecX<S> tau;                        // joint torques S_i^T fJ_i, size nv
  Vec6<S> fw = Vec6<S>::Zero();       // total external wrench, world frame (moment about the origin): sum_i X_i^* f_i
};

// Poses, body twists and accelerations of all links (docs/theory.md §3.1 recursion). `delta` (size nv or empty) perturbs
// the configuration as q (+) delta (additive for coordinate joints, right-multiplicative for tangent joints).
template <class S>
void referenceForwardKinematics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq,
                                const VecX<S>& delta, RneaData<S>& ws);

// Forward kinematics, then inertial forces, joint constraint forces, torques and the external wrench (docs/theory.md §4).
template <class S>
void referenceInverseDynamics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq,
                              const VecX<S>& delta, RneaData<S>& ws);

// Reference forward dynamics ddq = M(q)^-1 (tau - b(q, dq)) (docs/theory.md §13) through the reference RNEA: the bias
// with gravity, the mass matrix column by column without it, a dense Cholesky solve. At q (+) delta like the others.
// O(nv) RNEA calls: the independent reference of the articulated-body algorithm and, for Jet, of its derivatives.
// Throws cmtm::Error when M is not positive definite. Leaves ws at the last mass-matrix column.
template <class S>
void referenceForwardDynamics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& tau,
                              const VecX<S>& delta, RneaData<S>& ws, VecX<S>& ddq);

// Kinetic energy sum_j 1/2 v_j^T M_j v_j and potential energy -sum_j m_j g . c_j(world), after forward kinematics.
template <class S>
S kineticEnergy(const Model& model, const RneaData<S>& ws);
template <class S>
S potentialEnergy(const Model& model, const RneaData<S>& ws);

// ZMP on the horizontal world plane z = h from the external wrench f^w = [F; n] (docs/theory.md §4). Throws cmtm::Error
// when |F_z| < min_fz: the ZMP is undefined there, and dividing would return a silent wrong answer.
Eigen::Vector2d zmpOnPlane(const Vector6d& fw, double h, double min_fz = 1e-6);

// The smallest |F_z| for which the ZMP of `model` is defined: 0.1% of the robot's weight (m |g|), and at least 1e-6 N
// (for models without gravity). An absolute 1e-6 N let a 40 kg robot report a ZMP 1.5e5 m away at |F_z| = 2e-6 N.
double zmpMinVerticalForce(const Model& model);

extern template struct RneaData<double>;
extern template void referenceForwardKinematics<double>(const Model&, const VectorXd&, const VectorXd&,
                                                        const VectorXd&, const VectorXd&,
                                                        RneaData<double>&);
extern template void referenceInverseDynamics<double>(const Model&, const VectorXd&, const VectorXd&,
                                                      const VectorXd&, const VectorXd&, RneaData<double>&);
extern template void referenceForwardDynamics<double>(const Model&, const VectorXd&, const VectorXd&,
                                                      const VectorXd&, const VectorXd&, RneaData<double>&, VectorXd&);
extern template double kineticEnergy<double>(const Model&, const RneaData<double>&);
extern template double potentialEnergy<double>(const Model&, const RneaData<double>&);

}  // namespace cmtm
