// cmtm-bench methods: the method registry of this build — every method's name, provider, what it computes, the
// figures it is timed in and what eval and grad accept — as a table or as JSON (the format of methods.json).
#include <memory>

#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "options/validators.hpp"
#include "reports/methods_table.hpp"

namespace cmtm::cli {

struct MethodsOptions {
  bool json = false;
  std::string out = "-";
};

int runMethods(const MethodsOptions& o) {
  if (o.json) writeOutput(o.out, registryJson());
  else writeOutput(o.out, methodsText());
  return kExitSuccess;
}

void registerMethodsCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<MethodsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "methods", "List the methods of this build (scale --methods, eval --method, grad --method) and its peers");
  cmd->add_flag("--json", o->json, "write the registry as JSON (what scale writes as methods.json)");
  cmd->add_option("-o,--out", o->out, "output file ('-' = standard output)")->capture_default_str()->check(nonEmpty());
  cmd->callback([o, &exit_code] { exit_code = runMethods(*o); });
}

}  // namespace cmtm::cli
