// The JSON state format {"q": [...nq...], "dq": [...nv...], "ddq": [...nv...]} (docs/model-format.md).
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "cmtm/multibody/state.hpp"

namespace cmtm {

nlohmann::json stateToJson(const State& state);
// Reads and validates a state; `source` names the file in error messages.
State stateFromJson(const Model& model, const nlohmann::json& j, const std::string& source);
State loadState(const Model& model, const std::string& path);

}  // namespace cmtm
