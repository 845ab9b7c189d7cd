// The peer libraries as the command line sees them: whether each is compiled in, and its methods with a clear
// error when it is not.
#pragma once

#include <string>

#include "cmtm/derivatives/quantity.hpp"

namespace cmtm::cli {

// True when the Pinocchio peer is compiled in (methods pinocchio, pinocchio-rnea, pinocchio-full, pinocchio-route).
bool havePinocchio();
// True when the MuJoCo peer is compiled in (methods mujoco-rnea, mujoco-fd, mujoco-fd-centred, mujoco-fd-tuned).
bool haveMujoco();
// "4.0.0", or "" without the peer.
std::string mujocoVersionString();
// peer::pinocchioJacobian, or cmtm::Error saying how to build the peer.
JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q);
// peer::mujocoJacobian for `method` = mujoco-fd (forward, step 1e-6), mujoco-fd-centred (centred, 1e-6) or
// mujoco-fd-tuned (forward, 1.5e-8); cmtm::Error saying how to build the peer without it.
JacobianResult mujocoJacobian(const Model& model, const State& state, const Quantity& q, const std::string& method);
// Whether `name` is one of those three.
bool isMujocoMethod(const std::string& name);

}  // namespace cmtm::cli
