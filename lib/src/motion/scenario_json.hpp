// The JSON readers the motion and identification scenarios share (private: nlohmann stays out of the public
// headers). Errors name `path`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cmtm/motion/scenario.hpp"

namespace cmtm {

// A motion scenario from parsed JSON.
Scenario scenarioFromJson(const nlohmann::json& j, const std::string& source, const std::string& base_directory);
// The "optimizer" object.
void optimizerSettingsFromJson(const nlohmann::json& j, const std::string& path, OptimizerSettings& settings);
// A scenario's "torque_limits": {"default": number or "model" (the model file's effort limits), "joints": {name:
// limit}}, per velocity coordinate; infinite where nothing is given.
VectorXd torqueLimitsFromJson(const nlohmann::json& scenario, const Model& model);

}  // namespace cmtm
