// The quantities whose Jacobians cmtm computes, named as on the command line:
//   torque                  all joint torques (nv rows)
//   torque-row:JOINT        the torque(s) of one joint (nv_j rows)
//   joint-force:JOINT       joint constraint force fJ of the joint's child link, body frame (6 rows: F, n)
//   inertial-force:LINK     inertial force f of a link incl. gravity, body frame (6 rows)
//   link:LINK_OR_FRAME      body-frame pose/velocity/acceleration variation (18 rows: dx(6), dv(6), da(6));
//                           its value is [p(3), R row-major(9), v(6), a(6)]
//   link-world:LINK_OR_FRAME world position, velocity, acceleration of the frame origin (9 rows)
//   wrench                  total external wrench, world frame (6 rows: F, n about the world origin)
//   zmp[:h]                 ZMP on the plane z = h, default h = 0 (2 rows: x, y)
//   forward-dynamics        ddq = FD(q, dq, tau) of all joints (nv rows), at tau = RNEA(q, dq, ddq) of the state
//   forward-dynamics-row:JOINT  ddq of one joint (nv_j rows), same operating point
// Jacobian columns are [delta q | delta dq | delta ddq] (3 nv), see cmtm_derivatives.hpp; for the two
// forward-dynamics quantities they are [delta q | delta dq | delta tau] (forward_dynamics_derivatives.hpp): the
// state's ddq is the operating point's acceleration, FD(q, dq, RNEA(q, dq, ddq)) = ddq.
#pragma once

#include <string>
#include <vector>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm {

enum class QuantityKind {
  Torque, TorqueRow, JointForce, InertialForce, Link, LinkWorld, Wrench, Zmp, ForwardDynamics, ForwardDynamicsRow
};
// torque, torque-row / forward-dynamics, forward-dynamics-row: the two families the peers compute.
inline bool isTorqueQuantity(QuantityKind k) { return k == QuantityKind::Torque || k == QuantityKind::TorqueRow; }
inline bool isForwardDynamicsQuantity(QuantityKind k) {
  return k == QuantityKind::ForwardDynamics || k == QuantityKind::ForwardDynamicsRow;
}

struct Quantity {
  QuantityKind kind = QuantityKind::Torque;
  std::string name;  // as given, e.g. "torque-row:j1"
  int link = -1;     // the link of TorqueRow, ForwardDynamicsRow, JointForce, InertialForce
  Frame frame;       // Link, LinkWorld
  double zmp_height = 0.0;
  std::uint64_t model_fingerprint = 0;  // the model parseQuantity read it on (checked by getQuantityJacobian)
};

// Parses a quantity name against a model. Throws cmtm::Error for unknown names, links, joints or frames.
Quantity parseQuantity(const Model& model, const std::string& name);
// Rows of the quantity's Jacobian, and the length of its value vector.
int jacobianRows(const Model& model, const Quantity& q);
int valueSize(const Model& model, const Quantity& q);
// Every quantity of a model, for validation: torque, wrench, zmp, and per link/joint the others.
std::vector<Quantity> allQuantities(const Model& model);

struct JacobianResult {
  VectorXd value;            // the quantity at the state
  Eigen::MatrixXd jacobian;  // rows x 3nv
};

// CMTM (docs/theory.md §5): one computeCmtmDerivatives pass into `data`, then getQuantityJacobian; a torque-row
// quantity takes the faster reverse-mode route instead (torqueRowAdjoint, gradient/dgc.hpp: light pass only), and
// the forward-dynamics quantities the routes of forward_dynamics_derivatives.hpp (full Jacobian, or one row in
// O(N)) at tau = RNEA(state), with buffers of their own (`data` is not used).
JacobianResult cmtmJacobian(const Model& model, const State& state, const Quantity& q, CmtmData& data);
// A torque or torque-row quantity's value and Jacobian out of all torques `tau` (nv) and their full Jacobian
// (nv x 3 nv): the peers compute those two and let this pick (throws for other quantities, naming `method`).
JacobianResult torqueQuantity(const Model& model, const Quantity& q, const VectorXd& tau, const Eigen::MatrixXd& full,
                              const std::string& method);
// The same for forward-dynamics and forward-dynamics-row out of all joint accelerations `ddq` and their full
// Jacobian (nv x 3 nv, [q | dq | tau]).
JacobianResult forwardDynamicsQuantity(const Model& model, const Quantity& q, const VectorXd& ddq,
                                       const Eigen::MatrixXd& full, const std::string& method);
// The quantity's value and Jacobian read out of `data` after computeCmtmDerivatives (no pass): the getter of
// cmtm_derivatives.hpp for its kind. Resizes `out`. Throws cmtm::Error for the forward-dynamics quantities, which
// are not read out of a CmtmData (cmtmJacobian computes them).
void getQuantityJacobian(const Model& model, const CmtmData& data, const Quantity& q, JacobianResult& out);
// The Suleiman baseline (suleiman.hpp): torque and torque-row quantities of 1-DOF-joint models only.
JacobianResult suleimanJacobian(const Model& model, const State& state, const Quantity& q);

}  // namespace cmtm

namespace cmtm {

// Names of the Jacobian rows, e.g. "tau[j1]", "dx.wx", "F.z" (documented order for eval output).
std::vector<std::string> rowLabels(const Model& model, const Quantity& q);
// Family name of a quantity kind: "torque", "torque-row", "joint-force", ...
const char* familyName(QuantityKind kind);

}  // namespace cmtm
