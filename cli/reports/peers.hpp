// The peer libraries as the command line sees them: whether each is compiled in, and its methods with a clear
// error when it is not.
#pragma once

#include "cmtm/derivatives/quantity.hpp"

namespace cmtm::cli {

// True when the Pinocchio peer is compiled in (methods pinocchio, pinocchio-rnea, pinocchio-full, pinocchio-route).
bool havePinocchio();
// peer::pinocchioJacobian, or cmtm::Error saying how to build the peer.
JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q);

}  // namespace cmtm::cli
