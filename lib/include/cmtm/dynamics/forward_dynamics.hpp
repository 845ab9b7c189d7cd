// Forward dynamics ddq = FD(q, dq, tau) = M(q)^-1 (tau - b(q, dq)) by Featherstone's articulated-body algorithm
// (ABA; RBDA, Featherstone 2008, Table 7.1) in body frames with gravity folded into the root acceleration
// (docs/theory.md §13). ABA rather than a factorization of M: it is O(N) on every tree, and the articulated
// factors it leaves behind (U_i, D_i^-1) solve M x = b for any further right-hand side in O(N) again, which is
// what the gradient of a cost of ddq needs (lambda = M^-1 mu); a dense or tree-sparse factorization of M is O(N^2)
// to form and O(N d) per solve (d the depth), the price the full Jacobian pays anyway (forward_dynamics_derivatives.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

// The buffers of one forward-dynamics evaluation, sized once for a model (one entry per link, body frames i).
struct AbaData {
  explicit AbaData(const Model& model);

  std::vector<JointMotion<double>> joint;  // T_J(q_j), nu_j = S_j dq_j, nudot_j = Sdot_j dq_j (ddq = 0)
  std::vector<Pose3d> liMi;                // pose of link i in its parent: T_off,i T_J,i
  std::vector<Vector6d> v;                 // body twist
  std::vector<Vector6d> c;                 // velocity-product acceleration Sdot dq + v x nu
  std::vector<Vector6d> a;                 // a_i - g_i: body acceleration relative to free fall (gravity folded)
  std::vector<Matrix6d> body_inertia;      // M_i as a 6 x 6 matrix (constant: formed once)
  std::vector<Matrix6d> IA;                // articulated inertia I^A_i (its own body plus its articulated subtree)
  std::vector<Vector6d> pA;                // articulated bias force p^A_i
  std::vector<JointSubspace> S;            // motion subspace S_i (6 x nv_i), child frame
  std::vector<JointSubspace> U;            // U_i = I^A_i S_i
  std::vector<JointSquare> Dinv;           // D_i^-1 = (S_i^T I^A_i S_i)^-1, the pivots of M's tree factorization
  VectorXd u;                              // u_i = tau_i - S_i^T p^A_i (nv)
  VectorXd ddq;                            // the result (nv)
  VectorXd zero_nv;                        // ddq = 0 for the joint motions
  std::vector<Vector6d> solve_force, solve_acc;  // scratch of solveMassMatrix
  VectorXd solve_u;
  std::uint64_t model_fingerprint = 0;
  bool factors_ready = false;  // U, Dinv and liMi belong to the last forwardDynamics call
};

// ddq = FD(q, dq, tau): the articulated-body algorithm. Uses model, q (nq), dq, tau (nv), validated (cmtm::Error
// naming the field). Fills every member of `data`; returns data.ddq. No allocation. Throws cmtm::Error naming the
// joint when the mass matrix is singular there (a pivot D_i that is not positive beyond rounding: the bodies the
// joint moves have no inertia along its motion, e.g. a massless leaf).
const VectorXd& forwardDynamics(const Model& model, const VectorXd& q, const VectorXd& dq, const VectorXd& tau,
                                AbaData& data);

// x = M(q)^-1 b with the articulated factors of the last forwardDynamics call (its q): one backward and one forward
// pass, O(N), no velocity or gravity terms. Uses data.liMi, S, U, Dinv. Fills x (nv; may not alias b) and the
// solve_* scratch. No allocation once x has size nv.
void solveMassMatrix(const Model& model, AbaData& data, const Eigen::Ref<const VectorXd>& b, Eigen::Ref<VectorXd> x);

}  // namespace cmtm
