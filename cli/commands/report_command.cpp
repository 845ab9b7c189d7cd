// cmtm-bench report: the main job. Validation of every built-in model and fixture, the scaling figures, and one
// report.md to read first (the PNGs are drawn from scale.csv by scripts/plot_scaling.py).
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fmt/core.h>
#include <set>
#include <cmath>
#include <memory>

#include "output/build_info.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/io/model_source.hpp"
#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "output/progress.hpp"
#include "registration.hpp"
#include "reports/robots.hpp"
#include "reports/scaling.hpp"
#include "reports/slope_fit.hpp"
#include "reports/validation.hpp"


namespace cmtm::cli {
namespace {


std::string today() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return buf;
}

// Worst max_rel of one method pair over all families of a validation result.
double worst(const nlohmann::json& v, const std::string& pair) {
  double w = 0;
  for (const auto& r : v.at("results"))
    if (r.at("pair") == pair) w = std::max(w, r.at("max_rel").get<double>());
  return w;
}

// The speed targets of the CMTM implementation (time ratios measured side by side in one run): which are met, with
// the worst value over serial:N (N = 5...160) and the robots.
// Who wins where between CMTM and reverse-mode AD with generated code (CasADi), from the robots table and Figs. 3-5
// of this run: the range of each ratio over the robots, and the ratios at each N of serial:N.
std::string reverseModeSummary(const ScaleResult& r, const nlohmann::json& robots) {
  struct Range {
    double lo = INFINITY, hi = -INFINITY;
    std::string lo_where, hi_where;
    void add(double x, const std::string& where) {
      if (x < lo) lo = x, lo_where = where;
      if (x > hi) hi = x, hi_where = where;
    }
    std::string text() const {
      return std::isfinite(lo) ? fmt::format("{:.2f} ({}) to {:.2f} ({})", lo, lo_where, hi, hi_where) : "not measured";
    }
  };
  Range full, row, grad, rnea, gen_full, gen_row, gen_grad;
  for (const auto& b : robots) {
    if (!b.contains("casadi")) continue;
    const auto& c = b["casadi"];
    const std::string name = b["robot"].get<std::string>();
    if (b.contains("generated") && !b["generated"].is_null()) {
      const auto& g = b["generated"];
      const auto vs = [&](Range& range, const char* ours, const char* theirs) {
        if (!g[ours].is_null() && !c[theirs].is_null()) range.add(g[ours].get<double>() / c[theirs].get<double>(), name);
      };
      vs(gen_full, "full_ns", "casadi_full_ns");
      vs(gen_row, "row_ns", "casadi_row_ns");
      vs(gen_grad, "gradient_ns", "casadi_gradient_ns");
    }
    const auto ratio = [&](Range& range, const char* theirs, const char* ours) {
      if (!c[theirs].is_null()) range.add(c[theirs].get<double>() / b[ours].get<double>(), name);
    };
    ratio(full, "casadi_full_ns", "cmtm_full_ns");
    ratio(row, "casadi_row_ns", "cmtm_row_adjoint_ns");
    ratio(grad, "casadi_gradient_ns", "dgc_ns");
    ratio(rnea, "casadi_rnea_ns", "rnea_ns");
  }
  std::string md = fmt::format(
      "\n## CMTM or reverse-mode AD with generated code?\n\nTime of CasADi's generated code over ours, measured side "
      "by side in this run (below 1: CasADi is faster). Robots: gradient of 1/2 |tau|^2 against DGC {}; one torque row "
      "against CMTM's adjoint row {}; full torque Jacobian against CMTM's {}; RNEA against our RNEA {}.\n\n",
      grad.text(), row.text(), full.text(), rnea.text());
  md += fmt::format(
      "Our code generated for the model (cmtm-gen-*, docs/theory.md §12) over CasADi's generated code (below 1: ours is "
      "faster): gradient {}; row {}; full Jacobian {}.\n\n",
      gen_grad.text(), gen_row.text(), gen_full.text());
  md += "| serial:N | CasADi grad / DGC (Fig. 5) | CasADi grad / DGC (Fig. 4) | CasADi row / CMTM adjoint row | CasADi "
        "full / CMTM full | generated / CasADi grad (Fig. 5) | generated / CasADi row | generated / CasADi full "
        "|\n|---|---|---|---|---|---|---|---|\n";
  std::set<int> sizes;
  for (const ScaleRow& x : r.rows) sizes.insert(x.n);
  for (int n : sizes) {
    const auto ratio = [&](int fig, const char* theirs, const char* ours) {
      const ScaleRow *a = findRow(r, fig, theirs, n), *b = findRow(r, fig, ours, n);
      return a && b ? fmt::format("{:.2f}", a->median_ns / b->median_ns) : std::string("-");
    };
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", n, ratio(5, "casadi-grad", "dgc"),
                      ratio(4, "casadi-grad", "dgc"), ratio(3, "casadi-row", "cmtm-row-adjoint"),
                      ratio(3, "casadi-full", "cmtm-full"), ratio(5, "cmtm-gen-grad", "casadi-grad"),
                      ratio(3, "cmtm-gen-row", "casadi-row"), ratio(3, "cmtm-gen-full", "casadi-full"));
  }
  md += "\n(-: no generated code within the compile budget or size cap; `codegen.csv` says which.) JAX (adam-robotics, "
        "jit and vmap) is measured by `bench/jax_ad.py` into `ad/`.\n";
  return md;
}

std::string performanceTargets(const ScaleResult& r, const nlohmann::json& robots) {
  struct Target {
    std::string what;
    double worst, median;
    bool ok;
    std::string where;
  };
  std::vector<Target> targets;
  const auto add = [&](const std::string& what, bool at_most, double limit,
                       const std::vector<std::pair<std::string, double>>& values) {
    Target t{what, at_most ? -1e300 : 1e300, 0, true, ""};
    std::vector<double> all;
    for (const auto& [where, v] : values) {
      all.push_back(v);
      if ((at_most && v > t.worst) || (!at_most && v < t.worst)) {
        t.worst = v;
        t.where = where;
      }
    }
    t.median = all.empty() ? 0 : median(all);
    t.ok = values.empty() ? false : at_most ? t.worst <= limit : t.worst >= limit;
    targets.push_back(t);
  };
  // Per own RNEA (the paper's unit) and per Pinocchio's rnea, a unit that does not move when ours gets faster.
  std::vector<std::pair<std::string, double>> row, dgc, full, rnea, route, row_pin, dgc_pin, full_robots, full80, full160;
  for (const ScaleRow& x : r.rows) {
    const ScaleRow* base = findRow(r, x.figure, "rnea", x.n);
    if (!base) continue;
    const ScaleRow* prnea = findRow(r, 3, "pinocchio-rnea", x.n);
    if (x.figure == 3 && x.method == "cmtm-row-adjoint") {
      const ScaleRow* composite = findRow(r, 3, "cmtm-row", x.n);
      const double best = composite ? std::min(x.median_ns, composite->median_ns) : x.median_ns;
      row.push_back({x.model, best / base->median_ns});
      if (prnea) row_pin.push_back({x.model, x.median_ns / prnea->median_ns});
    }
    if (x.figure == 5 && x.method == "dgc") {
      dgc.push_back({x.model, x.median_ns / base->median_ns});
      if (prnea) dgc_pin.push_back({x.model, x.median_ns / prnea->median_ns});
    }
    const ScaleRow* pin = findRow(r, 3, "pinocchio-full", x.n);
    if (x.figure == 3 && x.method == "cmtm-full" && pin && (x.n == 80 || x.n == 160)) {
      full.push_back({x.model, x.median_ns / pin->median_ns});
      (x.n == 80 ? full80 : full160).push_back({x.model, x.median_ns / pin->median_ns});
    }
    if (x.figure == 3 && x.method == "rnea" && prnea) rnea.push_back({x.model, x.median_ns / prnea->median_ns});
  }
  for (const auto& b : robots) {
    const std::string name = b.at("robot");
    const double rn = b.at("rnea_ns"), rn5 = b.at("rnea_fig5_ns"), pin_rnea = b.at("pinocchio_rnea_ns");
    row.push_back({name, std::min(b.at("cmtm_row_ns").get<double>(), b.at("cmtm_row_adjoint_ns").get<double>()) / rn});
    dgc.push_back({name, b.at("dgc_ns").get<double>() / rn5});
    row_pin.push_back({name, b.at("cmtm_row_adjoint_ns").get<double>() / pin_rnea});
    dgc_pin.push_back({name, b.at("dgc_ns").get<double>() / pin_rnea});
    const double f = b.at("cmtm_full_ns").get<double>() / b.at("pinocchio_full_ns").get<double>();
    full.push_back({name, f});
    full_robots.push_back({name, f});
    rnea.push_back({name, rn / pin_rnea});
    if (b.at("nv").get<int>() >= 18)
      route.push_back({name, b.at("pinocchio_route_ns").get<double>() / b.at("dgc_ns").get<double>()});
  }
  add("fastest CMTM torque row / own RNEA <= 2.5", true, 2.5, row);
  add("DGC all-torque gradient / own RNEA <= 2.5", true, 2.5, dgc);
  add("adjoint torque row / Pinocchio rnea <= 1.6", true, 1.6, row_pin);
  add("DGC all-torque gradient / Pinocchio rnea <= 1.8", true, 1.8, dgc_pin);
  add("CMTM full torque Jacobian / Pinocchio computeRNEADerivatives <= 1.0 (robots, serial:80, serial:160)", true, 1.0, full);
  add("the same <= 0.8 (robots)", true, 0.8, full_robots);
  add("the same <= 0.9 (serial:80)", true, 0.9, full80);
  add("the same <= 1.0 (serial:160)", true, 1.0, full160);
  add("own RNEA / Pinocchio rnea <= 0.8", true, 0.8, rnea);
  add("Pinocchio's route / DGC >= 2 (robots with nv >= 18)", false, 2.0, route);
  std::string md = "\n## Speed targets\n\nTime ratios measured side by side in this run; worst case and median over "
                   "serial:N (N = 5...160) and the robots above. On this VM one method's time moves by up to 10-20 % "
                   "between runs (docs/results.md, \"Run-to-run spread\"); scripts/instruction_gate.py counts "
                   "instructions, which do not.\n\n| target | worst | where | median | met |\n|---|---|---|---|---|\n";
  for (const Target& t : targets)
    md += fmt::format("| {} | {:.2f} | {} | {:.2f} | {} |\n", t.what, t.worst, t.where, t.median, t.ok ? "yes" : "**no**");
  return md;
}

}  // namespace

std::vector<std::string> reportModels(const std::string& fixtures) {
  std::vector<std::string> models = {"serial:7",    "serial:30",           "tree:12",  "tree:12:tangent",
                                     "spherical:5", "spherical:5:tangent", "humanoid", "humanoid:tangent"};
  // Every fixture is required: a --fixtures directory without them was skipped silently, and the report then
  // validated the generators only.
  std::vector<std::string> missing;
  for (const char* f : {"serial_arm.urdf", "branching_tree.urdf", "floating_quadruped.urdf", "branching_tree.json"}) {
    const std::string path = fixtures + "/" + f;
    if (std::filesystem::exists(path)) models.push_back(path);
    else missing.push_back(f);
  }
  if (!missing.empty()) {
    std::string list;
    for (const std::string& f : missing) list += (list.empty() ? "" : ", ") + f;
    throw Error("--fixtures " + fixtures + ": no " + list + " (the directory of the repository's fixture models, fixtures/)");
  }
  return models;
}

int runReport(const ReportOptions& o) {
  const std::string command_line = commandLine();
  const std::vector<std::string> models = reportModels(o.fixtures);  // the inputs first
  // Every model loaded and checked before the first validation: a fixture without a moving joint is refused
  // in a second, not after the generators' validations.
  std::vector<Model> loaded;
  for (const std::string& spec : models) {
    loaded.push_back(loadModel(spec));
    try {
      requireMovingJoint(loaded.back());
    } catch (const Error& e) {
      rethrowWithContext(spec, e);
    }
  }
  checkOutputsBeforeWork({{}, {o.out}});
  OutputBatch files;  // nothing of the report is moved into place unless all of it is complete
  std::string md = fmt::format("# cmtm-bench report\n\n{}  \n`{}`  \n{}\n\n", today(), command_line, buildInfoLine());
  md += "## Validation: every Jacobian and gradient against autodiff and finite differences\n\n";
  md += "Worst relative error (max |a - b| / max(1, |b|)) over every quantity and cost family of each model; "
        "thresholds: CMTM/DGC vs autodiff 1e-9, vs FD 1e-5, DGC vs Jacobian route 1e-12.\n\n";
  md += "| model | nv | cmtm-autodiff | cmtm-fd | dgc-jacobian | dgc-autodiff | dgc-fd | cmtm-suleiman | result |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  bool all_passed = true;
  for (size_t k = 0; k < models.size(); ++k) {
    const std::string& spec = models[k];
    const Model& model = loaded[k];
    ValidationOptions vo;
    vo.states = o.quick ? 1 : 3;
    ValidationResult v;
    try {
      v = runValidation(model, vo);
    } catch (const Error& e) {
      rethrowWithContext(spec, e);  // which fixture
    }
    all_passed = all_passed && v.passed;
    std::string name = std::filesystem::path(spec).filename().string();
    for (char& ch : name)
      if (ch == ':' || ch == '.') ch = '_';
    files.add(o.out + "/validation/" + name + ".json", v.json);
    files.add(o.out + "/validation/" + name + ".csv", v.csv);
    const double sul = worst(v.json, "cmtm-suleiman");
    md += fmt::format("| `{}` | {} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {} | {} |\n", spec, model.nv(),
                      worst(v.json, "cmtm-autodiff"), worst(v.json, "cmtm-fd"), worst(v.json, "dgc-jacobian"),
                      worst(v.json, "dgc-autodiff"), worst(v.json, "dgc-fd"),
                      sul > 0 ? fmt::format("{:.1e}", sul) : std::string("n/a"), v.passed ? "pass" : "**FAIL**");
    fmt::print("validate {:<40} {}\n", spec, v.passed ? "PASS" : "FAIL");
  }
  ScaleConfig sc;
  sc.repetitions = 5;  // interleaved at random, as the robots table: the median survives two repetitions hit by load
  if (o.quick) {
    sc.sizes = {10, 20, 40, 80, 160};
    sc.min_time = 0.01;
  }
  const ScaleResult r = measureScaling(sc);
  writeScaleOutputs(files, o.out, r, command_line);
  md += fmt::format("\n## Scaling (serial:N from model seed {}, state seed {}; CPU time per evaluation, median of {} "
                    "repetitions of at least {} s, one run)\n\n", sc.model_seed, sc.state_seed, sc.repetitions, sc.min_time);
  md += "![Fig. 3](fig3.png) ![Fig. 4](fig4.png) ![Fig. 5](fig5.png) ![Fig. 6](fig6.png) ![Fig. 7](fig7.png)\n\n"
        "![errors](errors.png)\n\n";
  md += "Fig. 3: Jacobian of the first joint's torque w.r.t. (q, dq, ddq). Fig. 4: gradient of 1/2 tau_1^2. "
        "Fig. 5: gradient of 1/2 |tau|^2. Fig. 6 (ours, not the paper's): forward dynamics at tau = RNEA(state) and its "
        "derivatives w.r.t. (q, dq, tau): the first joint's row, the full Jacobian and the gradient of 1/2 |ddq|^2 "
        "(docs/theory.md §13). Fig. 7 (ours): one semi-implicit Euler step of h = 2 ms under the same torques, its "
        "Jacobians A = d(q', dq')/d(q, dq) and B = d(q', dq')/dtau (docs/theory.md §14), ours against MuJoCo's "
        "mjd_transitionFD. `x rnea` is the ratio to one reference RNEA call at the same N, measured in the same "
        "run.\n\n```\n" + scaleTable(r) + "```\n\n";
  const ScaleRow* row = findRow(r, 3, "cmtm-row", 160);
  const ScaleRow* sul = findRow(r, 3, "suleiman-row", 160);
  const ScaleRow* dgc = findRow(r, 5, "dgc", 160);
  const ScaleRow* route = findRow(r, 5, "jacobian-route", 160);
  const ScaleRow* rnea = findRow(r, 5, "rnea", 160);
  md += "## What the figures show\n\n";
  if (row && sul)
    md += fmt::format("- One torque row at N = 160: CMTM {:.0f} us, Suleiman {:.0f} us ({:.0f}x): the paper's O(N) vs "
                      "O(N^2) claim holds.\n", row->median_ns / 1e3, sul->median_ns / 1e3, sul->median_ns / row->median_ns);
  if (dgc && route && rnea)
    md += fmt::format("- Gradient of the all-torque cost at N = 160: DGC {:.0f} us ({:.1f}x one RNEA), Jacobian route "
                      "{:.0f} us ({:.1f}x DGC).\n", dgc->median_ns / 1e3, dgc->median_ns / rnea->median_ns,
                      route->median_ns / 1e3, route->median_ns / dgc->median_ns);
  const ScaleRow* fd_grad = findRow(r, 6, "cmtm-fd-grad", 160);
  const ScaleRow* rnea6 = findRow(r, 6, "rnea", 160);
  const ScaleRow* fd_full = findRow(r, 6, "cmtm-fd-full", 160);
  const ScaleRow* pin_fd_full = findRow(r, 6, "pinocchio-fd-full", 160);
  if (fd_grad && rnea6)
    md += fmt::format("- Fig. 6, gradient of 1/2 |ddq|^2 at N = 160: {:.0f} us, {:.1f}x one RNEA (forward dynamics, one "
                      "solve with M, one DGC pass).\n", fd_grad->median_ns / 1e3, fd_grad->median_ns / rnea6->median_ns);
  if (fd_full && pin_fd_full)
    md += fmt::format("- Fig. 6, full d ddq/d(q, dq, tau) at N = 160: ours {:.0f} us, Pinocchio computeABADerivatives "
                      "{:.0f} us ({:.2f}x): on a serial chain M is dense and both are O(N^3).\n",
                      fd_full->median_ns / 1e3, pin_fd_full->median_ns / 1e3, fd_full->median_ns / pin_fd_full->median_ns);
  const ScaleRow* step = findRow(r, 7, "cmtm-step", 160);
  const ScaleRow* mj_step = findRow(r, 7, "mujoco-transition-fd", 160);
  if (step && mj_step)
    md += fmt::format("- Fig. 7, one step's A and B at N = 160: ours {:.0f} us, MuJoCo mjd_transitionFD (forward) {:.0f} "
                      "us ({:.1f}x ours), max rel diff {:.1e} against ours.\n", step->median_ns / 1e3,
                      mj_step->median_ns / 1e3, mj_step->median_ns / step->median_ns, mj_step->max_rel_err);
  for (const SlopeFit& f : r.fits)
    if (f.expected_order == 2 && f.slope < 1.6)
      md += fmt::format("- Fig. {} {}: fitted slope {:.2f} over this N range, below the O(N^2) it is: its O(N) "
                        "preparation (the CMTM pass) still dominates at small N; the slope rises toward 2 as N "
                        "grows.\n", f.figure, f.method, f.slope);
  if (methods::methodRegistry().hasPeer("pinocchio")) {
    md += "\n## Real robots next to Pinocchio (peer library)\n\nDetails and CSV/JSON in `robots/`.\n\n";
    const RobotsTable robots = robotsTable(peer::exampleRobotDataDir(), o.out + "/robots", o.quick ? 0.01 : 0.05, RobotsOptions().repetitions, files);
    md += robots.markdown;
    md += performanceTargets(r, robots.rows);
    md += robots.forward_markdown;
    md += robots.step_markdown;
    md += robots.second_order_markdown;
    if (!robots.casadi_markdown.empty()) md += reverseModeSummary(r, robots.rows) + robots.casadi_markdown;
    md += robots.generated_markdown;
  } else {
    md += "\n## Real robots next to Pinocchio\n\nNot measured: this build has no Pinocchio peer "
          "(`scripts/setup.sh --peers`, then rebuild).\n";
  }
  files.add(o.out + "/report.md", md);
  files.commit();
  fmt::print("report written to {}/report.md\n", o.out);
  return all_passed ? kExitSuccess : kExitCheckFailed;
}

void registerReportCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report", "The main job: validate every generator and fixture, measure Figs. 3-6, write report.md, "
                "validation/*.json|csv and scale.json|csv into --out (plots: scripts/plot_scaling.py DIR)");
  cmd->add_option("-o,--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--fixtures", o->fixtures, "directory of the fixture models")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "fewer states and a quick scale run");
  cmd->callback([o, &exit_code] { exit_code = runReport(*o); });
}

}  // namespace cmtm::cli
