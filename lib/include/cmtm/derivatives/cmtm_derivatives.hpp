// Jacobians of link motion, inertial forces, joint constraint forces, joint torques, the external wrench and the
// ZMP with respect to xi = [q; dq; ddq] by the CMTM method (spec §3.1, §5, §7). One computeCmtmDerivatives()
// pass, O(N), fills a CmtmWorkspace; the getters below read the Jacobians out of it.
//
// Column layout of every Jacobian (3 nv columns): [delta q (nv) | delta dq (nv) | delta ddq (nv)], where delta q
// is the tangent variation (q (+) delta) for tangent joints. Pose rows are body-frame variations
// delta x = [R^T dp; (R^T dR)^vee].
#pragma once

#include <vector>

#include "cmtm/spatial/cmtm_algebra.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// Deliberate mistakes of spec §9, injected only by the negative-control tests to show that they are detected.
struct PitfallInjection {
  bool drop_torque_correction = false;   // N2: forget D_j
  bool naive_joint_jet = false;          // N3/N4: Sbar = diag(S, S, S/2) for every joint
  bool drop_joint_frame_motion = false;  // N1: drop bar(fJ_j) E0
  bool unprimed_composite = false;       // N6: M_k instead of M'_k = M_k - bar(f_k) E0
  bool drop_gravity_term = false;        // N7: forget -M [g_j x]
};

// Every buffer of the CMTM pass. Sized once per model; computeCmtmDerivatives does not allocate.
struct CmtmWorkspace {
  explicit CmtmWorkspace(const Model& model);

  std::vector<JointMotion<double>> joint;  // T_J, nu, nudot
  std::vector<JointJet> jet;               // S, Sdot, Sddot, Sbar
  std::vector<Cmtm> relative;              // lambda(j) X j, the triple (relT_j, nu_j, nudot_j)
  std::vector<Cmtm> world;                 // X_j = X_lambda * lambda X j, the triple (T_j, v_j, a_j)
  std::vector<Vector6d> f, fJ;             // inertial and joint constraint forces (body frames)
  VectorXd tau;                            // joint torques
  Vector6d fw = Vector6d::Zero();          // external wrench, world frame
  std::vector<Matrix6x18d> composite;      // X_j^* I_j X_j^-1: composite operator of Eq. 42 on world jets
  std::vector<Matrix6x18d> G;              // W_j + bar(X_j^* fJ_j) E0; X_j^T G_j is the joint-force row operator
  std::vector<JointRowMap> SG;             // s_j^T G_j: torque row operator on world jets
  std::vector<JointJetMap> Z;              // X_i Sbar_i: world jets of joint i
  std::vector<JointForceMap> F;            // X_i^* I_i Sbar_i: world force columns of joint i (spec §5.5)
  std::vector<JointSubspace> s;            // X_j S_j: world motion subspace
  std::vector<JointSquare> D;              // torque correction D_j(q_j, fJ_j)
  mutable std::vector<char> in_subtree;    // scratch of the getters' subtree sweeps
  PitfallInjection pitfalls;               // all false except in negative-control tests
};

// The light part, O(N) and about one RNEA: CMTM chain-product forward kinematics, joint jets Sbar, inertial and
// joint forces, torques and the external wrench. Enough for DGC gradients (dgc.hpp).
void computeCmtmDynamics(const Model& model, const State& state, CmtmWorkspace& ws);
// computeCmtmDynamics plus everything the Jacobian getters below read (M_j, composites, Z_i, F_i, row operators).
void computeCmtmDerivatives(const Model& model, const State& state, CmtmWorkspace& ws);

// CMTM of a named frame (link j with a constant offset): X_j (offset, 0, 0).
Cmtm frameCmtm(const CmtmWorkspace& ws, const Frame& frame);

// The inertial-force operator M_j of spec §5.2 (6 x 18, body frame), from the workspace's kinematics.
Matrix6x18d inertialForceOperator(const Model& model, const CmtmWorkspace& ws, int link);

// Each getter writes a (rows x 3nv) matrix into `out`, which must already have that size.
// Link jet variation [delta x; delta v; delta a] of a frame (18 rows, spec §5.1).
void linkJacobian(const Model& model, const CmtmWorkspace& ws, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out);
// World-frame position, velocity and acceleration of the frame origin (9 rows, spec §5.1 conversion).
void linkWorldJacobian(const Model& model, const CmtmWorkspace& ws, const Frame& frame, Eigen::Ref<Eigen::MatrixXd> out);
// Inertial force f_j (6 rows, spec §5.2).
void inertialForceJacobian(const Model& model, const CmtmWorkspace& ws, int link, Eigen::Ref<Eigen::MatrixXd> out);
// Joint constraint force fJ_j in body frame j (6 rows, spec §5.3).
void jointForceJacobian(const Model& model, const CmtmWorkspace& ws, int link, Eigen::Ref<Eigen::MatrixXd> out);
// The torque rows of the joint of `link` (nv_j rows, spec §5.4), O(N).
void torqueRowJacobian(const Model& model, const CmtmWorkspace& ws, int link, Eigen::Ref<Eigen::MatrixXd> out);
// All torques (nv rows), O(N^2).
void torqueJacobian(const Model& model, const CmtmWorkspace& ws, Eigen::Ref<Eigen::MatrixXd> out);
// External wrench in the world frame (6 rows, spec §5.5).
void wrenchJacobian(const Model& model, const CmtmWorkspace& ws, Eigen::Ref<Eigen::MatrixXd> out);
// ZMP on the plane z = h (2 rows). Throws cmtm::Error if |F_z| < min_fz.
void zmpJacobian(const Model& model, const CmtmWorkspace& ws, double h, Eigen::Ref<Eigen::MatrixXd> out,
                 double min_fz = 1e-6);

// Partial derivative P = d(zmp)/d(fw) (2 x 6, spec §4).
Eigen::Matrix<double, 2, 6> zmpPartial(const Vector6d& fw, double h, double min_fz = 1e-6);

}  // namespace cmtm
