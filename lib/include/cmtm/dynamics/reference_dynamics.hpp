// Reference forward kinematics and recursive Newton-Euler inverse dynamics in body frames (spec §4).
// Templated on the scalar so that double and ceres::Jet share one implementation: the Jet instantiation is the
// autodiff reference the analytic Jacobians are checked against. Definitions: reference_dynamics_impl.hpp.
#pragma once

#include <vector>

#include "cmtm/multibody/joint_model.hpp"
#include "cmtm/multibody/model.hpp"

namespace cmtm {

// Every buffer of one reference evaluation, sized once for a model so that evaluations do not allocate.
template <class S>
struct RneaData {
  explicit RneaData(const Model& model);

  std::vector<JointMotion<S>> joint;  // T_J, nu, nudot per link
  std::vector<Pose<S>> relative;      // pose of link j in its parent: T_off * T_J
  std::vector<Pose<S>> world;         // pose of link j in the world
  std::vector<Vec6<S>> v, a;          // body twist and its body-frame derivative
  std::vector<Vec6<S>> f;             // inertial force incl. gravity, f = M(a - g_j) + v x* M v
  std::vector<Vec6<S>> fJ;            // joint constraint force (body frame of j)
  VecX<S> tau;                        // joint torques, size nv
  Vec6<S> fw = Vec6<S>::Zero();       // total external wrench in the world frame, sum_k X_k^* f_k
};

// Poses, body twists and accelerations of all links (spec §3.1 recursion). `delta` (size nv or empty) perturbs
// the configuration as q (+) delta (additive for coordinate joints, right-multiplicative for tangent joints).
template <class S>
void referenceForwardKinematics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq,
                                const VecX<S>& delta, RneaData<S>& ws);

// Forward kinematics, then inertial forces, joint constraint forces, torques and the external wrench (spec §4).
template <class S>
void referenceInverseDynamics(const Model& model, const VectorXd& q, const VecX<S>& dq, const VecX<S>& ddq,
                              const VecX<S>& delta, RneaData<S>& ws);

// Kinetic energy sum_j 1/2 v_j^T M_j v_j and potential energy -sum_j m_j g . c_j(world), after forward kinematics.
template <class S>
S kineticEnergy(const Model& model, const RneaData<S>& ws);
template <class S>
S potentialEnergy(const Model& model, const RneaData<S>& ws);

// ZMP on the horizontal world plane z = h from the external wrench f^w = [F; n] (spec §4). Throws cmtm::Error
// when |F_z| < min_fz: the ZMP is undefined there, and dividing would return a silent wrong answer.
Eigen::Vector2d zmpOnPlane(const Vector6d& fw, double h, double min_fz = 1e-6);

extern template struct RneaData<double>;
extern template void referenceForwardKinematics<double>(const Model&, const VectorXd&, const VectorXd&,
                                                        const VectorXd&, const VectorXd&,
                                                        RneaData<double>&);
extern template void referenceInverseDynamics<double>(const Model&, const VectorXd&, const VectorXd&,
                                                      const VectorXd&, const VectorXd&, RneaData<double>&);
extern template double kineticEnergy<double>(const Model&, const RneaData<double>&);
extern template double potentialEnergy<double>(const Model&, const RneaData<double>&);

}  // namespace cmtm
