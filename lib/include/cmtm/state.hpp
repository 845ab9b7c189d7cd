// Robot state (q, dq, ddq) in the model's joint order: seeded random states on the manifold, validation, and the
// JSON state format {"q": [...nq...], "dq": [...nv...], "ddq": [...nv...]}.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "cmtm/model.hpp"

namespace cmtm {

struct State {
  VectorXd q, dq, ddq;
};

// Random state: revolute angles in [-pi, pi], prismatic displacements in [-0.5, 0.5] m, rotation vectors with
// |phi| < 3 (< pi), uniform unit quaternions, free-joint positions in [-1, 1] m, dq and ddq in [-1, 1].
State randomState(const Model& model, std::uint64_t seed);

// Zero velocity and acceleration; q at the neutral configuration (zero angles, identity quaternions).
State neutralState(const Model& model);

// Throws cmtm::Error naming the field and entry: wrong lengths, NaN/Inf, quaternions of norm off 1 by > 1e-9.
void validateState(const Model& model, const State& state);

nlohmann::json stateToJson(const State& state);
// Reads and validates a state; `source` names the file in error messages.
State stateFromJson(const Model& model, const nlohmann::json& j, const std::string& source);
State loadState(const Model& model, const std::string& path);

}  // namespace cmtm
