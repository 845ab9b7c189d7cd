// cmtm-bench identify: the excitation trajectory of paper §6.4 (humanoid inertial-parameter identification on one
// foot): L-BFGS on log kappa of the base-link regressor with DGC gradients (or the Jacobian route) under balance
// penalties, then the checks an identification engineer would make: the constraints on a 4x finer grid with the
// reference RNEA, a synthetic identification along the initial and the optimized motion, and the thread speed-up.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <fmt/core.h>

#include "cmtm/core/thread_pool.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/identification/least_squares.hpp"
#include "cmtm/motion/identification_optimizer.hpp"
#include "commands/commands.hpp"
#include "commands/motion_common.hpp"
#include "options/validators.hpp"
#include "output/build_info.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "commands/generated_route.hpp"

namespace cmtm::cli {
namespace {

// "torque margin 3.2 N m (l_ankle_joint), self-collision margin 0.012 m (l_shank/r_shank)" for the constraints the
// scenario has, else "".
std::string extraMargins(const IdentificationReport& c) {
  std::string out;
  if (std::isfinite(c.torque_margin)) out += fmt::format(", torque margin {:.2f} N m ({})", c.torque_margin, c.torque_worst_joint);
  if (std::isfinite(c.collision_margin))
    out += fmt::format(", self-collision margin {:.4f} m ({})", c.collision_margin, c.collision_worst_pair);
  return out;
}

struct Run {
  GradientRoute route;
  IdentificationResult result;
  std::vector<double> kappa;  // per logged iteration
};

Run runOnce(const IdentificationScenario& s, GradientRoute route, const VectorXd& x0, const IdentifyOptions& o,
            const std::shared_ptr<const SpecializedPass>& generated) {
  IdentificationProblem problem(s, o.threads);
  if (route == GradientRoute::Generated) problem.useSpecializedPass(generated);
  Run run{route, {}, {}};
  IdentificationOptimizerOptions opt;
  opt.route = route;
  opt.max_iterations = o.max_iterations;
  opt.on_iteration = [&](const IterationLog& l) {
    run.kappa.push_back(problem.lastKappa());
    if (!o.quiet && (l.iteration % 10 == 0))
      fmt::print("[{}] round {} iteration {:4d}  cost {:12.6g}  kappa {:10.4g}  |g| {:9.3g}  {:7.1f} s\n",
                 toString(route), l.round + 1, l.iteration, l.cost, problem.lastKappa(), l.gradient_norm, l.time);
  };
  opt.on_round = [&](int round, const IdentificationReport& c) {
    if (!o.quiet)
      fmt::print("[{}] after round {}: kappa {:.4g}, foot {:.2e} m / {:.2e} rad, ZMP margin {:.4f} m, friction margin "
                 "{:.1f} N, normal-force margin {:.1f} N, swing room {:.4f} m, limit excess {:.3g}/{:.3g}{}: {}\n",
                 toString(route), round + 1, c.kappa, c.foot_position_error, c.foot_rotation_error, c.zmp_margin,
                 c.friction_margin, c.normal_force_margin, c.swing_clearance, c.joint_limit_excess, c.velocity_excess,
                 extraMargins(c), c.feasible() ? "feasible" : "not yet");
  };
  run.result = optimizeIdentification(problem, x0, opt);
  return run;
}

nlohmann::json reportJson(const IdentificationReport& c) {
  nlohmann::json j{{"kappa", c.kappa},
          {"grid_points", c.grid},
          {"foot_position_error_m", c.foot_position_error},
          {"foot_rotation_error_rad", c.foot_rotation_error},
          {"zmp_margin_m", c.zmp_margin},
          {"friction_margin_N", c.friction_margin},
          {"normal_force_margin_N", c.normal_force_margin},
          {"swing_clearance_room_m", c.swing_clearance},
          {"joint_limit_excess", c.joint_limit_excess},
          {"velocity_limit_excess", c.velocity_excess},
          {"feasible", c.feasible()}};
  // Only the constraints the scenario has (an unconstrained margin is +inf, which JSON cannot hold).
  if (std::isfinite(c.torque_margin)) j["torque_margin_Nm"] = c.torque_margin, j["torque_worst_joint"] = c.torque_worst_joint;
  if (std::isfinite(c.collision_margin))
    j["self_collision_margin_m"] = c.collision_margin, j["self_collision_worst_pair"] = c.collision_worst_pair;
  return j;
}


nlohmann::json runJson(const Run& r) {
  const IdentificationResult& x = r.result;
  return {{"gradient", toString(r.route)},
          {"iterations", x.iterations},
          {"rounds", x.rounds},
          {"cost", {x.initial_cost, x.final_cost}},
          {"kappa", {x.initial.kappa, x.constraints.kappa}},
          {"total_seconds", x.total_seconds},
          {"gradient_seconds", x.gradient_seconds},
          {"gradient_evaluations", x.gradient_evaluations},
          {"cost_seconds", x.cost_seconds},
          {"cost_evaluations", x.cost_evaluations},
          {"ms_per_gradient", 1e3 * x.gradient_seconds / std::max(1, x.gradient_evaluations)},
          {"ceres", x.ceres_reports}};
}

// The checks of a result an identification engineer would make: the constraints on a 4x finer grid (reference
// RNEA), the synthetic identification along the initial and the optimized motion, and the thread speed-up of one
// gradient evaluation (the gradients must be bitwise equal).
struct Checks {
  IdentificationReport initial_fine, final_fine;
  SyntheticIdentification initial_id, final_id;  // noise seed 1
  NoiseStatistics initial_noise, final_noise;    // noise seeds 1 .. --noise-seeds
  ThreadTiming threads;
};

Checks checkResult(const IdentificationScenario& s, IdentificationProblem& probe, const VectorXd& x0,
                   const VectorXd& x, const IdentifyOptions& o) {
  Checks c;
  c.initial_fine = probe.constraints(x0.data(), 4);
  c.final_fine = probe.constraints(x.data(), 4);
  c.initial_id = syntheticIdentification(s.model, s.base, probe.sampleStates(x0.data()), 0.01, 1, s.whole_body);
  c.final_id = syntheticIdentification(s.model, s.base, probe.sampleStates(x.data()), 0.01, 1, s.whole_body);
  c.initial_noise = syntheticIdentificationOverSeeds(s.model, s.base, probe.sampleStates(x0.data()), 0.01, 1,
                                                     o.noise_seeds, s.whole_body);
  c.final_noise = syntheticIdentificationOverSeeds(s.model, s.base, probe.sampleStates(x.data()), 0.01, 1,
                                                   o.noise_seeds, s.whole_body);
  c.threads = timeThreads<IdentificationProblem>(s, o.threads, x);
  return c;
}

// The reference run of a --compare (DGC when it ran; with --codegen --gradient jacobian, the Jacobian route) and
// the other one.
std::pair<const Run*, const Run*> referenceAndOtherRuns(const std::vector<Run>& runs) {
  const bool first_is_reference = runs.front().route == GradientRoute::Dgc;
  return {&runs[first_is_reference ? 0 : 1], &runs[first_is_reference ? 1 : 0]};
}

double secondsPerGradient(const IdentificationResult& r) { return r.gradient_seconds / std::max(1, r.gradient_evaluations); }

void printSummary(const IdentificationScenario& s, const std::vector<Run>& runs, const Checks& c) {
  const Run& main_run = runs.front();
  const IdentificationReport& f = c.final_fine;
  fmt::print("\n== {} ({} gradients): {} ==\n", s.name, toString(main_run.route), f.feasible() ? "FEASIBLE" : "NOT FEASIBLE");
  fmt::print("kappa {:.4g} -> {:.4g} (paper, HRP-4: 124.2), {} iterations in {} round(s), {:.1f} s\n",
             main_run.result.initial.kappa, f.kappa, main_run.result.iterations, main_run.result.rounds,
             main_run.result.total_seconds);
  fmt::print("on a {}-point grid (reference RNEA): foot error {:.2e} m / {:.2e} rad, ZMP margin {:.4f} m, friction "
             "margin {:.1f} N, normal-force margin {:.1f} N, swing room {:.4f} m, limit excess {:.3g} / {:.3g}{}\n",
             f.grid, f.foot_position_error, f.foot_rotation_error, f.zmp_margin, f.friction_margin,
             f.normal_force_margin, f.swing_clearance, f.joint_limit_excess, f.velocity_excess, extraMargins(f));
  fmt::print("synthetic identification, 1% wrench noise, {} seeds: base-parameter error {:.3g} [{:.3g}, {:.3g}] "
             "(initial motion) -> {:.3g} [{:.3g}, {:.3g}] (optimized; median [range]), worst parameter {:.3g} -> {:.3g}\n",
             c.final_noise.seeds, c.initial_noise.error_median, c.initial_noise.error_min, c.initial_noise.error_max,
             c.final_noise.error_median, c.final_noise.error_min, c.final_noise.error_max, c.initial_noise.worst_median,
             c.final_noise.worst_median);
  const ThreadTiming& tt = c.threads;
  fmt::print("threads: one gradient evaluation {:.1f} ms with 1, {:.1f} ms with {} ({:.2f}x), gradients {}\n",
             1e3 * tt.seconds_1, 1e3 * tt.seconds_n, tt.threads, tt.seconds_1 / tt.seconds_n,
             tt.bitwise ? "bitwise identical" : "DIFFER");
  if (runs.size() > 1) {
    const auto [ref, other] = referenceAndOtherRuns(runs);
    const std::string a = toString(other->route), b = toString(ref->route);
    fmt::print("compare: total {:.1f} s ({}) vs {:.1f} s ({}) = {:.2f}x; per gradient {:.1f} ms vs {:.1f} ms = {:.2f}x{}\n",
               ref->result.total_seconds, b, other->result.total_seconds, a,
               other->result.total_seconds / ref->result.total_seconds, 1e3 * secondsPerGradient(ref->result),
               1e3 * secondsPerGradient(other->result), secondsPerGradient(other->result) / secondsPerGradient(ref->result),
               other->route == GradientRoute::Jacobian ? " (paper: 12826 s / 2857 s = 4.5x)" : "");
  }
}

nlohmann::json summaryJson(const IdentificationScenario& s, const IdentificationProblem& probe,
                           const std::vector<Run>& runs, const Checks& c) {
  // Seed 1's draw (as before) and the statistics over the noise seeds.
  const auto identification = [](const SyntheticIdentification& id, const NoiseStatistics& st) {
    return nlohmann::json{{"relative_error", id.relative_error},
                          {"worst_parameter", id.worst_parameter},
                          {"kappa", id.kappa},
                          {"over_seeds",
                           {{"seeds", st.seeds},
                            {"relative_error", {{"median", st.error_median}, {"min", st.error_min}, {"max", st.error_max}}},
                            {"worst_parameter", {{"median", st.worst_median}, {"min", st.worst_min}, {"max", st.worst_max}}}}}};
  };
  const ThreadTiming& tt = c.threads;
  nlohmann::json summary{{"scenario", s.name},
                         {"scenario_file", s.source},
                         {"description", s.description},
                         {"model", s.model.name()},
                         {"nv", s.model.nv()},
                         {"inertial_parameters", 10 * s.model.numLinks()},
                         {"base_parameters", s.base.rank()},
                         {"samples", s.numSamples()},
                         {"variables", probe.numParameters()},
                         {"regressor", s.whole_body ? "whole-body (external wrench and joint torques), log kappa"
                                                       : "base-link (external wrench), log kappa"},
                         {"run", runJson(runs.front())},
                         {"initial_check", reportJson(c.initial_fine)},
                         {"final_check", reportJson(c.final_fine)},
                         {"identification",
                          {{"noise", 0.01},
                           {"initial", identification(c.initial_id, c.initial_noise)},
                           {"optimized", identification(c.final_id, c.final_noise)}}},
                         {"threads", {{"count", tt.threads}, {"ms_1", 1e3 * tt.seconds_1}, {"ms_n", 1e3 * tt.seconds_n},
                                      {"speedup", tt.seconds_1 / tt.seconds_n}, {"bitwise_identical", tt.bitwise}}},
                         {"build", buildInfoJson()}};
  if (runs.size() > 1) {
    const auto [ref, other] = referenceAndOtherRuns(runs);
    const std::string a = toString(other->route), b = toString(ref->route);
    summary["compare"] = {{b, runJson(*ref)},
                          {a, runJson(*other)},
                          {"total_time_ratio_" + a + "_over_" + b, other->result.total_seconds / ref->result.total_seconds},
                          {"per_gradient_ratio_" + a + "_over_" + b,
                           secondsPerGradient(other->result) / secondsPerGradient(ref->result)}};
  }
  summary["geometry"] = {{"stance_centre", {s.stance_pose.p.x(), s.stance_pose.p.y(), s.stance_pose.p.z()}},
                         {"stance_x_axis", {s.stance_pose.R(0, 0), s.stance_pose.R(1, 0)}},
                         {"zmp_box", {{"front", s.zmp_front}, {"back", s.zmp_back}, {"lateral", s.zmp_lateral}}},
                         {"friction", s.friction},
                         {"min_normal_force", s.min_normal_force},
                         {"floor", s.floor_height}};
  return summary;
}

// trajectory.csv: t, q, dq, ddq, the contact wrench, the ZMP, both soles and the largest |tau_c| / tau_max per sample.
std::string trajectoryCsv(const Model& model, const IdentificationTrajectory& tr) {
  std::ostringstream t;
  t << "t";
  for (const char* p : {"q", "dq", "ddq"})
    for (const auto& l : coordinateLabels(model)) t << "," << csvField(std::string(p) + ":" + l);
  t << ",Fx,Fy,Fz,nx,ny,nz,zmp_x,zmp_y,stance_x,stance_y,stance_z,swing_x,swing_y,swing_z,torque_ratio_max\n";
  for (size_t i = 0; i < tr.t.size(); ++i) {
    const int r = static_cast<int>(i);
    t << fmt::format("{:.6g}", tr.t[i]);
    for (const Eigen::MatrixXd* m : {&tr.q, &tr.dq, &tr.ddq, &tr.wrench, &tr.zmp, &tr.stance, &tr.swing})
      for (int k = 0; k < m->cols(); ++k) t << fmt::format(",{:.10g}", (*m)(r, k));
    t << fmt::format(",{:.6g}\n", tr.torque_ratio.row(r).maxCoeff());
  }
  return t.str();
}

// links.csv: the link origins at every 20th sample, for the stick-figure snapshots.
std::string linksCsv(const Model& model, const IdentificationTrajectory& tr) {
  std::ostringstream links;
  links << "t,link,parent,x,y,z\n";
  for (size_t i = 0; i < tr.t.size(); i += 20)
    for (int j = 0; j < model.numLinks(); ++j) {
      const int parent = model.link(j).parent;
      links << fmt::format("{:.6g},{},{},{:.8g},{:.8g},{:.8g}\n", tr.t[i], csvField(model.link(j).name),
                           parent < 0 ? "" : csvField(model.link(parent).name), tr.links(static_cast<int>(i), 3 * j),
                           tr.links(static_cast<int>(i), 3 * j + 1), tr.links(static_cast<int>(i), 3 * j + 2));
    }
  return links.str();
}

// iterations.csv: cost, kappa and gradient norm of every logged iteration of every run.
std::string iterationsCsv(const std::vector<Run>& runs) {
  std::ostringstream it;
  it << "gradient,round,iteration,cost,kappa,gradient_norm,time\n";
  for (const Run& r : runs)
    for (size_t k = 0; k < r.result.log.size(); ++k) {
      const IterationLog& l = r.result.log[k];
      it << fmt::format("{},{},{},{:.10g},{:.8g},{:.6g},{:.6g}\n", toString(r.route), l.round + 1, l.iteration, l.cost,
                        k < r.kappa.size() ? r.kappa[k] : NAN, l.gradient_norm, l.time);
    }
  return it.str();
}

// --starts: every start's run and its check on the 4x grid.
struct StartRecord {
  int start = 0;
  std::uint64_t seed = 0;  // of the initial guess
  VectorXd x0;
  Run run;
  IdentificationReport check;  // at the start's result, 4x grid, reference RNEA
};

std::vector<StartRecord> runStarts(const IdentificationScenario& s, IdentificationProblem& probe, GradientRoute route,
                                   const IdentifyOptions& o, const std::shared_ptr<const SpecializedPass>& generated) {
  std::vector<StartRecord> starts;
  IdentifyOptions quiet = o;
  quiet.quiet = true;
  for (int i = 0; i < o.starts; ++i) {
    IdentificationScenario si = s;
    si.guess_seed = s.guess_seed + static_cast<std::uint64_t>(i);
    StartRecord r;
    r.start = i, r.seed = si.guess_seed;
    r.x0 = IdentificationProblem(si, 1).initialGuess();
    r.run = runOnce(si, route, r.x0, quiet, generated);
    r.check = probe.constraints(r.run.result.x.data(), 4);
    fmt::print("[{}/{}] start {} (seed {}): kappa {:.4g} -> {:.4g}, {}, {} iterations, {:.1f} s\n", i + 1, o.starts, i, r.seed,
               r.run.result.initial.kappa, r.check.kappa, r.check.feasible() ? "feasible" : "NOT feasible",
               r.run.result.iterations, r.run.result.total_seconds);
    std::fflush(stdout);
    starts.push_back(std::move(r));
  }
  return starts;
}

// starts.csv: one line per start, the kept one marked.
std::string startsCsv(const std::vector<StartRecord>& starts, int kept) {
  std::ostringstream t;
  t << "start,seed,initial_kappa,kappa,feasible,final_cost,iterations,seconds,kept\n";
  for (const StartRecord& r : starts)
    t << fmt::format("{},{},{:.10g},{:.10g},{},{:.10g},{},{:.3f},{}\n", r.start, r.seed, r.run.result.initial.kappa,
                     r.check.kappa, r.check.feasible() ? 1 : 0, r.run.result.final_cost, r.run.result.iterations,
                     r.run.result.total_seconds, r.start == kept ? 1 : 0);
  return t.str();
}

nlohmann::json startsJson(const std::vector<StartRecord>& starts, int kept) {
  nlohmann::json list = nlohmann::json::array();
  std::vector<double> kappas;
  for (const StartRecord& r : starts) {
    list.push_back({{"start", r.start},
                    {"seed", r.seed},
                    {"initial_kappa", r.run.result.initial.kappa},
                    {"kappa", r.check.kappa},
                    {"feasible", r.check.feasible()},
                    {"final_cost", r.run.result.final_cost},
                    {"iterations", r.run.result.iterations},
                    {"seconds", r.run.result.total_seconds}});
    kappas.push_back(r.check.kappa);
  }
  std::sort(kappas.begin(), kappas.end());
  const size_t n = kappas.size();
  return {{"count", n},
          {"best_start", kept},
          {"rule", "feasible first, then the smallest kappa on the 4x grid, then the lowest start"},
          {"kappa", {{"min", kappas.front()}, {"median", n % 2 ? kappas[n / 2] : 0.5 * (kappas[n / 2 - 1] + kappas[n / 2])},
                     {"max", kappas.back()}}},
          {"runs", list}};
}

// Every file of --out, moved into place together.
void writeOutputs(const std::string& dir, const IdentificationScenario& s, IdentificationProblem& probe,
                  const VectorXd& x, const std::vector<Run>& runs, const std::vector<StartRecord>& starts, int kept,
                  const nlohmann::json& summary) {
  OutputBatch files;
  if (!starts.empty()) files.add(dir + "/starts.csv", startsCsv(starts, kept));
  const IdentificationTrajectory tr = probe.trajectory(x.data(), 1);
  files.add(dir + "/trajectory.csv", trajectoryCsv(s.model, tr));
  files.add(dir + "/control_points.csv", controlPointsCsv(s.model, probe.controlPoints(x.data())));  // for simulate
  files.add(dir + "/links.csv", linksCsv(s.model, tr));
  files.add(dir + "/iterations.csv", iterationsCsv(runs));
  files.add(dir + "/summary.json", summary);
  files.commit();
}

constexpr int kRouteTimingReps = 11;  // of the side-by-side timing (an evaluation takes about 50 ms)

}  // namespace

// The command: read the scenario, optimize (twice with --compare), check the result, print, write.
int runIdentify(const IdentifyOptions& o) {
  quietCeresLogging();
  IdentificationScenario s = loadIdentificationScenario(o.scenario);
  if (!o.regressor.empty()) s.whole_body = o.regressor == "whole_body";
  const GradientRoute route = parseRoute(o.gradient);
  if (o.max_iterations == 0 || o.max_iterations < -1) throw Error("--max-iterations: must be >= 1");
  if (!o.out.empty()) checkOutputsBeforeWork({{}, {o.out}});
  if (o.starts < 1) throw Error("--starts: must be >= 1");
  if (o.starts > 1 && o.compare) throw Error("--starts: runs one gradient route per start; drop --compare or --starts");
  if (o.noise_seeds < 1) throw Error("--noise-seeds: must be >= 1");
  if (o.seed >= 0) s.guess_seed = static_cast<std::uint64_t>(o.seed);
  IdentificationProblem probe(s, o.threads);
  fmt::print("scenario {}: model {} (nv = {}, {} links, {} inertial parameters, {} base parameters), {} samples, "
             "{} control points x {} coordinates = {} variables, {} thread(s)\n",
             s.name, s.model.name(), s.model.nv(), s.model.numLinks(), 10 * s.model.numLinks(), s.base.rank(),
             s.numSamples(), s.control_points, s.model.nv(), probe.numParameters(), probe.threads());
  // --codegen: the model's generated jet-seed-vjp (docs/theory.md §12) behind the generic light pass, compared with
  // --gradient's route; over the size cap or the compile budget, that route runs instead, saying so.
  GeneratedRoute gen = setUpGeneratedRoute(o.codegen, s.model, SpecializedPass::Scope::JetsAndWrench, route);
  const GradientRoute first = gen.first, second = gen.second;
  const std::shared_ptr<const SpecializedPass> generated = gen.pass;
  nlohmann::json& codegen_json = gen.json;
  std::vector<Run> runs;
  VectorXd x0 = probe.initialGuess();
  std::vector<StartRecord> starts;
  int kept = 0;  // the start whose result is reported
  if (o.starts == 1) {
    runs.push_back(runOnce(s, first, x0, o, generated));
    if (o.compare) runs.push_back(runOnce(s, second, x0, o, generated));
  } else {
    starts = runStarts(s, probe, first, o, generated);
    std::vector<StartOutcome> outcomes;
    for (const StartRecord& r : starts) outcomes.push_back({r.check.kappa, r.check.feasible()});
    kept = bestStart(outcomes);
    const StartRecord& best = starts[static_cast<size_t>(kept)];
    fmt::print("best start: {} (seed {}), kappa {:.4g}{}\n", best.start, best.seed, best.check.kappa,
               best.check.feasible() ? "" : " (no start is feasible)");
    x0 = best.x0;
    runs.push_back(best.run);
  }
  const VectorXd& x = runs.front().result.x;
  const Checks checks = checkResult(s, probe, x0, x, o);
  printSummary(s, runs, checks);
  nlohmann::json summary = summaryJson(s, probe, runs, checks);
  if (!starts.empty()) summary["starts"] = startsJson(starts, kept);
  if (first == GradientRoute::Generated) {
    const RouteTiming rt = timeGeneratedAgainstDgc<IdentificationProblem>(s, generated, x, kRouteTimingReps);
    fmt::print("generated / dgc, one gradient evaluation on 1 thread (median of {} interleaved): {:.2f} ({:.2f} ms / "
               "{:.2f} ms)\n",
               kRouteTimingReps, rt.generated_s / rt.dgc_s, 1e3 * rt.generated_s, 1e3 * rt.dgc_s);
    codegen_json["timing_1_thread"] = {
        {"dgc_ms", 1e3 * rt.dgc_s}, {"generated_ms", 1e3 * rt.generated_s}, {"ratio", rt.generated_s / rt.dgc_s}};
  }
  if (codegen_json.is_object()) summary["codegen"] = codegen_json;
  if (!o.out.empty()) writeOutputs(o.out, s, probe, x, runs, starts, kept, summary);
  return checks.final_fine.feasible() && checks.final_fine.kappa < runs.front().result.initial.kappa ? kExitSuccess
                                                                                                     : kExitCheckFailed;
}

void registerIdentifyCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Excitation trajectory for inertial-parameter identification (paper §6.4; scenario format "
      "'cmtm-identification', docs/scenario-format.md): minimizes log kappa of the base-link regressor on one foot "
      "under balance penalties, then checks the constraints on a 4x finer grid and identifies the base parameters "
      "from noisy synthetic wrenches. Exit code 0 if the result is feasible and better conditioned than the start, 1 "
      "if not, 2 on bad input.");
  cmd->add_option("-s,--scenario", o->scenario, "scenario file, e.g. fixtures/scenarios/humanoid-pe.json")->required()->check(nonEmpty());
  cmd->add_option("--gradient", o->gradient, "dgc (decomposed gradient, one pass per sample) or jacobian (CMTM link Jacobians)")
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "L-BFGS iterations over all rounds (default: the scenario's)");
  cmd->add_option("--threads", o->threads, "worker threads of the sample loop (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxThreads));
  cmd->add_option("-o,--out", o->out, "directory for trajectory.csv, control_points.csv, links.csv, iterations.csv, summary.json (default: none)")
      ->check(nonEmpty());
  cmd->add_option("--regressor", o->regressor, "base (wrench rows only) or whole_body (wrench and joint-torque rows); default: the scenario's")
      ->check(CLI::IsMember({"base", "whole_body"}));
  cmd->add_flag("--compare", o->compare, "run a second gradient route from the same start and report both times "
                                        "(jacobian against dgc; with --codegen, --gradient's route against the generated one)");
  cmd->add_flag("--codegen", o->codegen, "gradients by CMTM code generated and compiled for the model (jet-seed-vjp behind "
                                         "the generic light pass, cached; docs/theory.md §12), falling back to --gradient's "
                                         "route when it is over the size cap or the compile budget");
  cmd->add_option("--starts", o->starts, "optimize from this many initial guesses (seeds --seed, --seed + 1, ...), keep the "
                                         "best (feasible first, then the smallest kappa) and report all in starts.csv")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", o->seed, "seed of the (first) initial guess (default: the scenario's initial_guess.seed)")
      ->check(CLI::Range(0LL, 1LL << 30));
  cmd->add_option("--noise-seeds", o->noise_seeds, "noise draws of the synthetic identification, reported as median and range")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("-q,--quiet", o->quiet, "no per-iteration lines");
  cmd->callback([o, &exit_code] { exit_code = runIdentify(*o); });
}

}  // namespace cmtm::cli
