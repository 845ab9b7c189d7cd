// The cmtm JSON model format (docs/model-format.md): everything a Model holds, including spherical and free
// joints and their parameterization. Reading validates like a schema and names the offending field
// ("links[3].inertial.inertia: not positive semi-definite").
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

// The JSON model of `model`. Rotations are written as 3x3 matrices so that a load gives back the same bits.
nlohmann::json modelToJson(const Model& model);

// The JSON model plus a summary at top level (nq, nv, and the joint table), as `cmtm-bench info --json` writes it.
// The summary keys are ignored on load.
nlohmann::json modelSummaryJson(const Model& model);

// The joint table: [{"name","type","parameterization","q_index","nq","v_index","nv"}] for every moving joint.
nlohmann::json jointTableJson(const Model& model);

Model modelFromJson(const nlohmann::json& j, const std::string& source);
Model loadJsonModel(const std::string& path);

}  // namespace cmtm
