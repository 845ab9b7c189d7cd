// cmtm-bench validate: every quantity, every pair of methods, on K random states; exits 1 when CMTM disagrees
// with autodiff beyond 1e-9 or with finite differences beyond 1e-5 (relative to max(1, |reference|)).
#include <fmt/core.h>

#include <map>
#include <memory>
#include <set>

#include "build_info.hpp"
#include "cmtm/gradient/cost.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "model_options.hpp"
#include "output_file.hpp"
#include "progress.hpp"
#include "scaling.hpp"
#include "validation.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "cmtm/reference/autodiff.hpp"

namespace cmtm::cli {
namespace {

struct ValidateOptions {
  ModelSelection model;
  ValidationOptions options;
  std::string json_out, csv_out;
};

struct Agreement {
  int count = 0;
  double max_abs = 0, max_rel = 0;
  std::string worst;
};

// The quantities selected by --quantities: family names ("torque-row") or single quantities ("link:tool").
std::vector<Quantity> selectQuantities(const Model& model, const std::vector<std::string>& wanted) {
  const std::vector<Quantity> all = allQuantities(model);
  if (wanted.empty()) return all;
  std::vector<Quantity> out;
  for (const std::string& w : wanted) {
    bool family = false;
    for (const Quantity& q : all)
      if (familyName(q.kind) == w && w.find(':') == std::string::npos) {
        out.push_back(q);
        family = true;
      }
    if (!family) out.push_back(parseQuantity(model, w));
  }
  return out;
}

const char* const kPairs[8] = {"cmtm-autodiff", "cmtm-fd", "autodiff-fd",   "dgc-jacobian",
                               "dgc-autodiff",  "dgc-fd",  "cmtm-suleiman", "cmtm-pinocchio"};

const char* const kGradientMethods[4] = {"dgc", "jacobian", "autodiff", "fd"};

// Family of a cost for the table: "grad:" and the kind of its single term, or "grad:mixed".
std::string costFamily(const Cost& c) {
  if (c.terms.size() > 1) return "grad:mixed";
  const std::string& t = c.terms[0].text;
  return "grad:" + t.substr(0, t.find(':'));
}

void accumulate(Agreement& g, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::string& name) {
  const double abs = (a - b).cwiseAbs().maxCoeff();
  const double rel = abs / std::max(1.0, b.cwiseAbs().maxCoeff());
  ++g.count;
  g.max_abs = std::max(g.max_abs, abs);
  if (rel >= g.max_rel) {
    g.max_rel = rel;
    g.worst = name;
  }
}

}  // namespace

ValidationResult runValidation(const Model& model, const ValidationOptions& opt) {
  const std::vector<Quantity> quantities = selectQuantities(model, opt.quantities);
  std::map<std::pair<std::string, int>, Agreement> table;  // (family, pair) -> agreement
  std::vector<std::string> skipped;
  CmtmData ws(model);
  const bool suleiman = [&] {  // the baseline joins the comparison where it applies (1-DOF joints)
    try {
      checkSuleimanSupported(model);
      return true;
    } catch (const Error&) {
      return false;
    }
  }();
  const bool pinocchio = [&] {  // the peer joins where it can express the model (tangent joints)
    if (!havePinocchio()) return false;
    for (const Link& L : model.links())
      if ((L.type == JointType::Spherical || L.type == JointType::Free) && L.param != Parameterization::Tangent)
        return false;
    return true;
  }();
  for (int k = 0; k < opt.states; ++k) {
    progress("validate {}: state {}/{}, {} quantities", model.name(), k + 1, opt.states, quantities.size());
    const State s = randomState(model, opt.seed + static_cast<std::uint64_t>(k));
    for (const Quantity& q : quantities) {
      JacobianResult r[3];
      try {
        r[0] = cmtmJacobian(model, s, q, ws);
        r[1] = autodiffJacobian(model, s, q);
        r[2] = finiteDifferenceJacobian(model, s, q);
      } catch (const Error& e) {
        if (q.kind != QuantityKind::Zmp) throw;
        skipped.push_back(fmt::format("{} at state {}: {}", q.name, k, e.what()));
        continue;
      }
      const int ab[3][2] = {{0, 1}, {0, 2}, {1, 2}};
      for (int p = 0; p < 3; ++p)
        accumulate(table[{familyName(q.kind), p}], r[ab[p][0]].jacobian, r[ab[p][1]].jacobian, q.name);
      if (pinocchio && (q.kind == QuantityKind::Torque || q.kind == QuantityKind::TorqueRow))
        accumulate(table[{familyName(q.kind), 7}], r[0].jacobian, pinocchioJacobian(model, s, q).jacobian, q.name);
      if (suleiman && (q.kind == QuantityKind::Torque || q.kind == QuantityKind::TorqueRow))
        accumulate(table[{familyName(q.kind), 6}], r[0].jacobian, suleimanJacobian(model, s, q).jacobian, q.name);
    }
    if (!opt.gradients) continue;
    for (const std::string& text : validationCosts(model)) {
      const Cost cost = parseCost(model, text);
      VectorXd g[4];
      try {
        for (int m = 0; m < 4; ++m) costGradient(model, s, cost, kGradientMethods[m], g[m]);
      } catch (const Error& e) {
        skipped.push_back(fmt::format("cost {} at state {}: {}", text, k, e.what()));
        continue;
      }
      for (int p = 0; p < 3; ++p) accumulate(table[{costFamily(cost), 3 + p}], g[0], g[1 + p], text);
    }
  }
  progressDone();
  bool passed = true;
  std::string text = fmt::format("validate {} (nv = {}, {} states from seed {})\n{}\n", model.name(), model.nv(),
                                 opt.states, opt.seed, buildInfoLine());
  text += fmt::format("{:<16} {:<14} {:>6} {:>11} {:>11}  {:<8} {}\n", "quantity", "methods", "count", "max abs",
                      "max rel", "check", "worst");
  nlohmann::json rows = nlohmann::json::array();
  std::string csv = "model,family,pair,count,max_abs,max_rel,worst_quantity,check\n";
  for (const auto& [key, g] : table) {
    const double tols[8] = {opt.tol_autodiff, opt.tol_fd, -1.0, opt.tol_route, opt.tol_autodiff, opt.tol_fd, 1e-12, 1e-9};
    const double tol = tols[key.second];
    const bool ok = tol < 0 || g.max_rel <= tol;
    passed = passed && ok;
    const std::string check = tol < 0 ? "-" : ok ? "ok" : "FAIL";
    text += fmt::format("{:<16} {:<14} {:>6} {:>11.3e} {:>11.3e}  {:<8} {}\n", key.first, kPairs[key.second], g.count,
                        g.max_abs, g.max_rel, check, g.worst);
    rows.push_back({{"family", key.first},
                    {"pair", kPairs[key.second]},
                    {"count", g.count},
                    {"max_abs", g.max_abs},
                    {"max_rel", g.max_rel},
                    {"worst_quantity", g.worst},
                    {"check", check}});
    csv += fmt::format("{},{},{},{},{:.6e},{:.6e},{},{}\n", model.name(), key.first, kPairs[key.second], g.count,
                       g.max_abs, g.max_rel, g.worst, check);
  }
  for (const std::string& s : skipped) text += "skipped: " + s + "\n";
  text +=
      passed ? "PASS\n"
             : fmt::format("FAIL: CMTM/DGC vs autodiff must be <= {:g}, vs fd <= {:g}, DGC vs Jacobian route <= {:g}\n",
                           opt.tol_autodiff, opt.tol_fd, opt.tol_route);
  ValidationResult result;
  result.passed = passed;
  result.text = text;
  result.csv = csv;
  result.json = nlohmann::json{{"model", model.name()},
                               {"nv", model.nv()},
                               {"states", opt.states},
                               {"seed", opt.seed},
                               {"thresholds",
                                {{"cmtm-autodiff", opt.tol_autodiff},
                                 {"cmtm-fd", opt.tol_fd},
                                 {"dgc-jacobian", opt.tol_route},
                                 {"dgc-autodiff", opt.tol_autodiff},
                                 {"dgc-fd", opt.tol_fd},
                                 {"cmtm-suleiman", 1e-12}}},
                               {"results", rows},
                               {"skipped", skipped},
                               {"passed", passed},
                               {"build", buildInfoJson()}};
  return result;
}

void registerValidateCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Compare CMTM, autodiff and finite-difference Jacobians of every quantity, and DGC gradients of "
      "every cost family with the Jacobian route, autodiff and FD, on random states; exit 1 if CMTM/DGC "
      "differ from autodiff by > 1e-9, from FD by > 1e-5, or DGC from the Jacobian route by > 1e-12");
  addModelOptions(*cmd, o->model, false, "--model-seed");
  cmd->add_option("--states", o->options.states, "number of random states")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->options.seed, "seed of the first random state")->capture_default_str();
  cmd->add_option("--quantities", o->options.quantities,
                  "families (torque, torque-row, joint-force, inertial-force, link, link-world, wrench, zmp) or "
                  "single quantities (default: all)")
      ->delimiter(',');
  cmd->add_flag("!--no-gradients", o->options.gradients, "skip the DGC gradient checks");
  cmd->add_option("--json", o->json_out, "write the results as JSON");
  cmd->add_option("--csv", o->csv_out, "write the results as CSV");
  cmd->callback([o, &exit_code] {
    const Model model = loadSelectedModel(o->model);
    const ValidationResult r = runValidation(model, o->options);
    fmt::print("{}", r.text);
    if (!o->json_out.empty()) writeOutput(o->json_out, r.json.dump(1) + "\n");
    if (!o->csv_out.empty()) writeOutput(o->csv_out, r.csv);
    exit_code = r.passed ? kExitSuccess : kExitCheckFailed;
  });
}

}  // namespace cmtm::cli
