// The excitation-trajectory problem of an identification scenario (paper §6.4; docs/theory.md §10): decision
// variables are the interior B-spline control points (the first three and the last three are held at the posture,
// so the motion starts and ends at rest there), and the cost is
//   condition   w_k log kappa([Ybar(xi_1); ...; Ybar(xi_K)])            (one QR and r x r SVD, a seed per sample)
//               with a sample's rows Y_B (base-link regressor) or [Y_B; Y_tau] (whole-body, the scenario's choice)
//   smoothness  as in §6.3
//   foot        1/2 w_f sum_t (max(0, |p_s - p*| - a)^2 + max(0, ||R_s - R*||_F - b)^2)   (stance sole fixed to
//               within its tolerances; a, b are the tolerances shrunk by the margin)
//   clearance   1/2 w_c sum_t max(0, floor + c + m_c - z_sw)^2            (swing sole above the floor)
//   zmp         1/2 w_z sum_t (excess of the ZMP over the box shrunk by m_z, per axis)^2
//   friction    1/2 w_mu sum_t (max(0, |F_x| - mu' F_z)^2 + max(0, |F_y| - mu' F_z)^2 + max(0, F_min - F_z)^2)
//   limits      1/2 w_q sum_t sum_i (excess of q_i over [lo, hi])^2 + 1/2 w_v (excess of |dq_i| over its limit)^2
//   torques     1/2 w_tau sum_t sum_i max(0, |tau_c,i| - (1 - m_tau) tau_max,i)^2, tau_c the joint torques with the
//               stance sole carrying the contact wrench: tau_c,i = tau_i - S_i^T (X_i^T F_w) for the joints between
//               the base and the stance sole, tau_i elsewhere (docs/theory.md §10, "Joint torques under the contact")
//   collision   1/2 w_sc sum_t sum_pairs max(0, c + m_sc - d(capsule_a, capsule_b))^2   (the two link groups)
// (kappa by a tall-skinny QR over two row blocks, conditionNumberOfBlocks) where F, n are the total external wrench (world frame), which with one foot in contact is the contact wrench, and
// mu' = (1 - m_mu) mu. All sample terms are seeds of one DGC pass per sample (or the Jacobian route, or the generated
// jet-seed-vjp: useSpecializedPass); samples are evaluated in parallel and reduced in sample order, so 1 and N
// threads give bitwise the same cost and gradient.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cmtm/core/thread_pool.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/gradient/gradient_data.hpp"
#include "cmtm/identification/excitation.hpp"
#include "cmtm/motion/identification_scenario.hpp"
#include "cmtm/motion/trajectory.hpp"

namespace cmtm {

// The hard constraints along a trajectory, recomputed with the reference RNEA (not the CMTM pass).
struct IdentificationReport {
  double kappa = 0.0;                    // of the optimization samples
  double foot_position_error = 0.0;      // max |p_s - p*| [m]
  double foot_rotation_error = 0.0;      // max angle of R*^T R_s [rad]
  double swing_clearance = 0.0;          // min (z_sw - floor - required clearance) [m]
  double zmp_margin = 0.0;               // min distance of the ZMP inside its box (negative: outside) [m]
  double friction_margin = 0.0;          // min (mu F_z - max(|F_x|, |F_y|)) [N]
  double normal_force_margin = 0.0;      // min (F_z - F_min) [N]
  double joint_limit_excess = 0.0;       // max excess over the position limits
  double velocity_excess = 0.0;          // max excess over the velocity limits
  double torque_margin = 0.0;            // min (tau_max - |tau_c|) over the limited joints [N m] (+inf: none)
  std::string torque_worst_joint;        // where that minimum is
  double collision_margin = 0.0;         // min (capsule distance - clearance) over the pairs [m] (+inf: none)
  std::string collision_worst_pair;      // "link_a/link_b" of that minimum
  int grid = 0;                          // time points checked
  double foot_position_tolerance = 1e-3, foot_rotation_tolerance = 1e-3;  // the scenario's
  // The stance sole within its tolerances; every inequality holds (margins >= 0, excesses 0).
  bool footOk() const { return foot_position_error <= foot_position_tolerance && foot_rotation_error <= foot_rotation_tolerance; }
  bool balanceOk() const { return zmp_margin >= 0 && friction_margin >= 0 && normal_force_margin >= 0; }
  bool limitsOk() const {
    return joint_limit_excess <= 0 && velocity_excess <= 0 && swing_clearance >= 0 && torque_margin >= 0 && collision_margin >= 0;
  }
  bool feasible() const { return footOk() && balanceOk() && limitsOk(); }
};

// The trajectory at times t: coordinates, the contact wrench (world frame) and the ZMP.
struct IdentificationTrajectory {
  std::vector<double> t;
  Eigen::MatrixXd q, dq, ddq;      // times x nv
  Eigen::MatrixXd wrench;          // times x 6: [F; n about the world origin]
  Eigen::MatrixXd zmp;             // times x 2
  Eigen::MatrixXd stance, swing;   // times x 3: sole positions
  Eigen::MatrixXd links;           // times x 3 N: world origins of the links (for stick figures)
  Eigen::MatrixXd torque_ratio;    // times x nv: |tau_c| / tau_max (0 where unlimited)
};

// The joint torques with the sole of `stance_link` carrying the whole external wrench (docs/theory.md §10), from
// the reference RNEA's data at a state: tau - S^T X^T f_w on the 1-DOF joints between the base and the sole, tau
// elsewhere, and 0 on a free root (the contact, not the root, carries the robot). Throws for a multi-DOF joint on
// that path.
VectorXd contactJointTorques(const Model& model, int stance_link, const RneaData<double>& data);

class IdentificationProblem {
 public:
  // `threads`: workers of the sample loop (0: one per core).
  IdentificationProblem(const IdentificationScenario& scenario, int threads = 0);
  ~IdentificationProblem();  // out of line: Worker is private to the implementation
  const IdentificationScenario& scenario() const { return s_; }
  int numParameters() const { return free_rows_ * n_; }
  int threads() const { return pool_.size(); }
  const std::vector<double>& sampleTimes() const { return times_; }
  const SplineTrajectory& spline() const { return spline_; }

  Eigen::MatrixXd controlPoints(const double* x) const;
  // The posture everywhere plus smooth random offsets of the joints (amplitude and seed from the scenario).
  VectorXd initialGuess() const;
  // The states (q, dq, ddq) of the trajectory x at the optimization samples (what the regressor stacks).
  std::vector<State> sampleStates(const double* x) const;

  // Cost at x; its gradient (numParameters) into `gradient` unless null. GradientRoute::Generated needs
  // useSpecializedPass first.
  double evaluate(const double* x, double* gradient, GradientRoute route);
  // The model's generated code for GradientRoute::Generated (shared by the worker threads). Its scope must be
  // SpecializedPass::Scope::JetsAndWrench: the regressor's and the penalties' seeds read the whole light pass and
  // seed link velocities, accelerations and the wrench. Throws cmtm::Error otherwise.
  void useSpecializedPass(std::shared_ptr<const SpecializedPass> pass);
  // kappa of the last evaluation.
  double lastKappa() const { return kappa_; }
  IdentificationWeights& weights() { return w_; }

  // Hard constraints on the samples refined `refine` times (reference RNEA), kappa on the optimization samples.
  IdentificationReport constraints(const double* x, int refine = 4);
  IdentificationTrajectory trajectory(const double* x, int refine = 1);

 private:
  struct Worker;
  // A 1-DOF joint with a torque limit: its link, coordinate, motion subspace S (child frame) and whether the stance
  // sole is in its subtree (then the contact wrench passes through it).
  struct LimitedJoint {
    int link, v;
    Vector6d S;
    bool carries_contact;
    double limit;
  };
  std::vector<LimitedJoint> limited_;
  double samplePenalty(const CmtmData& data, const State& state, CostSeeds* seeds, double* direct) const;
  void fillControlPoints(const double* x, Eigen::MatrixXd& c) const;

  const IdentificationScenario& s_;
  IdentificationWeights w_;
  SplineTrajectory spline_;
  int n_, K_, free_rows_, samples_;
  int torque_rows_;  // joint-torque rows per sample (whole-body regressor), else 0
  int rows_;         // regressor rows per sample: 6 + torque_rows_
  std::vector<double> times_;
  ThreadPool pool_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::shared_ptr<const SpecializedPass> specialized_;
  Eigen::MatrixXd control_, Y_, Ybar_, G_, spline_gradient_;
  ConditionData condition_;
  int qr_blocks_ = 1;             // row blocks of the tall-skinny QR
  ExtremeSingularPairs pairs_;  // of Ybar: kappa and its gradient (conditionNumberByQr)
  VectorXd penalty_;  // per sample
  double kappa_ = 0.0;
};

}  // namespace cmtm
