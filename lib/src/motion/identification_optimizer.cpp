#include "cmtm/motion/identification_optimizer.hpp"

#include <algorithm>
#include <cmath>

#include "cmtm/core/error.hpp"
#include "motion/ceres_glue.hpp"

namespace cmtm {

IdentificationResult optimizeIdentification(IdentificationProblem& problem, const VectorXd& x0,
                                            const IdentificationOptimizerOptions& options) {
  const OptimizerSettings& settings = problem.scenario().optimizer;
  const int budget = detail::iterationBudget(x0.size(), problem.numParameters(), options.max_iterations, settings);
  IdentificationResult r;
  r.x = x0;
  const auto start = detail::Clock::now();
  r.initial = problem.constraints(r.x.data(), 1);
  detail::requireFiniteStart(problem, r.x.data(), options.route);
  r.initial_cost = problem.evaluate(r.x.data(), nullptr, options.route);
  for (int round = 0; round < settings.penalty_rounds && r.iterations < budget; ++round) {
    const int iterations = std::min(settings.iterations_per_round, budget - r.iterations);
    r.iterations += detail::solveRound(problem, options.route, settings, iterations, round, start, options.on_iteration,
                                       r.x.data(), r);
    r.rounds = round + 1;
    r.constraints = problem.constraints(r.x.data(), 1);
    if (options.on_round) options.on_round(round, r.constraints);
    // Weights are raised only for a round that follows: final_cost and final_weights are those of the last solve.
    if (r.constraints.feasible() || round + 1 >= settings.penalty_rounds || r.iterations >= budget) break;
    IdentificationWeights& w = problem.weights();
    const double g = settings.penalty_growth;
    if (!r.constraints.footOk()) detail::raisePenalty(w.foot, g);
    if (!r.constraints.balanceOk()) detail::raisePenalty(w.zmp, g), detail::raisePenalty(w.friction, g);
    if (!r.constraints.limitsOk())
      detail::raisePenalty(w.joint_limit, g), detail::raisePenalty(w.velocity_limit, g), detail::raisePenalty(w.clearance, g);
  }
  r.final_cost = problem.evaluate(r.x.data(), nullptr, options.route);
  detail::requireFiniteFinal(r.final_cost);
  r.total_seconds = detail::seconds(start, detail::Clock::now());
  r.final_weights = problem.weights();
  return r;
}

int bestStart(const std::vector<StartOutcome>& starts) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(starts.size()); ++i) {
    const StartOutcome& c = starts[static_cast<size_t>(i)];
    if (best < 0) {
      best = i;
      continue;
    }
    const StartOutcome& b = starts[static_cast<size_t>(best)];
    const bool smaller = std::isnan(b.kappa) ? !std::isnan(c.kappa) : c.kappa < b.kappa;  // a NaN kappa loses
    if (c.feasible != b.feasible ? c.feasible : smaller) best = i;
  }
  return best;
}

}  // namespace cmtm
