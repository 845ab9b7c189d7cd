// Solves a MotionProblem with Ceres' GradientProblemSolver (L-BFGS with a Wolfe line search) in penalty rounds:
// solve, check the hard constraints on the samples, multiply the weights of the violated families (torque limits,
// clearance, via points) by the growth factor, and solve again from where the last round stopped.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cmtm/motion/motion_problem.hpp"

namespace cmtm {

struct IterationLog {
  int round = 0, iteration = 0;
  double cost = 0.0, gradient_norm = 0.0, step_norm = 0.0, time = 0.0;  // time: seconds since the start
};

struct MotionOptimizerOptions {
  GradientRoute route = GradientRoute::Dgc;
  int max_iterations = -1;  // total over the rounds; -1: the scenario's
  std::function<void(const IterationLog&)> on_iteration;            // progress (optional)
  std::function<void(int round, const ConstraintReport&)> on_round;  // after each round (optional)
};

// What every penalty-round optimization reports (this one and identification_optimizer.hpp's).
struct OptimizerStats {
  VectorXd x;
  int iterations = 0, rounds = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double total_seconds = 0.0;
  double gradient_seconds = 0.0;  // inside evaluations that computed a gradient
  double cost_seconds = 0.0;      // inside evaluations of the cost alone (line search)
  int gradient_evaluations = 0, cost_evaluations = 0;
  std::vector<std::string> ceres_reports;  // Ceres' BriefReport of each round
  std::vector<IterationLog> log;
};

struct MotionOptimizerResult : OptimizerStats {
  double geometry_seconds = 0.0;  // of the evaluations, in the clearance terms (shared by the two gradient routes)
  ConstraintReport constraints;
  PenaltySettings final_weights;
};

MotionOptimizerResult optimizeMotion(MotionProblem& problem, const VectorXd& x0, const MotionOptimizerOptions& options);

}  // namespace cmtm
