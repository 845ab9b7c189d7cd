// The trajectory-optimization problem of a scenario (paper §6.3): decision variables are the B-spline control
// points that are free (the first three are held at the start configuration, so the motion starts at rest; the
// last three are one shared point, so it ends at rest), and the cost is
//   effort      1/2 w_e sum_t dt |tau(t)|^2
//   smoothness  1/2 w_s sum_k |c_{k+1} - 2 c_k + c_{k-1}|^2 / h^3            (about 1/2 w_s int |ddq|^2 dt)
//   torque      1/2 w_tau sum_t sum_i max(0, |tau_i(t)| - (1 - m_tau) tau_max,i)^2
//   clearance   1/2 w_c sum_t sum_(capsule, shape) max(0, clearance + m_c - d(capsule, shape))^2
//   via/target  1/2 w_v sum_v max(0, |p_ee(t_v) - p_v| - (1 - m_v) tol_v)^2
// (squared hinges: each constraint is penalized only when violated, inside a safety margin m, so a converged
// penalty solution meets the hard constraint). Per sample, the penalties' partials become DGC seeds (torques,
// link poses for distances and the end effector) and the gradient w.r.t. the control points follows by the chain
// rule (trajectory.hpp), by DGC or by the Jacobian route.
#pragma once

#include <atomic>
#include <memory>
#include <vector>

#include "cmtm/motion/scenario.hpp"
#include "cmtm/motion/trajectory.hpp"

namespace cmtm {

// Hard-constraint status of a trajectory, evaluated on the samples.
struct ConstraintReport {
  VectorXd max_abs_torque;           // per velocity coordinate, over the samples
  VectorXd torque_violation;         // max(0, max |tau_i| - tau_max,i)
  double min_clearance = 0.0;        // min distance over samples, capsules and obstacles
  double min_clearance_fine = 0.0;   // the same on a 4x finer time grid (between the optimization samples)
  std::vector<double> via_error;     // |p_ee - p_v| per via point, then the target last
  bool torque_ok = true, clearance_ok = true, via_ok = true;
  bool feasible() const { return torque_ok && clearance_ok && via_ok; }
};

// The sampled trajectory: one row per optimization sample.
struct SampledTrajectory {
  std::vector<double> t;
  Eigen::MatrixXd q, dq, ddq, tau;   // samples x nv
  Eigen::MatrixXd end_effector;      // samples x 3 (world)
  VectorXd min_distance;             // per sample
  // Capsule end points in the world: [sample][capsule] -> (a, b)
  std::vector<std::vector<std::pair<Vector3d, Vector3d>>> capsules;
};

class MotionProblem : private SampleCost {
 public:
  // `threads`: workers of the sample loop (0: one per core); 1 and N give bitwise the same cost and gradient.
  explicit MotionProblem(const Scenario& scenario, int threads = 1);
  ~MotionProblem();
  int threads() const { return ws_.pool.size(); }
  const Scenario& scenario() const { return s_; }
  const SplineTrajectory& spline() const { return spline_; }
  const std::vector<double>& sampleTimes() const { return times_; }
  int numParameters() const { return static_cast<int>(free_rows_ * n_); }

  // Decision vector <-> control points (K x nv).
  Eigen::MatrixXd controlPoints(const double* x) const;
  VectorXd initialGuess() const;

  // Cost at x; its gradient into `gradient` (numParameters) unless null. Not thread-safe (uses workspaces).
  // GradientRoute::Generated needs useSpecializedPass first.
  double evaluate(const double* x, double* gradient, GradientRoute route);

  // The code generated for the scenario's model (peer/generated_cmtm.hpp) that GradientRoute::Generated runs: this
  // problem's costs read torques and link poses only, so the pair poses-torques / seed-vjp replaces the light pass
  // and DGC. Kept alive by the problem; every worker uses it.
  void useSpecializedPass(std::shared_ptr<const SpecializedPass> pass);

  // Seconds spent in the sample costs since construction (almost all of it the clearance terms' distances and
  // seeds; the effort, torque and via terms are a few dozen operations): the part of an evaluation that is the same
  // for both gradient routes. CPU seconds summed over the threads. The Hessian-vector product does not add to it.
  double geometrySeconds() const { return 1e-9 * static_cast<double>(geometry_ns_.load()); }

  // Current penalty weights (the optimizer raises those of violated constraints between rounds).
  PenaltySettings& weights() { return w_; }

  // The cost at x, its gradient into `gradient` (numParameters) unless null, and into `hessian_vector` the product
  // of its Hessian with v (numParameters): per sample, the second-order pass of gradient/hessian.hpp on the sample
  // cost (docs/theory.md §15, the clearance terms through capsuleDistanceTangent), chained to the control points like
  // the gradient; the smoothness term exactly. One dual light pass and one dual reverse pass per sample (7-8 gradients'
  // work on the rotation-vector arm of §6.3), on the problem's threads: 1 and N give bitwise the same product. Not
  // thread-safe (uses workspaces). The hinges' second
  // derivatives are those of the active set at x (a squared hinge has no second derivative where it switches on).
  double hessianVector(const double* x, const double* v, double* gradient, double* hessian_vector);

  ConstraintReport constraints(const double* x);
  SampledTrajectory sampled(const double* x);

 private:
  double evaluate(int index, double t, const State& state, const CmtmData& data, CostSeeds& seeds) override;
  struct DualSample;  // the sample cost on the dual light pass (motion_problem.cpp)
  void reduceToFree(const Eigen::MatrixXd& per_control_point, double* out) const;  // K x n -> the free rows
  bool readsPosesAndTorquesOnly() const override { return true; }
  // The K x nv control points of x; with `direction`, those of a direction of x (the held rows zero).
  void fillControlPoints(const double* x, Eigen::MatrixXd& control, bool direction = false) const;
  double minDistance(const CmtmData& data) const;

  const Scenario& s_;
  SplineTrajectory spline_;
  int n_, K_, free_rows_;
  std::vector<double> times_;  // running samples, then one time per via point and the target
  int running_ = 0;
  PenaltySettings w_;
  std::atomic<long long> geometry_ns_{0};  // the samples' threads add to it
  ParallelTrajectoryData ws_;
  std::shared_ptr<const SpecializedPass> specialized_;
  Eigen::MatrixXd control_, gradient_;
  // hessianVector's buffers: the direction's control points, their product, each sample's H v (3 nv x samples), and
  // per pool worker its second-order pass (made at the first call).
  Eigen::MatrixXd direction_, hessian_control_, hessian_partials_;
  struct HessianWorker;
  std::vector<std::unique_ptr<HessianWorker>> hessian_workers_;
};

}  // namespace cmtm
