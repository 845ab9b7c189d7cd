// cmtm-bench eval: one quantity and its Jacobians w.r.t. q, dq, ddq (tau for forward dynamics) at one state by one method, as JSON.
#include <fmt/core.h>

#include <memory>

#include "output/build_info.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/io/json_model.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "cmtm/core/finite.hpp"
#include "output/json_matrix.hpp"
#include "output/model_state_json.hpp"
#include "options/model_options.hpp"
#include "output/output_file.hpp"
#include "options/state_options.hpp"
#include "options/validators.hpp"
#include "registration.hpp"

namespace cmtm::cli {

int runEval(const EvalOptions& o) {
  const Model model = loadSelectedModel(o.model);
  const State state = loadSelectedState(model, o.state);
  const Quantity q = parseQuantity(model, o.quantity);
  checkOutputsBeforeWork({{o.out}, {}});
  // A Jacobian written as JSON text costs about 25 bytes an entry: beyond 1e8 entries it is no longer an answer
  // anyone can read (serial:100000's torque Jacobian would be 3e10 entries, 240 GB in memory).
  constexpr double kMaxEntries = 1e8;
  const double entries = static_cast<double>(jacobianRows(model, q)) * 3.0 * model.nv();
  if (entries > kMaxEntries)
    throw Error(fmt::format("quantity '{}': its Jacobian has {:.3g} entries, more than the {:.0e} eval writes as JSON "
                            "(a single row, torque-row:JOINT, or grad with a cost needs O(N))",
                            q.name, entries, kMaxEntries));
  const methods::BenchMethod& method = methods::methodRegistry().get(o.method, methods::givesJacobians, "--method");
  method.requireWithinSize(model);
  if (!method.handles(q.kind)) {
    std::string able;
    for (const methods::BenchMethod& m : methods::methodRegistry().methods())
      if (m.jacobian && m.handles(q.kind)) able += (able.empty() ? "" : ", ") + m.name;
    throw Error(fmt::format("--method {}: does not compute {} quantities (methods that do: {})", method.name,
                            familyName(q.kind), able));
  }
  const JacobianResult r = method.jacobian(model, state, q, o.fd_step);
  requireFinite(r.value, q.name + " value");
  requireFinite(r.jacobian, q.name + " Jacobian");
  const int nv = model.nv();
  nlohmann::json j = modelStateJson(model, state);
  j["quantity"] = q.name;
  j["method"] = method.name;
  j["rows"] = rowLabels(model, q);
  j["value"] = vectorJson(r.value);
  j["d_q"] = matrixJson(r.jacobian.leftCols(nv));
  j["d_dq"] = matrixJson(r.jacobian.middleCols(nv, nv));
  // Forward dynamics is a function of (q, dq, tau), at the torques of the state (whose ddq it returns).
  const bool forward = isForwardDynamicsQuantity(q.kind);
  if (forward) {
    RneaData<double> rnea(model);
    j["tau"] = vectorJson(inverseDynamics(model, state, rnea));
  }
  j[forward ? "d_tau" : "d_ddq"] = matrixJson(r.jacobian.rightCols(nv));
  j["build"] = buildInfoJson();
  writeOutput(o.out, j);
  return kExitSuccess;
}

void registerEvalCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate one quantity and its Jacobians w.r.t. q, dq, ddq at one state; writes JSON.\n"
              "Quantities: torque, torque-row:JOINT, joint-force:JOINT, inertial-force:LINK, link:FRAME, "
              "link-world:FRAME, wrench, zmp[:h]; forward-dynamics, forward-dynamics-row:JOINT (ddq = FD(q, dq, tau) at "
              "the state's torques tau = RNEA(q, dq, ddq): d_q, d_dq, d_tau). d_q is w.r.t. the tangent variation for "
              "tangent joints.");
  addModelOptions(*cmd, o->model, false, "--model-seed");
  addStateOptions(*cmd, o->state);
  cmd->add_option("-q,--quantity", o->quantity, "quantity to differentiate")->required()->check(nonEmpty());
  cmd->add_option("--method", o->method,
                  "one of: " + methods::methodRegistry().names(methods::givesJacobians) +
                      " (cmtm-bench methods says what each computes)")
      ->capture_default_str();
  cmd->add_option("--fd-step", o->fd_step, "finite-difference step, in (0, 1]")->capture_default_str()->check(fdStep());
  cmd->add_option("-o,--out", o->out, "output file ('-' = standard output)")->capture_default_str()->check(nonEmpty());
  cmd->callback([o, &exit_code] { exit_code = runEval(*o); });
}

}  // namespace cmtm::cli
