// cmtm-bench validate: every quantity, every pair of methods, on K random states; exits 1 when CMTM disagrees
// with autodiff beyond 1e-9 or with finite differences beyond 1e-5 (relative to max(1, |reference|)).
#include <fmt/core.h>

#include <memory>

#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "options/model_options.hpp"
#include "output/output_file.hpp"
#include "reports/validation.hpp"
#include "options/validators.hpp"

namespace cmtm::cli {

int runValidate(const ValidateOptions& o) {
  const Model model = loadSelectedModel(o.model);
  PlannedOutputs outputs;
  for (const std::string& f : {o.json_out, o.csv_out})
    if (!f.empty()) outputs.files.push_back(f);
  checkOutputsBeforeWork(outputs);
  const ValidationResult r = runValidation(model, o.options);
  fmt::print("{}", r.text);
  OutputBatch files;
  if (!o.json_out.empty()) files.add(o.json_out, r.json);
  if (!o.csv_out.empty()) files.add(o.csv_out, r.csv);
  files.commit();
  return r.passed ? kExitSuccess : kExitCheckFailed;
}

void registerValidateCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Compare CMTM, autodiff and finite-difference Jacobians of every quantity, and DGC gradients of "
      "every cost family with the Jacobian route, autodiff and FD, on random states; exit 1 if CMTM/DGC "
      "differ from autodiff by > 1e-9, from FD by > 1e-5, or DGC from the Jacobian route by > 1e-12");
  addModelOptions(*cmd, o->model, false, "--model-seed");
  cmd->add_option("--states", o->options.states, "number of random states (1 to 10000)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", o->options.seed, "seed of the first random state")->capture_default_str()->check(seedValue());
  cmd->add_option("--quantities", o->options.quantities,
                  "families (torque, torque-row, joint-force, inertial-force, link, link-world, wrench, zmp, forward-dynamics, "
                  "forward-dynamics-row) or "
                  "single quantities (default: all)")
      ->delimiter(',');
  cmd->add_flag("!--no-gradients", o->options.gradients, "skip the DGC gradient checks");
  cmd->add_option("--json", o->json_out, "write the results as JSON")->check(nonEmpty());
  cmd->add_option("--csv", o->csv_out, "write the results as CSV")->check(nonEmpty());
  cmd->callback([o, &exit_code] { exit_code = runValidate(*o); });
}

}  // namespace cmtm::cli
