#include "cmtm/motion/motion_optimizer.hpp"

#include <algorithm>
#include <chrono>

#include <ceres/ceres.h>

#include "cmtm/core/error.hpp"

namespace cmtm {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Ceres' view of the problem; counts and times our evaluations (Ceres owns this object).
class PenaltyFunction : public ceres::FirstOrderFunction {
 public:
  PenaltyFunction(MotionProblem& p, GradientRoute route, MotionOptimizerResult& r) : p_(p), route_(route), r_(r) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    const auto t0 = Clock::now();
    *cost = p_.evaluate(x, gradient, route_);
    (gradient ? r_.gradient_seconds : r_.cost_seconds) += seconds(t0, Clock::now());
    ++(gradient ? r_.gradient_evaluations : r_.cost_evaluations);
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return p_.numParameters(); }

 private:
  MotionProblem& p_;
  GradientRoute route_;
  MotionOptimizerResult& r_;
};

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const MotionOptimizerOptions& o, MotionOptimizerResult& r, int round, Clock::time_point start)
      : o_(o), r_(r), round_(round), start_(start) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const IterationLog log{round_, s.iteration, s.cost, s.gradient_norm, s.step_norm, seconds(start_, Clock::now())};
    r_.log.push_back(log);
    if (o_.on_iteration) o_.on_iteration(log);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const MotionOptimizerOptions& o_;
  MotionOptimizerResult& r_;
  int round_;
  Clock::time_point start_;
};

}  // namespace

MotionOptimizerResult optimizeMotion(MotionProblem& problem, const VectorXd& x0, const MotionOptimizerOptions& options) {
  if (x0.size() != problem.numParameters())
    throw Error("optimizer: initial guess has " + std::to_string(x0.size()) + " values, expected " +
                std::to_string(problem.numParameters()));
  const OptimizerSettings& settings = problem.scenario().optimizer;
  const int budget = options.max_iterations > 0 ? options.max_iterations : settings.max_iterations;
  MotionOptimizerResult r;
  r.x = x0;
  const auto start = Clock::now();
  const double geometry_before = problem.geometrySeconds();
  r.initial_cost = problem.evaluate(r.x.data(), nullptr, options.route);
  const double torque_weight = problem.weights().torque_limit;
  if (settings.geometry_first) problem.weights().torque_limit = 0.0;
  for (int round = 0; round < settings.penalty_rounds && r.iterations < budget; ++round) {
    ceres::GradientProblem gp(new PenaltyFunction(problem, options.route, r));
    ceres::GradientProblemSolver::Options o;
    o.line_search_direction_type = ceres::LBFGS;
    o.max_num_iterations = std::min(settings.iterations_per_round, budget - r.iterations);
    o.function_tolerance = settings.function_tolerance;
    o.gradient_tolerance = settings.gradient_tolerance;
    o.parameter_tolerance = 1e-12;
    ProgressCallback progress(options, r, round, start);
    o.callbacks.push_back(&progress);
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(o, gp, r.x.data(), &summary);
    r.ceres_reports.push_back(summary.BriefReport());
    r.iterations += static_cast<int>(summary.iterations.size()) - 1;  // Ceres counts the initial point as 0
    r.rounds = round + 1;
    r.constraints = problem.constraints(r.x.data());
    if (options.on_round) options.on_round(round, r.constraints);
    if (r.constraints.feasible()) break;
    PenaltySettings& w = problem.weights();
    if (w.torque_limit == 0.0)
      w.torque_limit = torque_weight;  // after the geometry-first round
    else if (!r.constraints.torque_ok)
      w.torque_limit *= settings.penalty_growth;
    if (!r.constraints.clearance_ok) w.clearance *= settings.penalty_growth;
    if (!r.constraints.via_ok) w.via *= settings.penalty_growth;
  }
  if (problem.weights().torque_limit == 0.0) problem.weights().torque_limit = torque_weight;  // feasible in round 1
  r.final_cost = problem.evaluate(r.x.data(), nullptr, options.route);
  r.total_seconds = seconds(start, Clock::now());
  r.geometry_seconds = problem.geometrySeconds() - geometry_before;
  r.final_weights = problem.weights();
  return r;
}

}  // namespace cmtm
