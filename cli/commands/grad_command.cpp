// cmtm-bench grad: a scalar cost and its gradient w.r.t. q, dq, ddq at one state, by DGC or a reference route.
#include <memory>
#include <optional>

#include "output/build_info.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/io/json_model.hpp"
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

// The output of grad: the model and state, the cost, the method, the value and the gradient's three parts (the last,
// w.r.t. ddq or, for a cost of forward dynamics, tau, named `last`).
nlohmann::json gradientJson(const Model& model, const State& state, const std::string& cost, const std::string& method,
                            double value, const VectorXd& grad, const char* last) {
  const int nv = model.nv();
  nlohmann::json j = modelStateJson(model, state);
  j["cost"] = cost;
  j["method"] = method;
  j["value"] = value;
  j["grad_q"] = vectorJson(grad.head(nv));
  j["grad_dq"] = vectorJson(grad.segment(nv, nv));
  j[last] = vectorJson(grad.tail(nv));
  j["build"] = buildInfoJson();
  return j;
}

// A cost of forward dynamics (acceleration-fd terms): h(ddq = FD(q, dq, tau)) at the state's torques
// tau = RNEA(q, dq, ddq), whose accelerations are the state's; its gradient is w.r.t. (q, dq, tau), like eval's
// forward-dynamics quantities.
int runAccelerationGrad(const GradOptions& o, const Model& model, const State& state, const VectorXd& weights) {
  checkOutputsBeforeWork({{o.out}, {}});
  const methods::BenchMethod& method = methods::methodRegistry().get(o.method, methods::givesGradients, "--method");
  if (!method.acceleration_gradient)
    throw Error("--method " + method.name + ": no gradient of acceleration-fd costs (dgc, jacobian-route, fd and "
                "autodiff have one)");
  method.requireWithinSize(model);
  RneaData<double> rnea(model);
  const VectorXd tau = inverseDynamics(model, state, rnea);
  VectorXd grad;
  const double h = method.acceleration_gradient(model, state.q, state.dq, tau, weights, grad, o.fd_step);
  requireFiniteCostGradient(h, grad, o.cost);
  nlohmann::json j = gradientJson(model, state, o.cost, method.name, h, grad, "grad_tau");
  j["tau"] = vectorJson(tau);
  writeOutput(o.out, j);
  return kExitSuccess;
}

int runGrad(const GradOptions& o) {
  const Model model = loadSelectedModel(o.model);
  const State state = loadSelectedState(model, o.state);
  if (const std::optional<VectorXd> weights = parseAccelerationCost(model, o.cost)) {
    if (o.hessian)
      throw Error("--hessian: costs of forward dynamics (acceleration-fd) have no Hessian in this version; the costs of "
                  "inverse dynamics do");
    return runAccelerationGrad(o, model, state, *weights);
  }
  const Cost cost = parseCost(model, o.cost);
  checkOutputsBeforeWork({{o.out}, {}});
  const methods::BenchMethod& method = methods::methodRegistry().get(o.method, methods::givesGradients, "--method");
  method.requireWithinSize(model);
  VectorXd grad;
  if (o.hessian) {
    if (!method.hessian)
      throw Error("--hessian: --method " + method.name + " gives no Hessian; use one of: " +
                  methods::methodRegistry().names(methods::givesHessians));
    const int bound = method.max_hessian_nv;  // the registry's (method_registry.hpp)
    if (model.nv() > bound)
      throw Error("--hessian: --method " + method.name + " is limited to nv <= " + std::to_string(bound) +
                  "; model '" + model.name() + "' has nv = " + std::to_string(model.nv()));
  }
  const double h = method.gradient(model, state, cost, grad, o.fd_step);
  requireFiniteCostGradient(h, grad, cost.text);
  nlohmann::json j = gradientJson(model, state, cost.text, method.name, h, grad, "grad_ddq");
  if (o.hessian) {
    Eigen::MatrixXd H;
    method.hessian(model, state, cost, H, o.fd_step_given ? o.fd_step : 1e-4);
    requireFinite(H, "the Hessian of " + cost.text);
    j["hessian"] = matrixJson(H);
    j["hessian_layout"] = "3 nv x 3 nv, rows and columns [delta q | dq | ddq], q moved as q (+) delta (docs/theory.md §15)";
  }
  writeOutput(o.out, j);
  return kExitSuccess;
}

void registerGradCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<GradOptions>();
  CLI::App* cmd = app.add_subcommand(
      "grad", "Gradient of a scalar cost w.r.t. q, dq, ddq at one state; writes JSON.\nCost: comma-separated terms "
              "torque, torque:JOINT, joint-force:JOINT, position:FRAME:x,y,z, orientation:FRAME:r,p,y, "
              "velocity:FRAME:6 values, acceleration:FRAME:6 values, zmp:px,py[,h]; each optionally *W.\nOr a cost "
              "of forward dynamics on its own: acceleration-fd (1/2 |ddq|^2), acceleration-fd:JOINT, each optionally "
              "*W, at the state's torques tau = RNEA(q, dq, ddq): its gradient is w.r.t. q, dq, tau (grad_tau).");
  addModelOptions(*cmd, o->model, false, "--model-seed");
  addStateOptions(*cmd, o->state);
  cmd->add_option("-c,--cost", o->cost, "cost specification, e.g. \"torque*0.01,zmp:0,0.05\"")->required()->check(nonEmpty());
  cmd->add_option("--method", o->method,
                  "one of: " + methods::methodRegistry().names(methods::givesGradients) +
                      " (dgc: the decomposed gradient, O(N); cmtm-bench methods says what each computes)")
      ->capture_default_str();
  cmd->add_option("--fd-step", o->fd_step, "finite-difference step, in (0, 1] (with --hessian and --method fd: the "
                                            "step of the second differences, 1e-4 when not given)")
      ->capture_default_str()
      ->check(fdStep())
      ->each([o](const std::string&) { o->fd_step_given = true; });
  cmd->add_flag("--hessian", o->hessian,
                "also write the cost's Hessian w.r.t. (q, dq, ddq), 3 nv x 3 nv: dgc by forward mode over the reverse "
                "pass (O(N^2)), autodiff by forward over forward mode, fd by second differences of the value");
  cmd->add_option("-o,--out", o->out, "output file ('-' = standard output)")->capture_default_str()->check(nonEmpty());
  cmd->callback([o, &exit_code] { exit_code = runGrad(*o); });
}

}  // namespace cmtm::cli
