// State selection shared by commands: --state FILE or --seed K (random state on the manifold).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "cmtm/multibody/state.hpp"

namespace cmtm::cli {

struct StateSelection {
  std::string file;
  std::uint64_t seed = 1;
};

void addStateOptions(CLI::App& app, StateSelection& sel);
State loadSelectedState(const Model& model, const StateSelection& sel);

}  // namespace cmtm::cli
