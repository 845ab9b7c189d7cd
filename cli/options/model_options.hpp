// Model selection shared by every subcommand: a model name (file or generator), --floating-base and --seed.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "cmtm/io/model_source.hpp"

namespace cmtm::cli {

struct ModelSelection {
  std::string spec;
  ModelOptions options;
};

// Adds the model as a positional argument (info) or as --model (other commands), plus --floating-base and the
// generator seed option (`seed_option`: "--seed" for info, "--model-seed" where --seed picks the state).
void addModelOptions(CLI::App& app, ModelSelection& sel, bool positional, const std::string& seed_option);

// Loads the selected model; prints loader warnings to stderr.
Model loadSelectedModel(const ModelSelection& sel);

}  // namespace cmtm::cli
