// The registry as the outputs show it: methods.json (what each measured method computes, its provider, tolerance,
// figures and plot style; scripts/plot_scaling.py draws from it) and the table of `cmtm-bench methods`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "method_registry.hpp"

namespace cmtm::cli {

nlohmann::json methodsJson(const std::vector<const methods::BenchMethod*>& list);
// Every method of this build's registry, one line each, and the peers that are missing.
std::string methodsText();
// The whole registry of this build as methods.json, with the peers' versions and the missing peers.
nlohmann::json registryJson();

}  // namespace cmtm::cli
