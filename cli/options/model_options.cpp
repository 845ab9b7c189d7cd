#include "options/model_options.hpp"
#include "options/validators.hpp"

#include <fmt/core.h>

namespace cmtm::cli {

void addModelOptions(CLI::App& app, ModelSelection& sel, bool positional, const std::string& seed_option) {
  const std::string help = std::string("robot model: ") + modelSpecHelp();
  if (positional)
    app.add_option("model", sel.spec, help)->required()->check(nonEmpty());
  else
    app.add_option("-m,--model", sel.spec, help)->required()->check(nonEmpty());
  app.add_flag("--floating-base", sel.options.floating_base, "add a free-floating base joint at the root");
  app.add_option(seed_option, sel.options.seed, "seed of the random model generators")
      ->capture_default_str()
      ->check(seedValue());
}

Model loadSelectedModel(const ModelSelection& sel) {
  std::vector<std::string> warnings;
  Model model = loadModel(sel.spec, sel.options, &warnings);
  for (const std::string& w : warnings) fmt::print(stderr, "warning: {}: {}\n", sel.spec, w);
  return model;
}

}  // namespace cmtm::cli
