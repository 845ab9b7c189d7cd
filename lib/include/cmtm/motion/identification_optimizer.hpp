// Solves an IdentificationProblem in penalty rounds (as motion_optimizer.hpp does for §6.3): L-BFGS, then the hard
// constraints on the samples; the weights of the violated families (stance foot; ZMP and friction; limits and
// swing clearance) are multiplied by the scenario's growth factor and the next round starts where the last stopped.
#pragma once

#include <functional>
#include <vector>

#include "cmtm/motion/identification_problem.hpp"
#include "cmtm/motion/motion_optimizer.hpp"

namespace cmtm {

struct IdentificationOptimizerOptions {
  GradientRoute route = GradientRoute::Dgc;
  int max_iterations = -1;  // total over the rounds; -1: the scenario's
  std::function<void(const IterationLog&)> on_iteration;                 // progress (optional)
  std::function<void(int round, const IdentificationReport&)> on_round;  // after each round (optional)
};

struct IdentificationResult : OptimizerStats {
  IdentificationReport initial, constraints;  // on the optimization samples, at x0 and at the end
  IdentificationWeights final_weights;
};

IdentificationResult optimizeIdentification(IdentificationProblem& problem, const VectorXd& x0,
                                            const IdentificationOptimizerOptions& options);

// The best of several optimized starts (identify --starts, python/cmtm/study.py): a feasible start before an
// infeasible one, then the smaller kappa (on the check grid), then the smaller index, so that any order of finishing
// (threads, a cluster) keeps the same one. -1 for an empty list.
struct StartOutcome {
  double kappa = 0;
  bool feasible = false;
};
int bestStart(const std::vector<StartOutcome>& starts);

}  // namespace cmtm
