// cmtm-bench eval: one quantity and its Jacobians w.r.t. q, dq, ddq (tau for forward dynamics) at one state by one method, as JSON.
#include <fmt/core.h>

#include <memory>
#include <optional>
#include <sstream>
#include <vector>

#include "cmtm/batch/batch_derivatives.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/io/input_file.hpp"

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

// The states of a batch from a CSV file: one state per line, nq + 2 nv numbers (q, then dq, then ddq), comma-
// separated; blank lines, lines starting with '#' and a first line of which no field is a number (a header) are
// skipped.
// Every error names the file and line. Returns the states as the columns of Q, DQ, DDQ.
struct StateColumns {
  Eigen::MatrixXd Q, DQ, DDQ;
  std::vector<int> lines;  // the file line of each state
};
// A header names columns: no field of it is a number (a first line "nan,1,2" is a bad state, not a header).
bool isHeader(const std::string& line) {
  std::stringstream fields(line);
  std::string field;
  while (std::getline(fields, field, ','))
    if (parseDouble(field)) return false;
  return true;
}
StateColumns readStatesCsv(const Model& model, const std::string& path) {
  const std::string text = readInputFile(path, "--states");
  const int nq = model.nq(), nv = model.nv(), width = nq + 2 * nv;
  std::vector<VectorXd> rows;
  StateColumns out;
  std::stringstream lines(text);
  std::string line;
  bool header_seen = false;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (rows.empty() && !header_seen && isHeader(line)) {
      header_seen = true;
      continue;
    }
    VectorXd x(width);
    std::stringstream fields(line);
    std::string field;
    int count = 0;
    while (std::getline(fields, field, ',')) {
      const size_t a = field.find_first_not_of(" \t"), z = field.find_last_not_of(" \t");
      field = a == std::string::npos ? std::string() : field.substr(a, z - a + 1);
      const std::optional<double> v = parseDouble(field);
      if (!v)
        throw Error(fmt::format("{}:{}: field {}: '{}' is not a number", path, number, count + 1, field));
      if (count < width) x[count] = *v;
      ++count;
    }
    if (count != width)
      throw Error(fmt::format("{}:{}: expected nq + 2 nv = {} + 2 x {} = {} numbers (q, dq, ddq), got {}", path,
                              number, nq, nv, width, count));
    try {
      validateState(model, State{x.head(nq), x.segment(nq, nv), x.tail(nv)});
    } catch (const Error& e) {
      throw Error(fmt::format("{}:{}: {}", path, number, e.what()));
    }
    rows.push_back(x);
    out.lines.push_back(number);
  }
  if (rows.empty()) throw Error(path + ": no states (one per line: q, dq, ddq, comma-separated)");
  const int B = static_cast<int>(rows.size());
  out.Q.resize(nq, B), out.DQ.resize(nv, B), out.DDQ.resize(nv, B);
  for (int b = 0; b < B; ++b) {
    const VectorXd& x = rows[static_cast<size_t>(b)];
    out.Q.col(b) = x.head(nq), out.DQ.col(b) = x.segment(nq, nv), out.DDQ.col(b) = x.tail(nv);
  }
  return out;
}

// eval --states: the torque Jacobian or one joint's torque rows of every state of the file, by the batch calls
// (batch/batch_derivatives.hpp, CMTM only), into one JSON: per state its values and d_q, d_dq, d_ddq.
int runBatchEval(const EvalOptions& o, const Model& model) {
  const Quantity q = parseQuantity(model, o.quantity);
  if (q.kind != QuantityKind::Torque && q.kind != QuantityKind::TorqueRow)
    throw Error("--states: a batch evaluates torque and torque-row:JOINT (got '" + o.quantity + "')");
  if (o.method != "cmtm") throw Error("--states: a batch is evaluated by --method cmtm (got '" + o.method + "')");
  const StateColumns s = readStatesCsv(model, o.states);
  checkOutputsBeforeWork({{o.out}, {}});
  const int nv = model.nv(), B = static_cast<int>(s.Q.cols());
  const int rows = jacobianRows(model, q);
  constexpr double kMaxEntries = 1e8;  // as for one state: JSON text of about 25 bytes an entry
  if (static_cast<double>(B) * rows * 3.0 * nv > kMaxEntries)
    throw Error(fmt::format("--states: {} states of {} x {} Jacobian entries are more than the {:.0e} eval writes as "
                            "JSON", B, rows, 3 * nv, kMaxEntries));
  BatchDerivatives batch(model, o.threads);
  std::vector<double> jacobians(static_cast<size_t>(B) * rows * 3 * nv);
  Eigen::MatrixXd tau(nv, B);
  try {
    batch.inverseDynamics(s.Q, s.DQ, s.DDQ, tau);
    if (q.kind == QuantityKind::Torque)
      batch.torqueJacobians(s.Q, s.DQ, s.DDQ, jacobians.data());
    else
      batch.torqueRows(s.Q, s.DQ, s.DDQ, q.link, jacobians.data());
  } catch (const BatchStateError& e) {  // name the file's line too
    throw Error(fmt::format("{}:{}: {}", o.states, s.lines.at(static_cast<size_t>(e.state)), e.what()));
  }
  nlohmann::json values = nlohmann::json::array(), dq = nlohmann::json::array(), ddq_ = nlohmann::json::array(),
                 d3 = nlohmann::json::array();
  const Link& L = q.kind == QuantityKind::TorqueRow ? model.link(q.link) : model.link(0);
  for (int b = 0; b < B; ++b) {
    const Eigen::Map<const Eigen::MatrixXd> J(jacobians.data() + static_cast<size_t>(b) * rows * 3 * nv, rows, 3 * nv);
    values.push_back(vectorJson(q.kind == QuantityKind::Torque ? VectorXd(tau.col(b)) : VectorXd(tau.col(b).segment(L.v_index, rows))));
    dq.push_back(matrixJson(J.leftCols(nv)));
    ddq_.push_back(matrixJson(J.middleCols(nv, nv)));
    d3.push_back(matrixJson(J.rightCols(nv)));
  }
  nlohmann::json j{{"model", model.name()}, {"nq", model.nq()}, {"nv", nv}, {"joints", jointTableJson(model)},
                   {"quantity", q.name}, {"method", "cmtm"}, {"states", B}, {"threads", batch.threads()},
                   {"rows", rowLabels(model, q)}, {"values", values}, {"d_q", dq}, {"d_dq", ddq_}, {"d_ddq", d3},
                   {"build", buildInfoJson()}};
  writeOutput(o.out, j);
  return kExitSuccess;
}

int runEval(const EvalOptions& o) {
  const Model model = loadSelectedModel(o.model);
  if (!o.states.empty()) return runBatchEval(o, model);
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
  cmd->add_option("--states", o->states,
                  "a CSV of many states, one per line (nq + 2 nv numbers: q, dq, ddq; '#' lines and a header line "
                  "skipped): torque or torque-row:JOINT of every state in one batch on --threads, one JSON whose "
                  "values and d_q, d_dq, d_ddq hold one entry per state")
      ->check(nonEmpty())
      ->excludes("--state")
      ->excludes("--seed");
  cmd->add_option("--threads", o->threads, "workers of a --states batch (0: one per core; results are bitwise the "
                                           "same for any count)")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxThreads));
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
