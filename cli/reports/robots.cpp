// The real-robot table: robots of example-robot-data, our RNEA, CMTM full Jacobian and row, DGC next to Pinocchio's
// rnea, computeRNEADerivatives and route, each robot measured in one run, with the agreement of the results.
#include "output/csv.hpp"
#include "reports/robots.hpp"

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <map>
#include <fmt/core.h>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/io/model_source.hpp"
#include "output/build_info.hpp"
#include "output/output_file.hpp"
#include "output/progress.hpp"
#include "registration.hpp"
#include "reports/scaling.hpp"

namespace cmtm::cli {
namespace {

struct RobotEntry {
  const char* name;
  const char* path;  // relative to example-robot-data/robots
  bool floating;
};

const RobotEntry kRobots[] = {
    {"ur5", "ur_description/urdf/ur5_robot.urdf", false},
    {"panda", "panda_description/urdf/panda.urdf", false},
    {"kinova", "kinova_description/robots/kinova.urdf", false},
    {"solo12", "solo_description/robots/solo12.urdf", true},
    {"anymal_c", "anymal_c_simple_description/urdf/anymal.urdf", true},
    {"go2", "go2_description/urdf/go2.urdf", true},
    {"talos", "talos_data/robots/talos_full_v2.urdf", true},
    {"romeo", "romeo_description/urdf/romeo.urdf", true},
    {"g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", true},
    {"icub", "icub_description/robots/icub.urdf", true},
};

// One generated function's setup cost in robots.json, under its name (CasADi's and ours alike).
nlohmann::json functionCostJson(const peer::PeerSetupCost& f) {
  return {{"generate_s", f.generate_s}, {"compile_s", f.compile_s}, {"code_bytes", f.code_bytes}, {"refusal", f.refusal}};
}

// Why `method` was not measured, from the run's notes ("<method> skipped on <model>: <reason>").
// The condition number of M at the table's state (the largest over the smallest eigenvalue; 0 when M is singular or
// indefinite): what every double-precision forward-dynamics method's accuracy is limited by. M is the ddq block of
// the CMTM torque Jacobian.
double massMatrixCondition(const ScaleConfig& c) {
  ModelOptions options;
  options.floating_base = c.floating_base;
  const Model model = loadModel(c.model, options);
  const State state = randomState(model, c.state_seed);
  CmtmData data(model);
  computeCmtmDerivatives(model, state, data);
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  torqueJacobian(model, data, full);
  const Eigen::MatrixXd M = full.rightCols(model.nv());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  const double low = eigen.eigenvalues().minCoeff(), high = eigen.eigenvalues().maxCoeff();
  return low > 0 ? high / low : 0.0;
}

std::string skipReason(const ScaleResult& s, const std::string& method) {
  for (const std::string& n : s.notes)
    if (n.rfind(method + " skipped", 0) == 0) return n.substr(n.find(": ") + 2);
  return "not measured";
}

}  // namespace


// Runs the table; returns its markdown (also staged with CSV and JSON into `out`, in `files`).
RobotsTable robotsTable(const std::string& dir, const std::string& out, double min_time, int repetitions,
                        OutputBatch& files) {
  const methods::MethodRegistry& registry = methods::methodRegistry();
  if (!registry.hasPeer("pinocchio")) throw Error("robots: this build has no Pinocchio peer (scripts/setup.sh --peers, rebuild)");
  const int mj = registry.peerIndex("mujoco");
  if (dir.empty() || !std::filesystem::is_directory(dir))
    throw Error("robots: example-robot-data directory '" + dir + "' not found");
  std::string md = fmt::format(
      "| robot | nv | our RNEA [us] | Pinocchio rnea [us] | CMTM full torque Jacobian [us] | Pinocchio "
      "computeRNEADerivatives [us] | CMTM row, §4 composites [us] | CMTM row, adjoint [us] | DGC all-torque gradient "
      "[us] | Pinocchio route to it [us] | RNEA ours/pin | row/RNEA | DGC/RNEA | row/pin rnea | DGC/pin rnea | full "
      "ours/pin | pin route / DGC | max rel diff Jacobian | max rel diff gradient |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
  std::string csv =
      "robot,nv,rnea_ns,pinocchio_rnea_ns,cmtm_full_ns,pinocchio_full_ns,cmtm_row_ns,cmtm_row_adjoint_ns,dgc_ns,"
      "pinocchio_route_ns,jacobian_max_rel_diff,gradient_max_rel_diff\n";
  std::string mj_md = fmt::format(
      "| robot | nv | our RNEA [us] | MuJoCo mj_inverse [us] | CMTM full torque Jacobian [us] | mjd_inverseFD, "
      "forward [us] | centred [us] | forward FD / CMTM | max rel diff, forward 1e-6 | centred 1e-6 | forward 1.5e-8 | "
      "CMTM vs Pinocchio |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|---|");
  const bool ca = registry.hasPeer("casadi");
  std::string ca_md = fmt::format(
      "| robot | nv | our RNEA [us] | CasADi rnea [us] | CMTM full [us] | CasADi full [us] | CasADi/CMTM full | CMTM "
      "row, adjoint [us] | CasADi row [us] | CasADi/CMTM row | DGC [us] | CasADi gradient [us] | CasADi/DGC | CasADi VM "
      "gradient [us] | generate + compile [s] | max rel diff |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
  std::vector<std::string> ca_notes;
  // Our code generated per model (cmtm-gen-*) next to the generic code and to CasADi's generated code.
  std::string gen_md = fmt::format(
      "| robot | nv | generated RNEA [us] | CasADi rnea [us] | generated full [us] | CasADi full [us] | generated/CasADi "
      "full | generic full [us] | generated row [us] | CasADi row [us] | generated/CasADi row | generated gradient [us] | "
      "CasADi gradient [us] | generated/CasADi gradient | DGC [us] | generated/DGC | generate + compile [s] | CasADi "
      "generate + compile [s] | generated/CasADi generate + compile, same functions | max rel diff |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
  std::vector<std::string> gen_notes;
  std::string fd_md = fmt::format(
      "| robot | nv | our ABA [us] | Pinocchio aba [us] | ABA ours/pin | CMTM d ddq/d(q, dq, tau) [us] | Pinocchio "
      "computeABADerivatives [us] | full ours/pin | CMTM row, O(N) [us] | row/RNEA | gradient of 1/2 |ddq|^2 [us] | "
      "gradient/RNEA | gradient/pin rnea | max rel diff Pinocchio | max rel diff, ours | cond(M) |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
  std::string step_md = fmt::format(
      "| robot | nv | CMTM A, B [us] | mjd_transitionFD, forward [us] | centred [us] | forward / CMTM | centred / CMTM "
      "| max rel diff, forward 1e-6 | centred 1e-6 | our reference step, central differences | CMTM RK4 A, B [us] | "
      "RK4 / Euler | RK4 max rel diff, central differences |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|---|---|");
  std::string so_md = fmt::format(
      "| robot | nv | our RNEA [us] | HVP of lambda^T tau [us] | HVP/RNEA | contracted Hessian [us] | contracted / "
      "CMTM full Jacobian | Pinocchio ComputeRNEASecondOrderDerivatives [us] | Pinocchio / our contracted | max rel "
      "diff Pinocchio | max rel diff HVP |\n|{}\n",
      "---|---|---|---|---|---|---|---|---|---|---|");
  nlohmann::json rows = nlohmann::json::array();
  for (const RobotEntry& r : kRobots) {
    ScaleConfig c;
    c.figures = {3, 5, 6, 7, 8};
    c.model = dir + "/" + r.path;
    c.floating_base = r.floating;
    c.methods = {"cmtm-row", "cmtm-row-adjoint", "cmtm-full", "dgc", "pinocchio-rnea", "pinocchio-full", "pinocchio-route",
                 "aba", "cmtm-fd-row", "cmtm-fd-full", "cmtm-fd-grad", "pinocchio-aba", "pinocchio-fd-full",
                 "cmtm-step", "fd-step", "cmtm-step-rk4", "cmtm-hvp", "cmtm-torque-hessian", "pinocchio-second-order"};
    if (mj >= 0)
      c.methods.insert(c.methods.end(), {"mujoco-rnea", "mujoco-fd", "mujoco-fd-centred", "mujoco-fd-tuned",
                                         "mujoco-transition-fd", "mujoco-transition-fd-centred"});
    if (ca) c.methods.insert(c.methods.end(), {"casadi-rnea", "casadi-full", "casadi-row", "casadi-grad", "casadi-vm-grad"});
    c.methods.insert(c.methods.end(), {"cmtm-gen-rnea", "cmtm-gen-full", "cmtm-gen-row", "cmtm-gen-grad"});
    c.min_time = min_time;
    c.repetitions = repetitions;
    progress("robots: {}", r.name);
    const ScaleResult s = measureScaling(c);
    const auto t = [&](int fig, const char* m) {
      for (const ScaleRow& x : s.rows)
        if (x.figure == fig && x.method == m) return x;
      throw Error(std::string("robots: no result for ") + m + " on " + r.name);
    };
    const ScaleRow rnea = t(3, "rnea"), prnea = t(3, "pinocchio-rnea"), full = t(3, "cmtm-full"),
                   pfull = t(3, "pinocchio-full"), row = t(3, "cmtm-row"), adjoint = t(3, "cmtm-row-adjoint"),
                   dgc = t(5, "dgc"), proute = t(5, "pinocchio-route");
    // dgc's RNEA is figure 5's, measured in the same run as the rest.
    const ScaleRow rnea5 = t(5, "rnea");
    // The row and DGC also per Pinocchio's rnea: a unit that does not move when ours gets faster.
    md += fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.2f} | "
                      "{:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.1e} | {:.1e} |\n",
                      r.name, rnea.n, rnea.median_ns / 1e3, prnea.median_ns / 1e3, full.median_ns / 1e3,
                      pfull.median_ns / 1e3, row.median_ns / 1e3, adjoint.median_ns / 1e3, dgc.median_ns / 1e3,
                      proute.median_ns / 1e3, rnea.median_ns / prnea.median_ns, adjoint.median_ns / rnea.median_ns,
                      dgc.median_ns / rnea5.median_ns, adjoint.median_ns / prnea.median_ns,
                      dgc.median_ns / prnea.median_ns, full.median_ns / pfull.median_ns,
                      proute.median_ns / dgc.median_ns, pfull.max_rel_err, proute.max_rel_err);
    csv += fmt::format("{},{},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.3e},{:.3e}\n", csvField(r.name), rnea.n,
                       rnea.median_ns, prnea.median_ns, full.median_ns, pfull.median_ns, row.median_ns,
                       adjoint.median_ns, dgc.median_ns, proute.median_ns, pfull.max_rel_err, proute.max_rel_err);
    // Fig. 6: forward dynamics and its derivatives at tau = RNEA(state), next to Pinocchio's aba and
    // computeABADerivatives; absent where M is singular (the bench case says why).
    nlohmann::json forward = nullptr;
    {
      const auto find = [&](const char* m) -> const ScaleRow* { return findRow(s, 6, m, rnea.n); };
      const ScaleRow *aba = find("aba"), *paba = find("pinocchio-aba"), *ffull = find("cmtm-fd-full"),
                     *pffull = find("pinocchio-fd-full"), *frow = find("cmtm-fd-row"), *fgrad = find("cmtm-fd-grad"),
                     *rnea6 = find("rnea");
      if (aba && paba && ffull && pffull && frow && fgrad && rnea6) {
        const double err = std::max({aba->max_rel_err, ffull->max_rel_err, pffull->max_rel_err, fgrad->max_rel_err});
        const double condition = massMatrixCondition(c);
        fd_md += fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.2f} | {:.1f} | {:.1f} | {:.2f} | {:.1f} | {:.2f} | {:.1f} | "
                             "{:.2f} | {:.2f} | {:.1e} | {:.1e} | {:.1e} |\n",
                             r.name, rnea.n, aba->median_ns / 1e3, paba->median_ns / 1e3,
                             aba->median_ns / paba->median_ns, ffull->median_ns / 1e3, pffull->median_ns / 1e3,
                             ffull->median_ns / pffull->median_ns, frow->median_ns / 1e3,
                             frow->median_ns / rnea6->median_ns, fgrad->median_ns / 1e3,
                             fgrad->median_ns / rnea6->median_ns, fgrad->median_ns / prnea.median_ns,
                             pffull->max_rel_err, err, condition);
        forward = {{"aba_ns", aba->median_ns}, {"pinocchio_aba_ns", paba->median_ns},
                   {"cmtm_fd_full_ns", ffull->median_ns}, {"pinocchio_fd_full_ns", pffull->median_ns},
                   {"cmtm_fd_row_ns", frow->median_ns}, {"cmtm_fd_grad_ns", fgrad->median_ns},
                   {"rnea_fig6_ns", rnea6->median_ns}, {"pinocchio_max_rel_diff", pffull->max_rel_err},
                   {"max_rel_diff", err}, {"mass_matrix_condition", condition}};
      } else {
        const std::string why = skipReason(s, "aba");
        fd_md += fmt::format("| {} | {} | {} | | | | | | | | | | | | | |\n", r.name, rnea.n, why);
        forward = {{"refusal", why}};
      }
    }
    nlohmann::json mujoco = nullptr;
    if (mj >= 0) {
      const auto has = [&](const char* m) {
        for (const ScaleRow& x : s.rows)
          if (x.figure == 3 && x.method == m) return true;
        return false;
      };
      if (has("mujoco-fd")) {
        const ScaleRow mrnea = t(3, "mujoco-rnea"), fd = t(3, "mujoco-fd"), centred = t(3, "mujoco-fd-centred"),
                       tuned = t(3, "mujoco-fd-tuned");
        mj_md += fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1e} | {:.1e} | {:.1e} | "
                             "{:.1e} |\n",
                             r.name, rnea.n, rnea.median_ns / 1e3, mrnea.median_ns / 1e3, full.median_ns / 1e3,
                             fd.median_ns / 1e3, centred.median_ns / 1e3, fd.median_ns / full.median_ns,
                             fd.max_rel_err, centred.max_rel_err, tuned.max_rel_err, pfull.max_rel_err);
        mujoco = {{"mujoco_rnea_ns", mrnea.median_ns},      {"mujoco_fd_ns", fd.median_ns},
                  {"mujoco_fd_centred_ns", centred.median_ns}, {"mujoco_fd_tuned_ns", tuned.median_ns},
                  {"mujoco_rnea_max_rel_diff", mrnea.max_rel_err}, {"mujoco_fd_max_rel_diff", fd.max_rel_err},
                  {"mujoco_fd_centred_max_rel_diff", centred.max_rel_err},
                  {"mujoco_fd_tuned_max_rel_diff", tuned.max_rel_err}};
      } else {
        mj_md += fmt::format("| {} | {} | MuJoCo refused the model | | | | | | | | | |\n", r.name, rnea.n);
      }
    }
    // Fig. 7: one semi-implicit Euler step's A and B at the same (q, dq, tau), next to MuJoCo's mjd_transitionFD.
    nlohmann::json step = nullptr;
    {
      const auto find = [&](const char* m) -> const ScaleRow* { return findRow(s, 7, m, rnea.n); };
      const ScaleRow *ours = find("cmtm-step"), *mf = find("mujoco-transition-fd"),
                     *mc = find("mujoco-transition-fd-centred"), *fd = find("fd-step"), *rk4 = find("cmtm-step-rk4");
      const auto err = [](const ScaleRow* x) { return x ? fmt::format("{:.1e}", x->max_rel_err) : std::string("-"); };
      if (ours) {
        const auto us = [](const ScaleRow* x) { return x ? fmt::format("{:.1f}", x->median_ns / 1e3) : std::string("-"); };
        const auto ratio = [&](const ScaleRow* x) {
          return x ? fmt::format("{:.1f}", x->median_ns / ours->median_ns) : std::string("-");
        };
        step_md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r.name, rnea.n,
                               us(ours), us(mf), us(mc), ratio(mf), ratio(mc), err(mf), err(mc), err(fd), us(rk4),
                               ratio(rk4), err(rk4));
        const auto ns = [](const ScaleRow* x) { return x ? nlohmann::json(x->median_ns) : nlohmann::json(nullptr); };
        const auto rel = [](const ScaleRow* x) { return x ? nlohmann::json(x->max_rel_err) : nlohmann::json(nullptr); };
        step = {{"cmtm_step_ns", ours->median_ns}, {"mujoco_transition_fd_ns", ns(mf)},
                {"mujoco_transition_fd_centred_ns", ns(mc)}, {"mujoco_transition_fd_max_rel_diff", rel(mf)},
                {"mujoco_transition_fd_centred_max_rel_diff", rel(mc)}, {"fd_step_max_rel_diff", rel(fd)},
                {"cmtm_step_rk4_ns", ns(rk4)}, {"cmtm_step_rk4_fd_max_rel_diff", rel(rk4)}};
      } else {
        const std::string why = skipReason(s, "cmtm-step");
        step_md += fmt::format("| {} | {} | {} | | | | | | | | | | |\n", r.name, rnea.n, why);
        step = {{"refusal", why}};
      }
    }
    // Fig. 8: second order at the same state, next to Pinocchio's ComputeRNEASecondOrderDerivatives.
    nlohmann::json second_order = nullptr;
    {
      const auto find = [&](const char* m) -> const ScaleRow* { return findRow(s, 8, m, rnea.n); };
      const ScaleRow *rnea8 = find("rnea"), *hvp = find("cmtm-hvp"), *contracted = find("cmtm-torque-hessian"),
                     *pso = find("pinocchio-second-order");
      const auto us = [](const ScaleRow* x) { return x ? fmt::format("{:.1f}", x->median_ns / 1e3) : std::string("-"); };
      const auto ratio = [](const ScaleRow* a, const ScaleRow* b) {
        return a && b ? fmt::format("{:.2f}", a->median_ns / b->median_ns) : std::string("-");
      };
      const auto err = [](const ScaleRow* x) { return x ? fmt::format("{:.1e}", x->max_rel_err) : std::string("-"); };
      so_md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r.name, rnea.n, us(rnea8),
                           us(hvp), ratio(hvp, rnea8), us(contracted), ratio(contracted, &full), us(pso),
                           ratio(pso, contracted), err(pso), err(hvp));
      const auto ns = [](const ScaleRow* x) { return x ? nlohmann::json(x->median_ns) : nlohmann::json(nullptr); };
      const auto rel = [](const ScaleRow* x) { return x ? nlohmann::json(x->max_rel_err) : nlohmann::json(nullptr); };
      second_order = {{"rnea_ns", ns(rnea8)}, {"hessian_vector_ns", ns(hvp)}, {"contracted_hessian_ns", ns(contracted)},
                      {"pinocchio_second_order_ns", ns(pso)}, {"pinocchio_max_rel_diff", rel(pso)},
                      {"hessian_vector_max_rel_diff", rel(hvp)}};
      if (!pso) second_order["pinocchio_refusal"] = skipReason(s, "pinocchio-second-order");
    }
    nlohmann::json casadi = nullptr;
    if (ca) {
      const auto find = [&](int fig, const char* m) -> const ScaleRow* { return findRow(s, fig, m, rnea.n); };
      const auto us = [](const ScaleRow* x) { return x ? fmt::format("{:.2f}", x->median_ns / 1e3) : std::string("-"); };
      const auto ratio = [](const ScaleRow* a, const ScaleRow& b) {
        return a ? fmt::format("{:.2f}", a->median_ns / b.median_ns) : std::string("-");
      };
      const ScaleRow *crnea = find(3, "casadi-rnea"), *cfull = find(3, "casadi-full"), *crow = find(3, "casadi-row"),
                     *cgrad = find(5, "casadi-grad"), *cvm = find(5, "casadi-vm-grad");
      double setup_s = 0;
      nlohmann::json functions = nlohmann::json::object();
      for (const PeerSetup& p : s.peer_setups)
        for (const peer::PeerSetupCost& f : p.costs) {
          if (p.peer != "casadi") continue;
          setup_s += f.generate_s + f.compile_s;
          functions[f.function] = functionCostJson(f);
          if (!f.refusal.empty()) ca_notes.push_back(fmt::format("{} {}: {}", r.name, f.function, f.refusal));
        }
      double err = 0;
      for (const ScaleRow* x : {cfull, crow, cgrad, cvm})
        if (x) err = std::max(err, x->max_rel_err);
      ca_md += fmt::format("| {} | {} | {:.2f} | {} | {:.2f} | {} | {} | {:.2f} | {} | {} | {:.2f} | {} | {} | {} | {:.1f} | "
                           "{:.1e} |\n",
                           r.name, rnea.n, rnea.median_ns / 1e3, us(crnea), full.median_ns / 1e3, us(cfull),
                           ratio(cfull, full), adjoint.median_ns / 1e3, us(crow), ratio(crow, adjoint), dgc.median_ns / 1e3,
                           us(cgrad), ratio(cgrad, dgc), us(cvm), setup_s, err);
      const auto ns = [](const ScaleRow* x) { return x ? nlohmann::json(x->median_ns) : nlohmann::json(nullptr); };
      casadi = {{"casadi_rnea_ns", ns(crnea)}, {"casadi_full_ns", ns(cfull)}, {"casadi_row_ns", ns(crow)},
                {"casadi_gradient_ns", ns(cgrad)}, {"casadi_vm_gradient_ns", ns(cvm)}, {"max_rel_diff", err},
                {"generate_compile_s", setup_s}, {"functions", functions}};
    }
    nlohmann::json generated = nullptr;
    {
      const auto find = [&](int fig, const char* m) -> const ScaleRow* { return findRow(s, fig, m, rnea.n); };
      const auto us = [](const ScaleRow* x) { return x ? fmt::format("{:.2f}", x->median_ns / 1e3) : std::string("-"); };
      const auto ratio = [](const ScaleRow* a, const ScaleRow* b) {
        return a && b ? fmt::format("{:.2f}", a->median_ns / b->median_ns) : std::string("-");
      };
      const ScaleRow *grnea = find(3, "cmtm-gen-rnea"), *gfull = find(3, "cmtm-gen-full"), *grow = find(3, "cmtm-gen-row"),
                     *ggrad = find(5, "cmtm-gen-grad"), *crnea = find(3, "casadi-rnea"), *cfull = find(3, "casadi-full"),
                     *crow = find(3, "casadi-row"), *cgrad = find(5, "casadi-grad");
      double gen_s = 0, ca_s = 0;
      nlohmann::json functions = nlohmann::json::object();
      std::map<std::string, double> gen_compiled, ca_compiled;  // function -> generate + compile, compiled ones only
      for (const PeerSetup& p : s.peer_setups)
        for (const peer::PeerSetupCost& f : p.costs) {
          const bool ours = p.peer == "cmtm-gen";
          (ours ? gen_s : ca_s) += f.generate_s + f.compile_s;
          if (f.refusal.empty()) (ours ? gen_compiled : ca_compiled)[f.function] = f.generate_s + f.compile_s;
          if (!ours) continue;
          functions[f.function] = functionCostJson(f);
          if (!f.refusal.empty()) gen_notes.push_back(fmt::format("{} {}: {}", r.name, f.function, f.refusal));
        }
      // Like for like: the functions both generators compiled (ours has torque-vjp besides, and either may have
      // refused the full Jacobian).
      double gen_common = 0, ca_common = 0;
      for (const auto& [f, seconds] : gen_compiled)
        if (ca_compiled.count(f)) gen_common += seconds, ca_common += ca_compiled[f];
      const std::string same_functions = ca_common > 0 ? fmt::format("{:.2f}", gen_common / ca_common) : std::string("-");
      double err = 0;
      for (const ScaleRow* x : {gfull, grow, ggrad})
        if (x) err = std::max(err, x->max_rel_err);
      if (!grnea)
        for (const std::string& n : s.notes)
          if (n.find("cmtm-gen") != std::string::npos) gen_notes.push_back(std::string(r.name) + ": " + n);
      gen_md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.2f} | {} | {} | {} | {} | {} | {} | {:.2f} | {} | {:.1f} "
                            "| {} | {} | {:.1e} |\n",
                            r.name, rnea.n, us(grnea), us(crnea), us(gfull), us(cfull), ratio(gfull, cfull),
                            full.median_ns / 1e3, us(grow), us(crow), ratio(grow, crow), us(ggrad), us(cgrad),
                            ratio(ggrad, cgrad), dgc.median_ns / 1e3, ratio(ggrad, &dgc), gen_s,
                            ca ? fmt::format("{:.1f}", ca_s) : std::string("-"), same_functions, err);
      const auto ns = [](const ScaleRow* x) { return x ? nlohmann::json(x->median_ns) : nlohmann::json(nullptr); };
      generated = {{"rnea_ns", ns(grnea)}, {"full_ns", ns(gfull)}, {"row_ns", ns(grow)}, {"gradient_ns", ns(ggrad)},
                   {"generate_compile_s", gen_s}, {"functions", functions},
                   {"generate_compile_ratio_same_functions", ca_common > 0 ? nlohmann::json(gen_common / ca_common)
                                                                          : nlohmann::json(nullptr)},
                   {"max_rel_diff", err}};
    }
    rows.push_back({{"robot", r.name}, {"nv", rnea.n}, {"rnea_ns", rnea.median_ns},
                    {"pinocchio_rnea_ns", prnea.median_ns}, {"cmtm_full_ns", full.median_ns},
                    {"pinocchio_full_ns", pfull.median_ns}, {"cmtm_row_ns", row.median_ns},
                    {"cmtm_row_adjoint_ns", adjoint.median_ns}, {"dgc_ns", dgc.median_ns},
                    {"rnea_fig5_ns", rnea5.median_ns}, {"pinocchio_route_ns", proute.median_ns},
                    {"jacobian_max_rel_diff", pfull.max_rel_err}, {"gradient_max_rel_diff", proute.max_rel_err}});
    rows.back()["forward_dynamics"] = forward;
    rows.back()["step"] = step;
    rows.back()["second_order"] = second_order;
    if (!mujoco.is_null()) rows.back()["mujoco"] = mujoco;
    if (!casadi.is_null()) rows.back()["casadi"] = casadi;
    rows.back()["generated"] = generated;
  }
  progressDone();
  const std::string doc = fmt::format(
      "# Real robots: cmtm next to Pinocchio\n\n{}  \n`{}`\n\nCPU-time medians of {} repetitions (>= {} s each), "
      "each robot measured in one run. Free-floating robots use Pinocchio's free-flyer convention (tangent base). "
      "The CMTM row is the torque row of the first 1-DOF joint (the paper's composite-based §4 route and the "
      "reverse-mode adjoint); the gradient is that of 1/2 |tau|^2. Ratios are of times measured in the same run. Max rel diff: "
      "Pinocchio vs CMTM (Jacobian row) and vs DGC (gradient).\n\n{}",
      buildInfoLine(), commandLine(), repetitions, min_time, md) +
      (mj >= 0 ? fmt::format(
                          "\n## MuJoCo {} next to CMTM\n\nMuJoCo's derivatives of inverse dynamics are finite differences "
                          "(mjd_inverseFD: one mj_inverse per perturbed coordinate, forward differences; centred is the "
                          "mean of its steps +eps and -eps, twice the cost). Max rel diff: against CMTM's analytic torque "
                          "Jacobian (which agrees with Pinocchio to the last column) over every coordinate: a floating "
                          "robot's 6 base rows and columns mapped from MuJoCo's free-joint tangent (world-frame linear "
                          "velocity and force) by the chain rule. Steps: 1e-6 (MuJoCo's tests) and "
                          "1.5e-8 (sqrt of machine epsilon). Same compiler flags for our code; MuJoCo is the PyPI wheel's "
                          "prebuilt library.\n\n{}",
                          registry.peers()[static_cast<size_t>(mj)].version, mj_md)
                    : std::string());
  const std::string fd_doc = fmt::format(
      "\n## Forward dynamics and its derivatives (docs/theory.md §13)\n\nAt the state's own torques tau = RNEA(q, dq, "
      "ddq), so that forward dynamics returns the state's ddq. Ours: the articulated-body algorithm; the full "
      "Jacobian [d ddq/dq | d ddq/d(dq) | M^-1] from the CMTM torque Jacobian, M's tree-sparse factorization and 3 nv "
      "solves; the row of the first 1-DOF joint and the gradient of 1/2 |ddq|^2 by one solve with the articulated "
      "factors and one DGC pass (O(N)). Pinocchio: aba and computeABADerivatives. RNEA: ours, in the same run. Max rel "
      "diff Pinocchio: its first-joint row against ours; ours: ABA against the state's ddq, the full Jacobian against "
      "the O(N) row, the gradient against the full Jacobian's transpose times ddq. A robot with massless moving links "
      "has a singular M: no forward dynamics (Pinocchio returns NaN there). cond(M): M's condition number at the "
      "table's state, which bounds what any double-precision method can agree to.\n\n{}",
      fd_md);
  const std::string step_doc = fmt::format(
      "\n## One simulation step (docs/theory.md §14)\n\nThe semi-implicit Euler step of MuJoCo's default integrator "
      "(h = 2 ms) from the same (q, dq) under tau = RNEA(q, dq, ddq), and its Jacobians A = d(q', dq')/d(q, dq) and "
      "B = d(q', dq')/dtau. Ours: the forward-dynamics Jacobian through the step's per-joint maps. MuJoCo: "
      "mjd_transitionFD on the same model (one motor per coordinate, integrator Euler), forward or centred "
      "differences of step 1e-6, its rows and columns mapped into ours (a free joint's world-frame position, linear "
      "velocity and force by the chain rule); each timed call includes setting MuJoCo's state and controls (O(N)). "
      "Max rel diff: against ours; the last column is central differences of our reference step (reference forward "
      "dynamics; up to nv = 48). RK4: the same step by MuJoCo's RK4 (four forward dynamics; mjd_transitionFD refuses "
      "RK4), its A and B forward through the stages, checked against central differences of our RK4 step. A robot "
      "with massless moving links has a singular M: no step.\n\n{}",
      step_md);
  const std::string second_order_doc = fmt::format(
      "\n## Second order (docs/theory.md §15)\n\nAt the same state, lambda uniform in [-1, 1] (fixed seed). Ours: one "
      "Hessian-vector product of lambda^T tau (forward mode over the reverse pass, O(N); its check: the contracted "
      "Hessian times the direction), and the contracted Hessian of lambda^T tau, 3 nv x 3 nv (2 nv products, or 3 d "
      "by depth classes on a branched tree). Pinocchio: ComputeRNEASecondOrderDerivatives, its four nv x nv x nv "
      "tensors (more than the contracted Hessian: a time for what a Pinocchio user calls, not like for like); its max "
      "rel diff is its tensors contracted with lambda, moved from its local frame to our fixed chart, against our "
      "contracted Hessian. Ratios: to our RNEA and our full first-order Jacobian of the same run.\n\n{}",
      so_md);
  std::string ca_doc;
  if (ca) {
    ca_doc = fmt::format(
        "\n## CasADi {} next to CMTM: reverse-mode AD with generated code\n\nPinocchio's RNEA on casadi::SX "
        "differentiated by CasADi (the full Jacobian by SX::jacobian, the row and the gradient of 1/2 |tau|^2 by reverse "
        "mode), the generated C compiled per model with the same compiler and optimization flags as our code (C, not "
        "C++), called through its C ABI; the VM column evaluates the same gradient on CasADi's SX virtual machine. "
        "Generate + compile: CasADi's code generation and the compiler, all five functions, paid once per model (cached "
        "by model content; the times are those of the run that built the cache). A function whose compilation exceeded "
        "the budget has no time (-); the notes say which. Max rel diff: against CMTM and DGC.\n\n{}",
        registry.peers()[static_cast<size_t>(registry.peerIndex("casadi"))].version, ca_md);
    for (const std::string& n : ca_notes) ca_doc += "\nnote: " + n + "  ";
    ca_doc += "\n";
  }
  std::string gen_doc = fmt::format(
      "\n## CMTM generated for the model, next to CasADi's generated code\n\nOur light pass and its adjoint for "
      "torque seeds run once on symbolic coordinates with the model's constants folded and written as straight-line C "
      "(`cmtm-bench codegen`, docs/theory.md §12), compiled with the same compiler and flags as CasADi's code and "
      "called through its C ABI. Full: nv adjoint passes sharing one light pass; row: the figure joint's adjoint; "
      "gradient: 1/2 |tau|^2. Generate + compile: all six functions, paid once per model (cached by model content; "
      "the times are those of the run that built the cache); the ratio next to it sums only the functions both "
      "generators compiled (rnea, row, the two gradients and, where neither refused it, the full Jacobian). Functions "
      "of more than 2000 operations are written in parts that the compiler may not inline (docs/theory.md §12). Max "
      "rel diff: against the generic CMTM and DGC.\n\n{}",
      gen_md);
  for (const std::string& n : gen_notes) gen_doc += "\nnote: " + n + "  ";
  gen_doc += "\n";
  files.add(out + "/robots.md", doc + fd_doc + step_doc + second_order_doc + ca_doc + gen_doc);
  files.add(out + "/robots.csv", csv);
  files.add(out + "/robots.json", nlohmann::json{{"robots", rows}, {"build", buildInfoJson()}});
  return RobotsTable{md, ca_doc, gen_doc, fd_doc, step_doc, second_order_doc, rows};
}

}  // namespace cmtm::cli
