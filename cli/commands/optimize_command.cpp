// cmtm-bench optimize: trajectory optimization of a scenario (paper §6.3) by L-BFGS with DGC gradients (or the
// Jacobian route), with per-iteration progress, a constraint summary and CSV/JSON outputs for the plots.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include <fmt/core.h>
#include <fmt/format.h>

#include "output/build_info.hpp"
#include "cmtm/core/thread_pool.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/motion/motion_optimizer.hpp"
#include "commands/commands.hpp"
#include "commands/motion_common.hpp"
#include "output/exit_codes.hpp"
#include "output/json_matrix.hpp"
#include "output/output_file.hpp"
#include "reports/slope_fit.hpp"
#include "commands/generated_route.hpp"
#include "options/validators.hpp"

namespace cmtm::cli {
namespace {


struct Run {
  GradientRoute route;
  MotionOptimizerResult result;
};

Run runOnce(const Scenario& scenario, GradientRoute route, const VectorXd& x0, const OptimizeOptions& o,
            const std::shared_ptr<const SpecializedPass>& generated) {
  MotionProblem problem(scenario, o.threads);
  if (route == GradientRoute::Generated) problem.useSpecializedPass(generated);
  MotionOptimizerOptions mo;
  mo.route = route;
  mo.max_iterations = o.max_iterations;
  if (!o.quiet) {
    fmt::print("[{}] {:>5} {:>5} {:>13} {:>11} {:>9}\n", toString(route), "round", "iter", "cost", "|gradient|", "time [s]");
    mo.on_iteration = [route](const IterationLog& l) {
      fmt::print("[{}] {:>5} {:>5} {:>13.6e} {:>11.3e} {:>9.3f}\n", toString(route), l.round + 1, l.iteration, l.cost,
                 l.gradient_norm, l.time);
      std::fflush(stdout);
    };
    mo.on_round = [route](int round, const ConstraintReport& c) {
      fmt::print("[{}] round {} done: max torque violation {:.3g} N m, min clearance {:.4f} m, max via error {:.4f} m{}\n",
                 toString(route), round + 1, c.torque_violation.maxCoeff(), c.min_clearance,
                 *std::max_element(c.via_error.begin(), c.via_error.end()),
                 c.feasible() ? " -> feasible" : " -> raising the weights of the violated constraints");
    };
  }
  return Run{route, optimizeMotion(problem, x0, mo)};
}

// The side-by-side timing's repetitions; the clearance distances, the same for both routes, are its shared part.
constexpr int kRouteTimingReps = 21;

// Per moving joint: its (smallest) limit, the largest |tau| component and the largest violation.
struct JointTorque {
  std::string joint;
  double limit, max_abs, violation;
};
std::vector<JointTorque> jointTorques(const Scenario& s, const ConstraintReport& c) {
  std::vector<JointTorque> out;
  for (const Link& L : s.model.links())
    if (L.nv)
      out.push_back({L.joint_name, s.torque_limit.segment(L.v_index, L.nv).minCoeff(),
                     c.max_abs_torque.segment(L.v_index, L.nv).maxCoeff(),
                     c.torque_violation.segment(L.v_index, L.nv).maxCoeff()});
  return out;
}

nlohmann::json runJson(const Scenario& s, const Run& run) {
  const MotionOptimizerResult& r = run.result;
  const ConstraintReport& c = r.constraints;
  nlohmann::json joints = nlohmann::json::array();
  for (const JointTorque& t : jointTorques(s, c)) {
    // A joint without a limit has no "torque_limit" (it was a JSON null, which no output of ours holds).
    nlohmann::json joint{{"joint", t.joint}, {"max_abs_torque", t.max_abs}, {"max_violation", t.violation}};
    if (std::isfinite(t.limit)) joint["torque_limit"] = t.limit;
    joints.push_back(joint);
  }
  nlohmann::json via = nlohmann::json::array();
  for (size_t v = 0; v < c.via_error.size(); ++v) {
    const ViaPoint& p = s.waypoint(v);
    via.push_back({{"name", s.waypointName(v)},
                   {"time", p.time},
                   {"error", c.via_error[v]},
                   {"tolerance", p.tolerance}});
  }
  nlohmann::json rounds = nlohmann::json::array();
  for (const std::string& rep : r.ceres_reports) rounds.push_back(rep);
  return {{"gradient", toString(run.route)},
          {"feasible", c.feasible()},
          {"iterations", r.iterations},
          {"penalty_rounds", r.rounds},
          {"initial_cost", r.initial_cost},
          {"final_cost", r.final_cost},
          {"total_seconds", r.total_seconds},
          {"gradient_seconds", r.gradient_seconds},
          {"cost_only_seconds", r.cost_seconds},
          {"geometry_seconds", r.geometry_seconds},
          {"gradient_evaluations", r.gradient_evaluations},
          {"cost_only_evaluations", r.cost_evaluations},
          {"torque", joints},
          {"min_clearance", c.min_clearance},
          {"min_clearance_fine_grid", c.min_clearance_fine},
          {"via_points", via},
          {"final_weights",
           {{"torque_limit", r.final_weights.torque_limit}, {"clearance", r.final_weights.clearance}, {"via", r.final_weights.via}}},
          {"ceres", rounds}};
}

void printSummary(const Scenario& s, const Run& run) {
  const MotionOptimizerResult& r = run.result;
  const ConstraintReport& c = r.constraints;
  fmt::print("\n== {} ({} gradients): {} ==\n", s.name, toString(run.route), c.feasible() ? "FEASIBLE" : "NOT FEASIBLE");
  fmt::print("iterations {} in {} penalty round(s); cost {:.6g} -> {:.6g}\n", r.iterations, r.rounds, r.initial_cost,
             r.final_cost);
  fmt::print("time {:.2f} s total, {:.2f} s in {} gradient evaluations, {:.2f} s in {} cost-only evaluations "
             "({:.2f} s of them in clearance distances)\n",
             r.total_seconds, r.gradient_seconds, r.gradient_evaluations, r.cost_seconds, r.cost_evaluations,
             r.geometry_seconds);
  fmt::print("{:<10} {:>12} {:>14} {:>14}\n", "joint", "limit [N m]", "max |tau|", "violation");
  for (const JointTorque& t : jointTorques(s, c))
    fmt::print("{:<10} {:>12.4g} {:>14.4g} {:>14.3g}\n", t.joint, t.limit, t.max_abs, t.violation);
  fmt::print("min clearance {:.4f} m on the samples, {:.4f} m on a 4x finer grid (required >= {:.4f})\n",
             c.min_clearance, c.min_clearance_fine, s.clearance);
  for (size_t v = 0; v < c.via_error.size(); ++v) {
    const ViaPoint& p = s.waypoint(v);
    fmt::print("{:<8} t = {:.3f} s  error {:.4f} m (tolerance {:.4f})\n", s.waypointName(v), p.time, c.via_error[v],
               p.tolerance);
  }
}

void writeRunOutputs(const std::string& dir, const Scenario& s, const Run& run, const nlohmann::json& summary) {
  OutputBatch files;
  MotionProblem problem(s);
  const VectorXd& x = run.result.x;
  const std::vector<std::string> labels = coordinateLabels(s.model);
  files.add(dir + "/control_points.csv", controlPointsCsv(s.model, problem.controlPoints(x.data())));
  const SampledTrajectory tr = problem.sampled(x.data());
  std::ostringstream t, links;
  t << "t";
  for (const char* p : {"q", "dq", "ddq", "tau"})
    for (const auto& l : labels) t << "," << csvField(std::string(p) + ":" + l);
  t << ",ee_x,ee_y,ee_z,min_distance\n";
  links << "t,capsule,link,radius,ax,ay,az,bx,by,bz\n";
  for (size_t i = 0; i < tr.t.size(); ++i) {
    const int r = static_cast<int>(i);
    t << fmt::format("{:.6g}", tr.t[i]);
    for (const Eigen::MatrixXd* m : {&tr.q, &tr.dq, &tr.ddq, &tr.tau})
      for (int k = 0; k < m->cols(); ++k) t << fmt::format(",{:.10g}", (*m)(r, k));
    t << fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g}\n", tr.end_effector(r, 0), tr.end_effector(r, 1),
                     tr.end_effector(r, 2), tr.min_distance[r]);
    for (size_t k = 0; k < tr.capsules[i].size(); ++k) {
      const auto& [a, b] = tr.capsules[i][k];
      const LinkCapsule& cap = s.capsules[k];
      links << fmt::format("{:.6g},{},{},{:.6g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g}\n", tr.t[i], k,
                           csvField(s.model.link(cap.link).name), cap.radius, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
    }
  }
  files.add(dir + "/trajectory.csv", t.str());
  files.add(dir + "/links.csv", links.str());
  std::ostringstream it;
  it << "round,iteration,cost,gradient_norm,step_norm,time\n";
  for (const IterationLog& l : run.result.log)
    it << fmt::format("{},{},{:.10g},{:.6g},{:.6g},{:.6g}\n", l.round + 1, l.iteration, l.cost, l.gradient_norm,
                      l.step_norm, l.time);
  files.add(dir + "/iterations.csv", it.str());
  files.add(dir + "/summary.json", summary);
  files.commit();
}

}  // namespace

int runOptimize(const OptimizeOptions& o) {
  quietCeresLogging();
  const Scenario scenario = loadScenario(o.scenario);
  const GradientRoute route = parseRoute(o.gradient);
  if (o.max_iterations == 0 || o.max_iterations < -1) throw Error("--max-iterations: must be >= 1");
  if (!o.out.empty()) checkOutputsBeforeWork({{}, {o.out}});
  MotionProblem probe(scenario, o.threads);
  const VectorXd x0 = probe.initialGuess();
  const ConstraintReport initial = probe.constraints(x0.data());
  fmt::print("scenario {}: model {} (nv = {}), {} control points x {} coordinates = {} variables, {} samples, "
             "{} obstacles, {} thread(s)\n",
             scenario.name, scenario.model.name(), scenario.model.nv(), scenario.control_points, scenario.model.nv(),
             probe.numParameters(), probe.sampleTimes().size(),
             scenario.obstacles.size(), probe.threads());
  fmt::print("initial guess ({}): max torque / limit {:.2f}, min clearance {:.4f} m, max via error {:.4f} m\n",
             scenario.initial_guess_kind == Scenario::InitialGuess::Ik     ? "position IK at the via points, joint-space interpolation"
             : scenario.initial_guess_kind == Scenario::InitialGuess::Rest ? "rest at the start"
                                                                           : "keyframes",
             initial.max_abs_torque.cwiseQuotient(scenario.torque_limit).maxCoeff(), initial.min_clearance,
             *std::max_element(initial.via_error.begin(), initial.via_error.end()));
  // --codegen: the model's generated poses-torques / seed-vjp pair (docs/theory.md §12), compared with --gradient's
  // route; a function over the size cap or the compile budget falls back to that route, saying so.
  GeneratedRoute gen = setUpGeneratedRoute(o.codegen, scenario.model, SpecializedPass::Scope::PosesTorques, route);
  const GradientRoute first = gen.first, second = gen.second;
  const std::shared_ptr<const SpecializedPass> generated = gen.pass;
  nlohmann::json& codegen_json = gen.json;
  std::vector<Run> runs;
  runs.push_back(runOnce(scenario, first, x0, o, generated));
  if (o.compare) runs.push_back(runOnce(scenario, second, x0, o, generated));
  for (const Run& r : runs) printSummary(scenario, r);
  const ThreadTiming tt = timeThreads<MotionProblem>(scenario, o.threads, runs.front().result.x);
  fmt::print("threads: one gradient evaluation {:.1f} ms with 1, {:.1f} ms with {} ({:.2f}x), gradients {}\n",
             1e3 * tt.seconds_1, 1e3 * tt.seconds_n, tt.threads, tt.seconds_1 / tt.seconds_n,
             tt.bitwise ? "bitwise identical" : "DIFFER");
  nlohmann::json summary{{"scenario", scenario.name},
                         {"scenario_file", scenario.source},
                         {"description", scenario.description},
                         {"model", scenario.model.name()},
                         {"nv", scenario.model.nv()},
                         {"variables", probe.numParameters()},
                         {"samples", probe.sampleTimes().size()},
                         {"initial_guess",
                          {{"min_clearance", initial.min_clearance},
                           {"max_torque_over_limit", initial.max_abs_torque.cwiseQuotient(scenario.torque_limit).maxCoeff()},
                           {"via_errors", initial.via_error}}},
                         {"horizon", scenario.horizon},
                         {"geometry", nlohmann::json::parse(scenarioGeometryJson(scenario))},
                         {"run", runJson(scenario, runs.front())},
                         {"threads", {{"count", tt.threads}, {"ms_1", 1e3 * tt.seconds_1}, {"ms_n", 1e3 * tt.seconds_n},
                                      {"speedup", tt.seconds_1 / tt.seconds_n}, {"bitwise_identical", tt.bitwise}}},
                         {"build", buildInfoJson()}};
  if (first == GradientRoute::Generated) {
    const RouteTiming rt = timeGeneratedAgainstDgc<MotionProblem>(
        scenario, generated, runs.front().result.x, kRouteTimingReps,
        [](const MotionProblem& p) { return p.geometrySeconds(); });
    fmt::print("generated / dgc, one gradient evaluation on 1 thread (median of {} interleaved): {:.2f} ({:.2f} ms / "
               "{:.2f} ms); without the clearance distances: {:.2f} ({:.2f} ms / {:.2f} ms)\n",
               kRouteTimingReps, rt.generated_s / rt.dgc_s, 1e3 * rt.generated_s, 1e3 * rt.dgc_s,
               rt.generated_own_s / rt.dgc_own_s, 1e3 * rt.generated_own_s, 1e3 * rt.dgc_own_s);
    codegen_json["timing_1_thread"] = {{"dgc_ms", 1e3 * rt.dgc_s},
                                       {"generated_ms", 1e3 * rt.generated_s},
                                       {"dgc_dynamics_ms", 1e3 * rt.dgc_own_s},
                                       {"generated_dynamics_ms", 1e3 * rt.generated_own_s},
                                       {"ratio", rt.generated_s / rt.dgc_s},
                                       {"dynamics_ratio", rt.generated_own_s / rt.dgc_own_s}};
  }
  if (codegen_json.is_object()) summary["codegen"] = codegen_json;
  if (o.compare) {
    // The other route over the reference (DGC when it ran; with --codegen --gradient jacobian, the Jacobian route).
    const bool first_is_reference = runs[0].route == GradientRoute::Dgc;
    const Run& ref = runs[first_is_reference ? 0 : 1];
    const Run& other = runs[first_is_reference ? 1 : 0];
    const std::string a = toString(other.route), b = toString(ref.route);
    const double total = other.result.total_seconds / ref.result.total_seconds;
    const auto perGradient = [](const MotionOptimizerResult& r) { return r.gradient_seconds / r.gradient_evaluations; };
    // The route-dependent part of a gradient evaluation: everything but the shared clearance distances.
    const auto dynamicsPerGradient = [](const MotionOptimizerResult& r) {
      return (r.gradient_seconds + r.cost_seconds - r.geometry_seconds) / (r.gradient_evaluations + r.cost_evaluations);
    };
    const double grad = perGradient(other.result) / perGradient(ref.result);
    const double dyn = dynamicsPerGradient(other.result) / dynamicsPerGradient(ref.result);
    const double dx = (ref.result.x - other.result.x).cwiseAbs().maxCoeff();
    fmt::print("\n== compare ==\n");
    fmt::print("{:<10} {:>6} {:>11} {:>10} {:>14} {:>19} {:>20}\n", "gradient", "iter", "total [s]", "grad [s]",
               "geometry [s]", "per gradient [ms]", "of it dynamics [ms]");
    for (const Run* r : {&ref, &other})
      fmt::print("{:<10} {:>6} {:>11.2f} {:>10.2f} {:>14.2f} {:>19.3f} {:>20.3f}\n", toString(r->route),
                 r->result.iterations, r->result.total_seconds, r->result.gradient_seconds, r->result.geometry_seconds,
                 1e3 * perGradient(r->result), 1e3 * dynamicsPerGradient(r->result));
    fmt::print("{} / {}: total time {:.2f}, per gradient evaluation {:.2f}, dynamics part alone {:.2f}\n", a, b, total,
               grad, dyn);
    fmt::print("max |x_{} - x_{}| = {:.2e} (the gradients agree to round-off, but {} L-BFGS iterations "
               "amplify it)\n", b, a, dx, ref.result.iterations);
    summary["compare"] = {{b, runJson(scenario, ref)},
                          {a, runJson(scenario, other)},
                          {"total_time_ratio_" + a + "_over_" + b, total},
                          {"per_gradient_ratio_" + a + "_over_" + b, grad},
                          {"dynamics_part_ratio_" + a + "_over_" + b, dyn},
                          {"max_abs_difference_of_solutions", dx}};
  }
  summary["command_line"] = commandLine();
  if (!o.out.empty()) {
    writeRunOutputs(o.out, scenario, runs.front(), summary);
    fmt::print("wrote {}/summary.json, trajectory.csv, links.csv, control_points.csv, iterations.csv\n", o.out);
  }
  bool ok = true;
  for (const Run& r : runs) ok = ok && r.result.constraints.feasible();
  return ok ? kExitSuccess : kExitCheckFailed;
}

void registerOptimizeCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<OptimizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "optimize",
      "Trajectory optimization of a scenario (JSON, docs/scenario-format.md) by L-BFGS (Ceres) with penalty rounds; "
      "prints progress per iteration and a constraint summary. Exit code 0 if the result meets every constraint, "
      "1 if not, 2 on bad input.");
  cmd->add_option("-s,--scenario", o->scenario, "scenario file, e.g. fixtures/scenarios/spherical-arm.json")->required()->check(nonEmpty());
  cmd->add_option("--gradient", o->gradient, "dgc (decomposed gradient, O(N) per sample) or jacobian (CMTM Jacobians)")
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "L-BFGS iterations over all rounds (default: the scenario's)");
  cmd->add_option("-o,--out", o->out, "directory for control_points.csv, trajectory.csv, links.csv, iterations.csv, "
                                      "summary.json (default: none)");
  cmd->add_option("--threads", o->threads, "worker threads of the sample loop (0: one per core; results are bitwise "
                                           "the same for any count)")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxThreads));
  cmd->add_flag("--compare", o->compare, "run a second gradient route from the same start and report both times "
                                        "(jacobian against dgc; with --codegen, --gradient's route against the generated one)");
  cmd->add_flag("--codegen", o->codegen, "gradients by CMTM code generated and compiled for the model (cached; "
                                         "docs/theory.md §12), falling back to --gradient's route when a function is over "
                                         "the size cap or the compile budget");
  cmd->add_flag("-q,--quiet", o->quiet, "no per-iteration lines");
  cmd->callback([o, &exit_code] { exit_code = runOptimize(*o); });
}

}  // namespace cmtm::cli
