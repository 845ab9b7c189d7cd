// Validation of every Jacobian and gradient of a model against its references: the comparison pairs are a table,
// each with its tolerance; the run is three named steps (Jacobians, gradients, the report).
#include "reports/validation.hpp"

#include <fmt/core.h>

#include <array>
#include <map>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "cmtm/gradient/cost.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "commands/commands.hpp"
#include "output/build_info.hpp"
#include "output/finite_result.hpp"
#include "output/progress.hpp"
#include "reports/peers.hpp"

namespace cmtm::cli {
namespace {

// The comparison pairs, in table order. A negative tolerance means "reported, not checked" (two references).
enum Pair { kCmtmAutodiff, kCmtmFd, kAutodiffFd, kDgcJacobian, kDgcAutodiff, kDgcFd, kCmtmSuleiman, kCmtmPinocchio, kCmtmMujoco, kPairs };

struct PairSpec {
  const char* name;
  double tolerance;
};

std::array<PairSpec, kPairs> pairTable(const ValidationOptions& o) {
  return {{{"cmtm-autodiff", o.tol_autodiff},
           {"cmtm-fd", o.tol_fd},
           {"autodiff-fd", -1.0},
           {"dgc-jacobian", o.tol_route},
           {"dgc-autodiff", o.tol_autodiff},
           {"dgc-fd", o.tol_fd},
           {"cmtm-suleiman", 1e-12},
           {"cmtm-pinocchio", 1e-9},
           // MuJoCo's own forward differences (mjd_inverseFD, step 1e-6) err by about 1e-6 of the largest entry
           {"cmtm-mujoco-fd", 1e-5}}};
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

const char* const kGradientMethods[4] = {"dgc", "jacobian", "autodiff", "fd"};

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
  const double abs = (a - b).cwiseAbs().maxCoeff();
  const double rel = abs / std::max(1.0, b.cwiseAbs().maxCoeff());
  ++g.count;
  g.max_abs = std::max(g.max_abs, abs);
  if (rel >= g.max_rel) {
    g.max_rel = rel;
    g.worst = name;
  }
}

// Which optional methods can join the comparison on this model.
struct Participants {
  bool suleiman = false;   // the baseline: 1-DOF joints only
  bool pinocchio = false;  // the peer: tangent spherical/free joints only
  bool mujoco = false;     // the peer: models whose coordinates MuJoCo shares (no free or rotation-vector joints)
};

Participants participants(const Model& model) {
  Participants p;
  try {
    checkSuleimanSupported(model);
    p.suleiman = true;
  } catch (const Error&) {
  }
  p.pinocchio = havePinocchio();
  for (const Link& L : model.links())
    if ((L.type == JointType::Spherical || L.type == JointType::Free) && L.param != Parameterization::Tangent)
      p.pinocchio = false;
  p.mujoco = haveMujoco();
  for (const Link& L : model.links())
    if (L.type == JointType::Free || (L.type == JointType::Spherical && L.param != Parameterization::Tangent)) p.mujoco = false;
  if (p.mujoco) {
    try {  // MuJoCo also refuses inertias that break the triangle inequality (some random generators make them)
      mujocoJacobian(model, randomState(model, 1), parseQuantity(model, "torque"), "mujoco-fd");
    } catch (const Error&) {
      p.mujoco = false;
    }
  }
  return p;
}

// Step 1: every quantity's Jacobian by CMTM, autodiff and FD (and the baseline and peer where they apply).
void compareJacobians(const Model& model, const State& s, int k, const std::vector<Quantity>& quantities,
                      const Participants& with, CmtmData& data, AgreementTable& table, std::vector<std::string>& skipped) {
  for (const Quantity& q : quantities) {
    JacobianResult r[3];
    try {
      r[0] = cmtmJacobian(model, s, q, data);
      r[1] = autodiffJacobian(model, s, q);
      r[2] = finiteDifferenceJacobian(model, s, q);
    } catch (const Error& e) {
      if (q.kind != QuantityKind::Zmp) throw;
      skipped.push_back(fmt::format("{} at state {}: {}", q.name, k, e.what()));
      continue;
    }
    const char* const by[3] = {"CMTM", "autodiff", "finite differences"};
    for (int m = 0; m < 3; ++m) requireFinite(r[m].jacobian, fmt::format("{} Jacobian by {} at state {}", q.name, by[m], k));
    const int ab[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    const Pair pairs[3] = {kCmtmAutodiff, kCmtmFd, kAutodiffFd};
    for (int p = 0; p < 3; ++p)
      accumulate(table[{familyName(q.kind), pairs[p]}], r[ab[p][0]].jacobian, r[ab[p][1]].jacobian, q.name);
    const bool torque = q.kind == QuantityKind::Torque || q.kind == QuantityKind::TorqueRow;
    if (with.pinocchio && torque)
      accumulate(table[{familyName(q.kind), kCmtmPinocchio}], r[0].jacobian, pinocchioJacobian(model, s, q).jacobian,
                 q.name);
    if (with.mujoco && torque)
      accumulate(table[{familyName(q.kind), kCmtmMujoco}], r[0].jacobian, mujocoJacobian(model, s, q, "mujoco-fd").jacobian,
                 q.name);
    if (with.suleiman && torque)
      accumulate(table[{familyName(q.kind), kCmtmSuleiman}], r[0].jacobian, suleimanJacobian(model, s, q).jacobian,
                 q.name);
  }
}

// Step 2: every cost family's gradient by DGC against the Jacobian route, autodiff and FD.
void compareGradients(const Model& model, const State& s, int k, AgreementTable& table,
                      std::vector<std::string>& skipped) {
  for (const std::string& text : validationCosts(model)) {
    const Cost cost = parseCost(model, text);
    VectorXd g[4];
    try {
      for (int m = 0; m < 4; ++m) costGradient(model, s, cost, kGradientMethods[m], g[m]);
    } catch (const Error& e) {
      skipped.push_back(fmt::format("cost {} at state {}: {}", text, k, e.what()));
      continue;
    }
    for (int m = 0; m < 4; ++m) requireFinite(g[m], fmt::format("gradient of {} by {} at state {}", text, kGradientMethods[m], k));
    const Pair pairs[3] = {kDgcJacobian, kDgcAutodiff, kDgcFd};
    for (int p = 0; p < 3; ++p) accumulate(table[{costFamily(cost), pairs[p]}], g[0], g[1 + p], text);
  }
}

// Step 3: the table as text, CSV and JSON, checked against each pair's tolerance.
ValidationResult report(const Model& model, const ValidationOptions& opt, const AgreementTable& table,
                        const std::vector<std::string>& skipped) {
  const std::array<PairSpec, kPairs> pairs = pairTable(opt);
  bool passed = true;
  std::string text = fmt::format("validate {} (nv = {}, {} states from seed {})\n{}\n", model.name(), model.nv(),
                                 opt.states, opt.seed, buildInfoLine());
  text += fmt::format("{:<16} {:<14} {:>6} {:>11} {:>11}  {:<8} {}\n", "quantity", "methods", "count", "max abs",
                      "max rel", "check", "worst");
  nlohmann::json rows = nlohmann::json::array();
  std::string csv = "model,family,pair,count,max_abs,max_rel,worst_quantity,check\n";
  for (const auto& [key, g] : table) {
    const PairSpec& pair = pairs[static_cast<size_t>(key.second)];
    const bool ok = pair.tolerance < 0 || g.max_rel <= pair.tolerance;
    passed = passed && ok;
    const std::string check = pair.tolerance < 0 ? "-" : ok ? "ok" : "FAIL";
    text += fmt::format("{:<16} {:<14} {:>6} {:>11.3e} {:>11.3e}  {:<8} {}\n", key.first, pair.name, g.count,
                        g.max_abs, g.max_rel, check, g.worst);
    rows.push_back({{"family", key.first},
                    {"pair", pair.name},
                    {"count", g.count},
                    {"max_abs", g.max_abs},
                    {"max_rel", g.max_rel},
                    {"worst_quantity", g.worst},
                    {"check", check}});
    csv += fmt::format("{},{},{},{},{:.6e},{:.6e},{},{}\n", model.name(), key.first, pair.name, g.count, g.max_abs,
                       g.max_rel, g.worst, check);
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

ValidationResult runValidation(const Model& model, const ValidationOptions& opt) {
  const std::vector<Quantity> quantities = selectQuantities(model, opt.quantities);
  const Participants with = participants(model);
  AgreementTable table;
  std::vector<std::string> skipped;
  CmtmData data(model);
  for (int k = 0; k < opt.states; ++k) {
    progress("validate {}: state {}/{}, {} quantities", model.name(), k + 1, opt.states, quantities.size());
    const State s = randomState(model, opt.seed + static_cast<std::uint64_t>(k));
    compareJacobians(model, s, k, quantities, with, data, table, skipped);
    if (opt.gradients) compareGradients(model, s, k, table, skipped);
  }
  progressDone();
  return report(model, opt, table, skipped);
}

}  // namespace cmtm::cli
