// The registration point: the method registry of this build, with the entries of every peer compiled in. The one
// file outside the adapters that knows which peers exist (registration.cpp).
#pragma once

#include <memory>
#include <string>

#include "method_registry.hpp"
#include "simulator.hpp"

namespace cmtm::methods {

// Our methods, the references, then each peer's, in display order; built on the first call.
const MethodRegistry& methodRegistry();

}  // namespace cmtm::methods

namespace cmtm::peer {

// The robots directory of example-robot-data, installed with the Pinocchio peer ("" without it).
std::string exampleRobotDataDir();

// A simulator of the model with the geometry (MuJoCo); cmtm::Error when this build has none, or when the simulator
// refuses the model.
std::unique_ptr<Simulator> makeSimulator(const Model& model, const SimulationGeometry& geometry);

}  // namespace cmtm::peer
