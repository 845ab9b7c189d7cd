// Ceres' view of our trajectory problems (private): a FirstOrderFunction that counts and times the evaluations, and
// an iteration callback that logs progress. Shared by the §6.3 motion optimizer and the §6.4 identification one.
#pragma once

#include <algorithm>
#include <chrono>
#include <string>
#include <cmath>
#include <functional>
#include <vector>

#include <ceres/ceres.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/finite.hpp"
#include "cmtm/gradient/jacobian_route.hpp"
#include "cmtm/motion/motion_optimizer.hpp"

namespace cmtm::detail {

using Clock = std::chrono::steady_clock;
inline double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Problem: numParameters(), evaluate(x, gradient or null, route). Stats: the timing fields of MotionOptimizerResult.
template <class Problem>
class PenaltyFunction : public ceres::FirstOrderFunction {
 public:
  PenaltyFunction(Problem& p, GradientRoute route, OptimizerStats& r) : p_(p), route_(route), r_(r) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    const auto t0 = Clock::now();
    *cost = p_.evaluate(x, gradient, route_);
    (gradient ? r_.gradient_seconds : r_.cost_seconds) += seconds(t0, Clock::now());
    ++(gradient ? r_.gradient_evaluations : r_.cost_evaluations);
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return p_.numParameters(); }

 private:
  Problem& p_;
  GradientRoute route_;
  OptimizerStats& r_;
};

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const std::function<void(const IterationLog&)>& on_iteration, OptimizerStats& r, int round,
                   Clock::time_point start)
      : on_iteration_(on_iteration), r_(r), round_(round), start_(start) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const IterationLog log{round_, s.iteration, s.cost, s.gradient_norm, s.step_norm, seconds(start_, Clock::now())};
    r_.log.push_back(log);
    if (on_iteration_) on_iteration_(log);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(const IterationLog&)>& on_iteration_;
  OptimizerStats& r_;
  int round_;
  Clock::time_point start_;
};

// Checks the initial guess's size and returns the iteration budget over all rounds (options' or the scenario's).
inline int iterationBudget(Eigen::Index guess_size, int parameters, int max_iterations, const OptimizerSettings& s) {
  if (guess_size != parameters)
    throw Error("optimizer: initial guess has " + std::to_string(guess_size) + " values, expected " +
                std::to_string(parameters));
  return max_iterations > 0 ? max_iterations : s.max_iterations;
}

// One penalty round: L-BFGS from x for at most `iterations`; updates x, the stats and their log. Returns the
// iterations made.
template <class Problem>
int solveRound(Problem& problem, GradientRoute route, const OptimizerSettings& settings, int iterations, int round,
               Clock::time_point start, const std::function<void(const IterationLog&)>& on_iteration, double* x,
               OptimizerStats& r) {
  ceres::GradientProblem gp(new PenaltyFunction<Problem>(problem, route, r));
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.max_num_iterations = iterations;
  o.function_tolerance = settings.function_tolerance;
  o.gradient_tolerance = settings.gradient_tolerance;
  o.parameter_tolerance = 1e-12;
  ProgressCallback progress(on_iteration, r, round, start);
  o.callbacks.push_back(&progress);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, gp, x, &summary);
  r.ceres_reports.push_back(summary.BriefReport());
  // Ceres counts the initial point as iteration 0; a solve that failed at its start has no iterations at all (that
  // was reported as -1 per round: "iterations -6").
  return std::max(0, static_cast<int>(summary.iterations.size()) - 1);
}

// The start of a solve must have a finite cost and gradient: L-BFGS from a non-finite point makes no step, and its
// report (a cost of inf, "FEASIBLE" by comparisons with NaN) is no answer. Large but finite scenario values (a
// keyframe of 1e300, an obstacle at 1e308 m, a weight of 1e308) overflow here, before any iteration.
template <class Problem>
void requireFiniteStart(Problem& problem, const double* x, GradientRoute route) {
  Eigen::VectorXd gradient(problem.numParameters());
  const double cost = problem.evaluate(x, gradient.data(), route);
  const char* hint = ": a scenario value is too large for double precision (keyframes, positions, obstacles, "
                     "penalty weights, limits)";
  if (!std::isfinite(cost)) throw Error("optimizer: the cost at the initial guess is " + nonFiniteText(cost) + hint);
  if (!gradient.allFinite()) throw Error(std::string("optimizer: the gradient at the initial guess is not finite") + hint);
}

// A penalty weight raised after an infeasible round, at most to kMaxPenaltyWeight: growth without a bound reached
// inf after a few rounds from a weight of 1e308 and the cost overflowed.
constexpr double kMaxPenaltyWeight = 1e100;
inline void raisePenalty(double& weight, double growth) { weight = std::min(weight * growth, std::max(weight, kMaxPenaltyWeight)); }

// The cost after the last round: finite, or the run is an error rather than a result.
inline void requireFiniteFinal(double cost) {
  if (!std::isfinite(cost))
    throw Error("optimizer: the cost overflowed double precision during the run: a scenario value (a penalty weight, a "
                "limit) is too large");
}

}  // namespace cmtm::detail
