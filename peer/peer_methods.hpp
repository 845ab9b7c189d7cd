// Each peer adapter's entries in the method registry, defined in its own translation unit (<peer>_methods.cpp,
// built only with the peer) and called from the one registration point, peer/registration.cpp.
#pragma once

#include "method_registry.hpp"

namespace cmtm::peer {

// pinocchio-rnea, pinocchio-full (eval's `pinocchio`), pinocchio-route.
void addPinocchioMethods(methods::MethodRegistry& registry);
// mujoco-rnea, mujoco-fd, mujoco-fd-centred, mujoco-fd-tuned, mujoco-fd-route.
void addMujocoMethods(methods::MethodRegistry& registry);
// casadi-rnea, casadi-full (eval's `casadi`), casadi-row, casadi-grad, casadi-vm-full, casadi-vm-row, casadi-vm-grad.
void addCasadiMethods(methods::MethodRegistry& registry);
// cmtm-gen-rnea, cmtm-gen-full, cmtm-gen-row, cmtm-gen-grad: our code generated per model (built always).
void addGeneratedCmtmMethods(methods::MethodRegistry& registry);

}  // namespace cmtm::peer
