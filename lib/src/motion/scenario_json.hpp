// The JSON readers the motion and identification scenarios share (private: nlohmann stays out of the public
// headers). Errors name `path`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cmtm/motion/scenario.hpp"

namespace cmtm {

// A trajectory's duration in seconds: below a millisecond its B-spline derivatives (ddq ~ 1/h^2) leave double
// precision for any joint travel (a horizon of 1e-200 s once ended in "field 'ddq[0]' is not finite"); above
// 10^4 s nothing is a motion to optimize.
constexpr double kMinHorizon = 1e-3;
constexpr double kMaxHorizon = 1e4;

// A motion scenario from parsed JSON.
Scenario scenarioFromJson(const nlohmann::json& j, const std::string& source, const std::string& base_directory);
// The "optimizer" object.
void optimizerSettingsFromJson(const nlohmann::json& j, const std::string& path, OptimizerSettings& settings);
// A scenario's "torque_limits": {"default": number or "model" (the model file's effort limits), "joints": {name:
// limit}}, per velocity coordinate; infinite where nothing is given.
VectorXd torqueLimitsFromJson(const nlohmann::json& scenario, const Model& model);

}  // namespace cmtm
