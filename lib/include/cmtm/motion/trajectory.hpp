// Trajectories for motion optimization (paper §2, docs/theory.md §6 last paragraph): every joint coordinate is a uniform
// cubic B-spline q_i(t) = sum_k B_k(t) c_{k,i} with knot spacing h over the horizon [0, (K - 3) h]; a trajectory
// cost sums a per-sample cost (cost.hpp) over sample times, and its gradient w.r.t. the control points follows
// by the chain rule dh/dc_k = sum_t [B_k dh/dq + dB_k dh/ddq + ddB_k dh/dddq], per sample from DGC (O(N)) or from
// the CMTM Jacobians (the "without DGC" route). Spherical joints are splined in rotation-vector coordinates, as in
// the paper; models with quaternion (tangent) joints are rejected.
#pragma once

#include <memory>
#include <vector>

#include "cmtm/core/thread_pool.hpp"

#include "cmtm/gradient/cost.hpp"
#include "cmtm/gradient/gradient_data.hpp"

namespace cmtm {

class SplineTrajectory {
 public:
  // `coordinates` spline channels (= nv of a coordinate model), K >= 4 control points, knot spacing h > 0.
  SplineTrajectory(int coordinates, int control_points, double knot_spacing);
  int coordinates() const { return n_; }
  int controlPoints() const { return K_; }
  double horizon() const { return (K_ - 3) * h_; }

  // The 4 basis functions active at t (clamped to the horizon) and their first and second time derivatives;
  // `first` is the index of the first active control point.
  void basis(double t, int& first, double B[4], double dB[4], double ddB[4]) const;
  // q, dq, ddq at t for control points `control` (K x coordinates); the second form writes into `out` (sized).
  State sample(const Eigen::MatrixXd& control, double t) const;
  void sample(const Eigen::MatrixXd& control, double t, State& out) const;
  // Adds dh/dc (K x n) for a sample at t with partials g = [dh/dq | dh/ddq | dh/dddq] (docs/theory.md §6: dh/dc_k =
  // B_k dh/dq + dB_k dh/ddq + ddB_k dh/dddq).
  void accumulateGradient(double t, const VectorXd& g, Eigen::MatrixXd& gradient) const;

 private:
  int n_, K_;
  double h_;
};

// 1/2 w sum_k |c_{k+1} - 2 c_k + c_{k-1}|^2 / h^3 over the control points (about 1/2 w int |ddq|^2 dt); adds its
// gradient (K x n) to `gradient` unless null.
double splineSmoothness(const Eigen::MatrixXd& control, double knot_spacing, double weight, Eigen::MatrixXd* gradient);

// Buffers of a trajectory evaluation: the gradient data of the current sample (its CMTM pass and both routes'
// data) and the sampled state.
struct TrajectoryData : GradientData {
  explicit TrajectoryData(const Model& model);
  State state;  // q, dq, ddq at the current sample
};

// A per-sample cost that writes its own seeds: called after the CMTM pass at sample `index` (time `t`), it returns
// h and fills `seeds` (cleared before the call). `data` holds the kinematics, forces and torques at the sample.
// With a ParallelTrajectoryData it is called from several threads at once: it may only read shared state.
struct SampleCost {
  virtual ~SampleCost() = default;
  virtual double evaluate(int index, double t, const State& state, const CmtmData& data, CostSeeds& seeds) = 0;
  // Whether evaluate reads only data.tau and the poses data.oXi[j].T and writes only the seeds g_tau and g_x: the
  // condition for GradientRoute::Generated (a SpecializedPass computes nothing else), checked by trajectoryCost.
  virtual bool readsPosesAndTorquesOnly() const { return false; }
};

// Sum over `times` of the sample costs; if `gradient` is non-null, its gradient w.r.t. the control points (K x n)
// by `route`. Without a gradient only the light CMTM pass runs. Throws cmtm::Error if the model has tangent joints,
// the sizes do not match, or the route is Generated for a cost that is not readsPosesAndTorquesOnly. Does not allocate once `ws` and `gradient` are sized.
double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, SampleCost& cost, GradientRoute route,
                      TrajectoryData& ws, Eigen::MatrixXd* gradient);
// The data of trajectoryCost on a thread pool: one TrajectoryData per worker, and the per-sample values and
// partials, reduced in sample order on the calling thread, so that 1 and N threads give bitwise the cost and
// gradient of the serial trajectoryCost.
struct ParallelTrajectoryData {
  ParallelTrajectoryData(const Model& model, int threads, int samples);
  ThreadPool pool;
  std::vector<std::unique_ptr<TrajectoryData>> workers;  // one per pool worker
  VectorXd values;           // per sample
  Eigen::MatrixXd partials;  // 3 nv x samples: [dh/dq | dh/ddq | dh/dddq] of each sample
  VectorXd g;                // scratch of the reduction
};
double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, SampleCost& cost, GradientRoute route,
                      ParallelTrajectoryData& ws, Eigen::MatrixXd* gradient);

// The same cost (cost.hpp) at every sample.
double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, const Cost& cost, GradientRoute route,
                      TrajectoryData& ws, Eigen::MatrixXd* gradient);

}  // namespace cmtm
