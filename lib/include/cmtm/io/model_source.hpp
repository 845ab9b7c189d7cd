// One entry point for every way of naming a model: a URDF file (*.urdf, *.xml), a JSON model (*.json), or a
// built-in generator "serial:N", "spherical:N", "humanoid", "tree:N", each optionally followed by
// ":coord" or ":tangent" to choose the parameterization of spherical and free joints (default: coord).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

struct ModelOptions {
  bool floating_base = false;  // add a free joint at the root (see withFloatingBase)
  std::uint64_t seed = 1;      // seed of the random generators
};

Model loadModel(const std::string& spec, const ModelOptions& options = {}, std::vector<std::string>* warnings = nullptr);

// One paragraph describing the accepted model names, for --help texts.
const char* modelSpecHelp();

}  // namespace cmtm
