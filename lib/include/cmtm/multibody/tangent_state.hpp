// A state in the tangent joint conventions, those of Pinocchio (and of MuJoCo's ball joints): a spherical joint's
// configuration is a unit quaternion [qx, qy, qz, qw], a free joint's [p; quaternion], and every joint's velocity
// and acceleration are its child-frame motion nu = S(q) dq and nudot = S(q) ddq + Sdot dq (linear first); the
// torques are the generalized forces f with tau = S(q)^T f. Our rotation-vector ("coordinate") joints convert
// through J_r(phi) (docs/theory.md §3.2); revolute, prismatic and tangent joints are copied. Joints stay in the
// model's order (a map to Pinocchio's own joint order, by names, is the Python module's cmtm.pinocchio).
#pragma once

#include "cmtm/multibody/state.hpp"

namespace cmtm {

struct TangentState {
  VectorXd q;  // the joints' configurations in the model's order, nq entries each of tangentNq (4 for spherical, 7 free)
  VectorXd v;  // nu_i = S_i(q_i) dq_i per joint (nv)
  VectorXd a;  // nudot_i = S_i ddq_i + Sdot_i dq_i per joint (nv)
};

// Entries of one joint's configuration in the tangent conventions (4 spherical, 7 free, else its nq); their total;
// the q index of link i's joint in that vector (-1 for a fixed joint).
int tangentJointNq(const Link& link);
int tangentNq(const Model& model);
std::vector<int> tangentQIndices(const Model& model);

TangentState toTangentState(const Model& model, const State& state);
// The inverse: rotation vectors phi = log R with |phi| <= pi (a state with |phi| > pi comes back as its equivalent).
// Throws cmtm::Error on wrong sizes, non-finite entries or a quaternion whose norm is not 1 within 1e-6.
State fromTangentState(const Model& model, const TangentState& tangent);

// Torques as the tangent conventions' generalized forces, f = S(q)^-T tau, and back, tau = S(q)^T f.
VectorXd toTangentTorque(const Model& model, const VectorXd& q, const VectorXd& tau);
VectorXd fromTangentTorque(const Model& model, const VectorXd& q, const VectorXd& f);

}  // namespace cmtm
