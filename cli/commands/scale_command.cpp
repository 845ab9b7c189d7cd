// cmtm-bench scale: the paper's scaling figures, measured side by side in one run.
#include <ctime>
#include <fmt/core.h>
#include <memory>

#include "output/build_info.hpp"
#include "cmtm/core/error.hpp"
#include "commands/commands.hpp"
#include "registration.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "reports/scaling.hpp"
#include "options/validators.hpp"

namespace cmtm::cli {

int runScale(const ScaleOptions& o) {
  const ScaleConfig cfg = scaleConfig(o.figure, o.model, o.sizes, o.methods, o.repetitions, o.min_time, o.quick);
  checkOutputsBeforeWork({{}, {o.out}});
  const ScaleResult r = measureScaling(cfg);
  fmt::print("{}\n{}", buildInfoLine(), scaleTable(r));
  OutputBatch files;
  writeScaleOutputs(files, o.out, r, commandLine());
  files.commit();
  return kExitSuccess;
}

void registerScaleCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ScaleOptions>();
  CLI::App* cmd = app.add_subcommand(
      "scale", "Measure the paper's Figs. 3-5 (torque row, one-joint and all-joint torque-cost gradients) for every "
               "method on serial:N, side by side in one run; writes scale.json (Google Benchmark format), scale.csv "
               "and summary.md into --out");
  cmd->add_option("--figure", o->figure, "3, 4, 5 (the paper's), 6 (forward-dynamics derivatives), 7 (one simulation step's Jacobians), 8 (second order: the contracted Hessian of lambda^T tau, its products, Pinocchio's tensors) or all (3-7)")->capture_default_str();
  cmd->add_option("-m,--model", o->model, "measure this model as a single point instead of serial:N");
  cmd->add_option("--n", o->sizes, "sizes: a list 5,10,20 or A:B:xK (default 5:160:x2)")->check(nonEmpty());
  cmd->add_option("--methods", o->methods,
                  "only these methods, comma-separated (rnea is always measured: it is the time unit); of: " +
                      methods::methodRegistry().names(methods::isTimed))
      ->delimiter(',');
  cmd->add_option("--repetitions", o->repetitions, "repetitions per benchmark (the median is reported)")
      ->capture_default_str();
  cmd->add_option("--min-time", o->min_time, "minimum seconds per repetition (at most 60)")
      ->capture_default_str()
      ->check(seconds(60));
  cmd->add_flag("--quick", o->quick, "short run: N = 10..160, 0.01 s per repetition");
  cmd->add_option("-o,--out", o->out, "output directory")->capture_default_str();
  cmd->callback([o, &exit_code] { exit_code = runScale(*o); });
}

}  // namespace cmtm::cli
