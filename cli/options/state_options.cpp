#include "options/state_options.hpp"
#include "cmtm/io/state_json.hpp"
#include "options/validators.hpp"

namespace cmtm::cli {

void addStateOptions(CLI::App& app, StateSelection& sel) {
  auto* file = app.add_option("--state", sel.file, "state file {\"q\":[...],\"dq\":[...],\"ddq\":[...]}")
                   ->check(nonEmpty());
  auto* seed = app.add_option("--seed", sel.seed, "seed of a random state (used when --state is not given)")
                   ->capture_default_str()
                   ->check(seedValue());
  file->excludes(seed);
}

State loadSelectedState(const Model& model, const StateSelection& sel) {
  return sel.file.empty() ? randomState(model, sel.seed) : loadState(model, sel.file);
}

}  // namespace cmtm::cli
