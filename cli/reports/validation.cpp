// Validation of every Jacobian and gradient of a model against its references: the comparison pairs are a table,
// each with its tolerance; the run is three named steps (Jacobians, gradients, the report).
#include "output/csv.hpp"
#include "reports/validation.hpp"

#include <fmt/core.h>

#include <map>
#include <optional>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/cost.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "output/build_info.hpp"
#include "cmtm/core/finite.hpp"
#include "output/progress.hpp"
#include "agreement.hpp"
#include "registration.hpp"

namespace cmtm::cli {
namespace {

// The comparison pairs, in table order: these six, then one per registry method that names a validation pair (the
// Suleiman baseline and the peers, in registry order). A negative tolerance means "reported, not checked".
enum Pair { kCmtmAutodiff, kCmtmFd, kAutodiffFd, kDgcJacobian, kDgcAutodiff, kDgcFd, kBuiltinPairs };

struct PairSpec {
  std::string name;
  double tolerance;
};

// The methods of the registry with a validation pair; the k-th is pair kBuiltinPairs + k.
std::vector<const methods::BenchMethod*> pairedMethods() {
  std::vector<const methods::BenchMethod*> out;
  for (const methods::BenchMethod& m : methods::methodRegistry().methods())
    if (!m.validation_pair.empty() && m.jacobian) out.push_back(&m);
  return out;
}

std::vector<PairSpec> pairTable(const ValidationOptions& o) {
  std::vector<PairSpec> pairs = {{"cmtm-autodiff", o.tol_autodiff}, {"cmtm-fd", o.tol_fd},
                                 {"autodiff-fd", -1.0},             {"dgc-jacobian", o.tol_route},
                                 {"dgc-autodiff", o.tol_autodiff},  {"dgc-fd", o.tol_fd}};
  for (const methods::BenchMethod* m : pairedMethods())
    pairs.push_back({m->validation_pair, methods::toleranceValue(m->tolerance)});
  return pairs;
}

struct Agreement {
  int count = 0;
  double max_abs = 0, max_rel = 0;
  std::string worst;
};

// (family, pair) -> agreement, ordered as printed.
using AgreementTable = std::map<std::pair<std::string, int>, Agreement>;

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

// The step of the finite-difference references (their default).
constexpr double kDefaultFdStep = 1e-6;

// The gradient routes compared, in this order: DGC against the other three.
const char* const kGradientMethods[4] = {"dgc", "jacobian-route", "autodiff", "fd"};

// Family of a cost for the table: "grad:" and the kind of its single term, or "grad:mixed".
std::string costFamily(const Cost& c) {
  if (c.terms.size() > 1) return "grad:mixed";
  const std::string& t = c.terms[0].text;
  return "grad:" + t.substr(0, t.find(':'));
}

// A NaN would compare false against every tolerance and pass silently: a non-finite result is an input error.
void accumulate(Agreement& g, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::string& name) {
  requireFinite(a, name);
  requireFinite(b, name);
  const double abs = methods::maxAbsDifference(a, b, name), rel = methods::maxRelativeDifference(a, b, name);
  ++g.count;
  g.max_abs = std::max(g.max_abs, abs);
  if (rel >= g.max_rel) {
    g.max_rel = rel;
    g.worst = name;
  }
}

// The paired methods that join the comparison on this model (their jacobian_refusal says nothing), with their pair.
struct Participant {
  const methods::BenchMethod* method;
  int pair;
};

std::vector<Participant> participants(const Model& model) {
  std::vector<Participant> out;
  const std::vector<const methods::BenchMethod*> paired = pairedMethods();
  for (size_t k = 0; k < paired.size(); ++k)
    if (!paired[k]->jacobian_refusal || paired[k]->jacobian_refusal(model).empty())
      out.push_back({paired[k], kBuiltinPairs + static_cast<int>(k)});
  return out;
}

// Step 1: every quantity's Jacobian by CMTM, autodiff and FD (and the baseline and peer where they apply).
void compareJacobians(const Model& model, const State& s, int k, const std::vector<Quantity>& quantities,
                      const std::vector<Participant>& with, CmtmData& data, AgreementTable& table,
                      std::vector<std::string>& skipped) {
  // The references of forward-dynamics-row:J are rows of the full ones, computed once per state: the reference
  // forward dynamics costs O(nv) RNEA calls, so one reference Jacobian per row made serial:30 take 79 s.
  std::optional<JacobianResult> forward_ad, forward_fd;
  const auto forwardReference = [&](const Quantity& q, std::optional<JacobianResult>& full, bool autodiff) {
    if (!full) {
      const Quantity all = parseQuantity(model, "forward-dynamics");
      full = autodiff ? autodiffJacobian(model, s, all) : finiteDifferenceJacobian(model, s, all);
    }
    return forwardDynamicsQuantity(model, q, full->value, full->jacobian, autodiff ? "autodiff" : "fd");
  };
  for (const Quantity& q : quantities) {
    JacobianResult r[3];
    try {
      r[0] = cmtmJacobian(model, s, q, data);
      const bool row = q.kind == QuantityKind::ForwardDynamicsRow;
      r[1] = row ? forwardReference(q, forward_ad, true) : autodiffJacobian(model, s, q);
      r[2] = row ? forwardReference(q, forward_fd, false) : finiteDifferenceJacobian(model, s, q);
    } catch (const Error& e) {
      // Undefined at this state, not wrong: the ZMP without vertical force, forward dynamics with a singular M.
      if (q.kind != QuantityKind::Zmp && !isForwardDynamicsQuantity(q.kind)) throw;
      skipped.push_back(fmt::format("{} at state {}: {}", q.name, k, e.what()));
      continue;
    }
    const char* const by[3] = {"CMTM", "autodiff", "finite differences"};
    for (int m = 0; m < 3; ++m) requireFinite(r[m].jacobian, fmt::format("{} Jacobian by {} at state {}", q.name, by[m], k));
    const int ab[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    const Pair pairs[3] = {kCmtmAutodiff, kCmtmFd, kAutodiffFd};
    for (int p = 0; p < 3; ++p)
      accumulate(table[{familyName(q.kind), pairs[p]}], r[ab[p][0]].jacobian, r[ab[p][1]].jacobian, q.name);
    for (const Participant& p : with)
      if (p.method->handles(q.kind))
        accumulate(table[{familyName(q.kind), p.pair}], r[0].jacobian,
                   p.method->jacobian(model, s, q, kDefaultFdStep).jacobian, q.name);
  }
}

// Step 2: every cost family's gradient by DGC against the Jacobian route, autodiff and FD.
// The four routes of one cost's gradient (kGradientMethods), DGC compared with each; a route that refuses (a model
// outside a reference's reach, a singular mass matrix) skips the cost with the reason.
template <class Evaluate>
void compareRoutes(const std::string& family, const std::string& text, int k, const Evaluate& evaluate,
                   AgreementTable& table, std::vector<std::string>& skipped) {
  VectorXd g[4];
  try {
    for (int m = 0; m < 4; ++m)
      evaluate(methods::methodRegistry().get(kGradientMethods[m], methods::givesGradients, "validate"), g[m]);
  } catch (const Error& e) {
    skipped.push_back(fmt::format("cost {} at state {}: {}", text, k, e.what()));
    return;
  }
  for (int m = 0; m < 4; ++m) requireFinite(g[m], fmt::format("gradient of {} by {} at state {}", text, kGradientMethods[m], k));
  const Pair pairs[3] = {kDgcJacobian, kDgcAutodiff, kDgcFd};
  for (int p = 0; p < 3; ++p) accumulate(table[{family, pairs[p]}], g[0], g[1 + p], text);
}

void compareGradients(const Model& model, const State& s, int k, AgreementTable& table,
                      std::vector<std::string>& skipped) {
  for (const std::string& text : validationCosts(model)) {
    const Cost cost = parseCost(model, text);
    compareRoutes(costFamily(cost), text, k,
                  [&](const methods::BenchMethod& m, VectorXd& g) { m.gradient(model, s, cost, g, kDefaultFdStep); },
                  table, skipped);
  }
  // The costs of forward dynamics (acceleration-fd) at the state's torques, whose accelerations are the state's.
  RneaData<double> rnea(model);
  const VectorXd tau = inverseDynamics(model, s, rnea);
  for (const std::string& text : validationAccelerationCosts(model)) {
    const VectorXd weights = *parseAccelerationCost(model, text);
    compareRoutes("acceleration-fd", text, k,
                  [&](const methods::BenchMethod& m, VectorXd& g) {
                    m.acceleration_gradient(model, s.q, s.dq, tau, weights, g, kDefaultFdStep);
                  },
                  table, skipped);
  }
}

// The largest model whose Hessians validate compares: the references cost (3 nv)^2 / 8 sweeps and 2 (3 nv)^2
// evaluations, O(N^3) (humanoid, nv 38: 1.5 s), and 0.2 s of ours.
constexpr int kMaxHessianValidationNv = 40;

// Step 2b: the Hessian of the mixed validation cost (docs/theory.md §15), ours (forward over reverse, "dgc") against
// forward-over-forward autodiff and second differences (step 1e-4), in the rows "hessian:mixed" of the gradient pairs.
void compareHessians(const Model& model, const State& s, int k, AgreementTable& table,
                     std::vector<std::string>& skipped) {
  const std::string text = validationCosts(model).back();
  if (model.nv() > kMaxHessianValidationNv) {
    if (k == 0)
      skipped.push_back(fmt::format("the Hessian of {}: nv = {} > {} (the references are O(N^3))", text, model.nv(),
                                    kMaxHessianValidationNv));
    return;
  }
  const Cost cost = parseCost(model, text);
  const char* const by[3] = {"dgc", "autodiff", "fd"};
  Eigen::MatrixXd H[3];
  try {
    for (int m = 0; m < 3; ++m)
      methods::methodRegistry().get(by[m], methods::givesHessians, "validate").hessian(model, s, cost, H[m], 1e-4);
  } catch (const Error& e) {  // the ZMP undefined at this state
    skipped.push_back(fmt::format("the Hessian of {} at state {}: {}", text, k, e.what()));
    return;
  }
  for (int m = 0; m < 3; ++m) requireFinite(H[m], fmt::format("Hessian of {} by {} at state {}", text, by[m], k));
  accumulate(table[{"hessian:mixed", kDgcAutodiff}], H[0], H[1], text);
  accumulate(table[{"hessian:mixed", kDgcFd}], H[0], H[2], text);
}

// Step 3: the table as text, CSV and JSON, checked against each pair's tolerance.
ValidationResult report(const Model& model, const ValidationOptions& opt, const AgreementTable& table,
                        const std::vector<std::string>& skipped) {
  const std::vector<PairSpec> pairs = pairTable(opt);
  bool passed = true;
  std::string text = fmt::format("validate {} (nv = {}, {} states from seed {})\n{}\n", model.name(), model.nv(),
                                 opt.states, opt.seed, buildInfoLine());
  text += fmt::format("{:<20} {:<14} {:>6} {:>11} {:>11}  {:<8} {}\n", "quantity", "methods", "count", "max abs",
                      "max rel", "check", "worst");
  nlohmann::json rows = nlohmann::json::array();
  std::string csv = "model,family,pair,count,max_abs,max_rel,worst_quantity,check\n";
  for (const auto& [key, g] : table) {
    const PairSpec& pair = pairs[static_cast<size_t>(key.second)];
    const bool ok = pair.tolerance < 0 || g.max_rel <= pair.tolerance;
    passed = passed && ok;
    const std::string check = pair.tolerance < 0 ? "-" : ok ? "ok" : "FAIL";
    text += fmt::format("{:<20} {:<14} {:>6} {:>11.3e} {:>11.3e}  {:<8} {}\n", key.first, pair.name, g.count,
                        g.max_abs, g.max_rel, check, g.worst);
    rows.push_back({{"family", key.first},
                    {"pair", pair.name},
                    {"count", g.count},
                    {"max_abs", g.max_abs},
                    {"max_rel", g.max_rel},
                    {"worst_quantity", g.worst},
                    {"check", check}});
    csv += fmt::format("{},{},{},{},{:.6e},{:.6e},{},{}\n", csvField(model.name()), csvField(key.first),
                       csvField(pair.name), g.count, g.max_abs, g.max_rel, csvField(g.worst), check);
  }
  for (const std::string& s : skipped) text += "skipped: " + s + "\n";
  text +=
      passed ? "PASS\n"
             : fmt::format("FAIL: CMTM/DGC vs autodiff must be <= {:g}, vs fd <= {:g}, DGC vs Jacobian route <= {:g}\n",
                           opt.tol_autodiff, opt.tol_fd, opt.tol_route);
  nlohmann::json thresholds = nlohmann::json::object();
  for (const PairSpec& p : pairs)
    if (p.tolerance >= 0) thresholds[p.name] = p.tolerance;
  ValidationResult result;
  result.passed = passed;
  result.text = text;
  result.csv = csv;
  result.json = nlohmann::json{{"model", model.name()},   {"nv", model.nv()},         {"states", opt.states},
                               {"seed", opt.seed},         {"thresholds", thresholds}, {"results", rows},
                               {"skipped", skipped},       {"passed", passed},         {"build", buildInfoJson()}};
  return result;
}

}  // namespace

void requireMovingJoint(const Model& model) {
  if (model.nv() == 0) throw Error("model '" + model.name() + "' has no moving joint: there is nothing to differentiate");
}

ValidationResult runValidation(const Model& model, const ValidationOptions& opt) {
  requireMovingJoint(model);
  for (const methods::BenchMethod& m : methods::methodRegistry().methods())  // validate runs every reference
    if (m.jacobian || m.gradient) m.requireWithinSize(model);
  const std::vector<Quantity> quantities = selectQuantities(model, opt.quantities);
  const std::vector<Participant> with = participants(model);
  AgreementTable table;
  std::vector<std::string> skipped;
  CmtmData data(model);
  for (int k = 0; k < opt.states; ++k) {
    progress("validate {}: state {}/{}, {} quantities", model.name(), k + 1, opt.states, quantities.size());
    const State s = randomState(model, opt.seed + static_cast<std::uint64_t>(k));
    compareJacobians(model, s, k, quantities, with, data, table, skipped);
    if (opt.gradients) {
      compareGradients(model, s, k, table, skipped);
      compareHessians(model, s, k, table, skipped);
    }
  }
  progressDone();
  return report(model, opt, table, skipped);
}

}  // namespace cmtm::cli
