// cmtm-bench check: the regression gate CI runs. Re-runs validation and a quick scaling run, then fails (exit 1)
// when an error exceeds its tolerance, a fitted slope leaves its band, or a method's time ratio to the in-run RNEA
// worsens by more than 1.5x (CMTM methods) or 2x (references) against the stored baseline. Gates use in-run ratios
// and slopes, never absolute times.
#include <filesystem>
#include <fmt/core.h>
#include <memory>
#include <optional>

#include "output/build_info.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/io/input_file.hpp"
#include "cmtm/io/model_source.hpp"
#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "registration.hpp"
#include "reports/scaling.hpp"
#include "reports/validation.hpp"

namespace cmtm::cli {
namespace {


// Slope bands over N = 20..160 (figure, method, min, max). docs/results.md, "The regression gate", explains the
// jacobian-route band.
struct Band {
  int figure;
  const char* method;
  double min, max;
};
const Band kBands[] = {{3, "cmtm-row", 0.0, 1.35},     {3, "cmtm-row-adjoint", 0.0, 1.35},
                       {4, "dgc", 0.0, 1.35},         {5, "dgc", 0.0, 1.35},
                       {3, "suleiman-row", 1.6, 9.0}, {5, "jacobian-route", 1.2, 9.0}};

nlohmann::json ratios(const ScaleResult& r) {
  nlohmann::json a = nlohmann::json::array();
  for (const ScaleRow& x : r.rows) {
    const ScaleRow* rnea = findRow(r, x.figure, "rnea", x.n);
    if (!rnea || x.method == "rnea") continue;
    a.push_back({{"figure", x.figure}, {"method", x.method}, {"n", x.n}, {"ratio", x.median_ns / rnea->median_ns}});
  }
  return a;
}

// One ratio of a baseline written by --write-baseline.
struct BaselineRatio {
  int figure = 0, n = 0;
  std::string method;
  double ratio = 0;
};

// The baseline's ratios, read and checked before the (long) run: every error names the file and the field.
// A missing file means "no ratio gate"; any other unreadable file is an error.
std::optional<std::vector<BaselineRatio>> readBaseline(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  const nlohmann::json base = nlohmann::json::parse(readInputFile(file, "baseline"), nullptr, false);
  if (base.is_discarded()) throw Error(file + ": malformed JSON (write a baseline with check --write-baseline FILE)");
  if (!base.is_object() || !base.contains("ratios") || !base.at("ratios").is_array())
    throw Error(file + ": field 'ratios' must be an array of {figure, method, n, ratio} (write a baseline with check --write-baseline FILE)");
  std::vector<BaselineRatio> out;
  const nlohmann::json& a = base.at("ratios");
  for (size_t k = 0; k < a.size(); ++k) {
    const std::string at = file + ": ratios[" + std::to_string(k) + "]";
    const nlohmann::json& b = a.at(k);
    if (!b.is_object()) throw Error(at + ": expected an object {figure, method, n, ratio}");
    const auto field = [&](const char* key) -> const nlohmann::json& {
      if (!b.contains(key)) throw Error(at + ": missing field '" + key + "'");
      return b.at(key);
    };
    BaselineRatio r;
    if (!field("figure").is_number_integer()) throw Error(at + ".figure: expected an integer");
    if (!field("n").is_number_integer()) throw Error(at + ".n: expected an integer");
    if (!field("method").is_string()) throw Error(at + ".method: expected a method name");
    if (!field("ratio").is_number() || !(field("ratio").get<double>() > 0))
      throw Error(at + ".ratio: expected a positive number");
    r.figure = b.at("figure").get<int>(), r.n = b.at("n").get<int>();
    r.method = b.at("method").get<std::string>(), r.ratio = b.at("ratio").get<double>();
    out.push_back(r);
  }
  return out;
}

}  // namespace

int runCheck(const CheckOptions& o) {
  const std::optional<std::vector<BaselineRatio>> baseline = readBaseline(o.baseline);
  if (!o.write_baseline.empty()) checkOutputsBeforeWork({{o.write_baseline}, {}});
  struct Line {
    std::string gate, subject, value, limit;
    bool ok;
  };
  std::vector<Line> lines;
  for (const char* spec : {"serial:7", "tree:12:tangent", "spherical:5", "humanoid", "humanoid:tangent"}) {
    const Model model = loadModel(spec);
    ValidationOptions vo;
    vo.states = o.quick ? 1 : 2;
    const ValidationResult v = runValidation(model, vo);
    double worst = 0;
    for (const auto& r : v.json.at("results")) worst = std::max(worst, r.at("max_rel").get<double>());
    lines.push_back({"validate", spec, fmt::format("worst {:.1e}", worst), "per-pair tolerances", v.passed});
    if (!v.passed) fmt::print("{}", v.text);
  }
  ScaleConfig sc;
  sc.sizes = {20, 40, 80, 160};
  sc.methods = {"cmtm-row", "cmtm-row-adjoint", "cmtm-full", "suleiman-row", "dgc", "jacobian-route"};
  sc.repetitions = o.quick ? 5 : 7;
  sc.fit_on_min = true;
  sc.min_time = o.quick ? 0.01 : 0.05;
  sc.fit_min_n = 20;
  sc.fit_max_n = 160;
  const ScaleResult r = measureScaling(sc);
  for (const ScaleRow& x : r.rows)
    if (x.max_rel_err >= 0) {
      const double tolerance = methods::toleranceValue(methods::methodRegistry().get(x.method, methods::isTimed, "check").tolerance);
      lines.push_back({"agreement", fmt::format("fig{} {} n={}", x.figure, x.method, x.n),
                       fmt::format("{:.1e}", x.max_rel_err), fmt::format("<= {:.0e}", tolerance), x.max_rel_err <= tolerance});
    }
  for (const Band& b : kBands)
    for (const SlopeFit& f : r.fits)
      if (f.figure == b.figure && f.method == b.method)
        lines.push_back({"slope", fmt::format("fig{} {}", f.figure, f.method), fmt::format("{:.2f}", f.slope),
                         fmt::format("[{:.2f}, {:.2f}]", b.min, b.max), f.slope >= b.min && f.slope <= b.max});
  const nlohmann::json now = ratios(r);
  if (baseline) {
    for (const BaselineRatio& b : *baseline)
      for (const auto& x : now)
        if (x.at("figure") == b.figure && x.at("method") == b.method && x.at("n") == b.n) {
          const double rb = b.ratio, rx = x.at("ratio").get<double>();
          // Each method's band is the registry's (1.5 for ours whose speed-ups docs/derivations.md records, else 2).
          const std::string method = x.at("method").get<std::string>();
          const methods::BenchMethod* m = methods::methodRegistry().find(method);
          const double band = m ? m->ratio_band : 2.0;
          lines.push_back({"ratio", fmt::format("fig{} {} n={}", x.at("figure").get<int>(), method, x.at("n").get<int>()),
                           fmt::format("{:.2f}x rnea", rx), fmt::format("<= {:g} x {:.2f}", band, rb), rx <= band * rb});
        }
  } else {
    lines.push_back({"ratio", o.baseline, "no baseline file", "-", true});
  }
  bool ok = true;
  std::string text = fmt::format("check\n{}\n{:<10} {:<34} {:>16} {:>22}  {}\n", buildInfoLine(), "gate", "subject",
                                 "value", "limit", "result");
  for (const Line& l : lines) {
    ok = ok && l.ok;
    text += fmt::format("{:<10} {:<34} {:>16} {:>22}  {}\n", l.gate, l.subject, l.value, l.limit, l.ok ? "ok" : "FAIL");
  }
  text += ok ? "CHECK PASSED\n" : "CHECK FAILED\n";
  fmt::print("{}", text);
  if (!o.write_baseline.empty()) {
    nlohmann::json slopes = nlohmann::json::array();
    for (const SlopeFit& f : r.fits)
      slopes.push_back({{"figure", f.figure}, {"method", f.method}, {"slope", f.slope}, {"r2", f.r2}});
    writeOutput(o.write_baseline, nlohmann::json{{"ratios", now}, {"slopes", slopes}, {"build", buildInfoJson()}});
  }
  return ok ? kExitSuccess : kExitCheckFailed;
}

void registerCheckCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Regression gate: validation errors, slopes of CMTM row / DGC (<= 1.35) and Suleiman row (>= 1.6), "
               "and time ratios to the in-run RNEA against a stored baseline (fail if > 1.5x worse for CMTM methods, 2x for references); exit 1 on failure");
  cmd->add_option("--baseline", o->baseline, "baseline file of time ratios (missing: ratio gate skipped)")
      ->capture_default_str();
  cmd->add_option("--write-baseline", o->write_baseline, "write this run's ratios and slopes as a new baseline");
  cmd->add_flag("--quick", o->quick, "one state per model and short benchmark repetitions (CI)");
  cmd->callback([o, &exit_code] { exit_code = runCheck(*o); });
}

}  // namespace cmtm::cli
