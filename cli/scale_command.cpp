// cmtm-bench scale: the paper's scaling figures, measured side by side in one run.
#include <ctime>
#include <fmt/core.h>
#include <memory>

#include "build_info.hpp"
#include "cmtm/core/error.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "output_file.hpp"
#include "scaling.hpp"

namespace cmtm::cli {
namespace {

struct ScaleOptions {
  std::string figure = "all";
  std::string model;
  std::string sizes;
  std::vector<std::string> methods;
  int repetitions = 3;
  double min_time = 0.05;
  bool quick = false;
  std::string out = "results/scale";
};

}  // namespace

ScaleConfig scaleConfig(const std::string& figure, const std::string& model, const std::string& sizes,
                        const std::vector<std::string>& methods, int repetitions, double min_time, bool quick) {
  ScaleConfig c;
  if (figure == "all")
    c.figures = {3, 4, 5};
  else if (figure == "3" || figure == "4" || figure == "5")
    c.figures = {std::stoi(figure)};
  else
    throw Error("--figure: expected 3, 4, 5 or all, got '" + figure + "'");
  c.model = model;
  if (quick) {
    c.sizes = {10, 20, 40, 80, 160};
    c.repetitions = 3;
    c.min_time = 0.01;
  }
  if (!sizes.empty()) c.sizes = parseSizes(sizes);
  if (!quick || repetitions != 3) c.repetitions = repetitions;
  if (!quick || min_time != 0.05) c.min_time = min_time;
  c.methods = methods;
  for (const std::string& m : methods) {
    bool known = false;
    for (int f : {3, 4, 5})
      for (const std::string& k : figureMethods(f)) known = known || k == m;
    if (!known)
      throw Error("--methods: unknown method '" + m +
                  "' (rnea, cmtm-row, cmtm-full, suleiman-row, autodiff-row, fd-row, dgc, jacobian-route, "
                  "autodiff-grad, fd-grad)");
  }
  if (c.repetitions < 1) throw Error("--repetitions must be at least 1");
  if (!(c.min_time > 0)) throw Error("--min-time must be positive");
  return c;
}

void writeScaleOutputs(const std::string& dir, const ScaleResult& r, const std::string& command_line) {
  ensureDirectory(dir);
  writeOutput(dir + "/scale.json", r.benchmark_json);
  writeOutput(dir + "/scale.csv", scaleCsv(r));
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  writeOutput(dir + "/summary.md",
              fmt::format("# cmtm-bench scale\n\n{}  \n`{}`  \n{}  \nmodel seed {}, state seed {}, {} repetitions of at "
                          "least {} s (CPU time, median)\n\n```\n{}\n```\n",
                          date, command_line, buildInfoLine(), r.model_seed, r.state_seed, r.repetitions, r.min_time,
                          scaleTable(r)));
}

void registerScaleCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ScaleOptions>();
  CLI::App* cmd = app.add_subcommand(
      "scale", "Measure the paper's Figs. 3-5 (torque row, one-joint and all-joint torque-cost gradients) for every "
               "method on serial:N, side by side in one run; writes scale.json (Google Benchmark format), scale.csv "
               "and summary.md into --out");
  cmd->add_option("--figure", o->figure, "3, 4, 5 or all")->capture_default_str();
  cmd->add_option("-m,--model", o->model, "measure this model as a single point instead of serial:N");
  cmd->add_option("--n", o->sizes, "sizes: a list 5,10,20 or A:B:xK (default 5:160:x2)");
  cmd->add_option("--methods", o->methods, "only these methods, comma-separated (rnea is always measured: it is the time unit)")
      ->delimiter(',');
  cmd->add_option("--repetitions", o->repetitions, "repetitions per benchmark (the median is reported)")
      ->capture_default_str();
  cmd->add_option("--min-time", o->min_time, "minimum seconds per repetition")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "short run: N = 10..160, 0.01 s per repetition");
  cmd->add_option("-o,--out", o->out, "output directory")->capture_default_str();
  cmd->callback([o, &exit_code] {
    const ScaleConfig cfg = scaleConfig(o->figure, o->model, o->sizes, o->methods, o->repetitions, o->min_time, o->quick);
    const ScaleResult r = runScale(cfg);
    fmt::print("{}\n{}", buildInfoLine(), scaleTable(r));
    writeScaleOutputs(o->out, r, commandLine());
    exit_code = kExitSuccess;
  });
}

}  // namespace cmtm::cli
