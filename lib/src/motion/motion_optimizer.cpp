#include "cmtm/motion/motion_optimizer.hpp"

#include <algorithm>

#include "cmtm/core/error.hpp"
#include "motion/ceres_glue.hpp"

namespace cmtm {

using detail::Clock;
using detail::seconds;

MotionOptimizerResult optimizeMotion(MotionProblem& problem, const VectorXd& x0, const MotionOptimizerOptions& options) {
  const OptimizerSettings& settings = problem.scenario().optimizer;
  const int budget = detail::iterationBudget(x0.size(), problem.numParameters(), options.max_iterations, settings);
  MotionOptimizerResult r;
  r.x = x0;
  const auto start = Clock::now();
  const double geometry_before = problem.geometrySeconds();
  detail::requireFiniteStart(problem, r.x.data(), options.route);
  r.initial_cost = problem.evaluate(r.x.data(), nullptr, options.route);
  const double torque_weight = problem.weights().torque_limit;
  if (settings.geometry_first) problem.weights().torque_limit = 0.0;
  for (int round = 0; round < settings.penalty_rounds && r.iterations < budget; ++round) {
    const int iterations = std::min(settings.iterations_per_round, budget - r.iterations);
    r.iterations += detail::solveRound(problem, options.route, settings, iterations, round, start, options.on_iteration,
                                       r.x.data(), r);
    r.rounds = round + 1;
    r.constraints = problem.constraints(r.x.data());
    if (options.on_round) options.on_round(round, r.constraints);
    // Weights are raised only for a round that follows: final_cost and final_weights are those of the last solve.
    if (r.constraints.feasible() || round + 1 >= settings.penalty_rounds || r.iterations >= budget) break;
    PenaltySettings& w = problem.weights();
    if (w.torque_limit == 0.0)
      w.torque_limit = torque_weight;  // after the geometry-first round
    else if (!r.constraints.torque_ok)
      detail::raisePenalty(w.torque_limit, settings.penalty_growth);
    if (!r.constraints.clearance_ok) detail::raisePenalty(w.clearance, settings.penalty_growth);
    if (!r.constraints.via_ok) detail::raisePenalty(w.via, settings.penalty_growth);
  }
  if (problem.weights().torque_limit == 0.0) problem.weights().torque_limit = torque_weight;  // feasible in round 1
  r.final_cost = problem.evaluate(r.x.data(), nullptr, options.route);
  detail::requireFiniteFinal(r.final_cost);
  r.total_seconds = seconds(start, Clock::now());
  r.geometry_seconds = problem.geometrySeconds() - geometry_before;
  r.final_weights = problem.weights();
  return r;
}

}  // namespace cmtm
