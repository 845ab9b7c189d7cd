#include "cmtm/motion/motion_problem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cmtm/core/error.hpp"
#include "cmtm/motion/inverse_kinematics.hpp"

namespace cmtm {

MotionProblem::MotionProblem(const Scenario& scenario, int threads)
    : s_(scenario),
      spline_(scenario.model.nv(), scenario.control_points, scenario.horizon / (scenario.control_points - 3)),
      n_(scenario.model.nv()),
      K_(scenario.control_points),
      free_rows_(scenario.control_points - 5),
      w_(scenario.penalty),
      ws_(scenario.model, threads, static_cast<int>(std::lround(scenario.horizon / scenario.sample_period)) + 1 +
                                       static_cast<int>(scenario.numWaypoints())),
      control_(K_, n_),
      gradient_(K_, n_) {
  const int count = static_cast<int>(std::lround(s_.horizon / s_.sample_period));
  for (int i = 0; i <= count; ++i) times_.push_back(std::min(i * s_.sample_period, s_.horizon));
  running_ = static_cast<int>(times_.size());
  for (size_t v = 0; v < s_.numWaypoints(); ++v) times_.push_back(s_.waypoint(v).time);
}

void MotionProblem::fillControlPoints(const double* x, Eigen::MatrixXd& c) const {
  for (int k = 0; k < 3; ++k) c.row(k) = s_.start.transpose();
  for (int r = 0; r < free_rows_; ++r) c.row(3 + r) = Eigen::Map<const Eigen::RowVectorXd>(x + r * n_, n_);
  for (int k = K_ - 2; k < K_; ++k) c.row(k) = c.row(K_ - 3);  // the last free row is shared by three points
}

Eigen::MatrixXd MotionProblem::controlPoints(const double* x) const {
  Eigen::MatrixXd c(K_, n_);
  fillControlPoints(x, c);
  return c;
}

VectorXd MotionProblem::initialGuess() const {
  std::vector<std::pair<double, VectorXd>> keys = s_.initial_guess;
  if (s_.initial_guess_kind == Scenario::InitialGuess::Rest) keys.clear();
  if (s_.initial_guess_kind == Scenario::InitialGuess::Ik) {
    VectorXd q = s_.start;
    for (size_t v = 0; v < s_.numWaypoints(); ++v) {
      const ViaPoint& via = s_.waypoint(v);
      q = solvePositionIk(s_.model, s_.end_effector, via.position, q).q;
      keys.emplace_back(via.time, q);
    }
  }
  VectorXd x(numParameters());
  const double h = s_.horizon / (K_ - 3);
  for (int r = 0; r < free_rows_; ++r) {
    // Control point k = 3 + r peaks at t = (k - 1) h; the shared last one stands for the end of the motion.
    const double t = r + 1 == free_rows_ ? s_.horizon : std::clamp((r + 2) * h, 0.0, s_.horizon);
    VectorXd q = s_.start;
    double t0 = 0.0;
    VectorXd q0 = s_.start;
    for (const auto& [tk, qk] : keys) {  // piecewise-linear through the keyframes, held after the last
      if (t <= tk) {
        q = q0 + (t - t0) / (tk - t0) * (qk - q0);
        break;
      }
      t0 = tk, q0 = qk, q = qk;
    }
    x.segment(r * n_, n_) = q;
  }
  return x;
}

double MotionProblem::evaluate(const double* x, double* gradient, GradientRoute route) {
  fillControlPoints(x, control_);
  Eigen::MatrixXd* G = gradient ? &gradient_ : nullptr;
  double total = trajectoryCost(s_.model, spline_, control_, times_, *this, route, ws_, G);
  total += splineSmoothness(control_, spline_.horizon() / (K_ - 3), w_.smoothness, G);
  if (gradient) {
    Eigen::Map<Eigen::MatrixXd> out(gradient, n_, free_rows_);  // column r = free row r
    out = gradient_.middleRows(3, free_rows_).transpose();
    out.col(free_rows_ - 1) += (gradient_.row(K_ - 2) + gradient_.row(K_ - 1)).transpose();
  }
  return total;
}

void MotionProblem::useSpecializedPass(std::shared_ptr<const SpecializedPass> pass) {
  specialized_ = std::move(pass);
  for (auto& w : ws_.workers) w->specialized = specialized_.get();
}

// Reads data.tau, data.oXi[j].T and the end effector's frame pose only (readsPosesAndTorquesOnly), and writes the
// seeds g_tau and g_x only: what a SpecializedPass computes and reads.
double MotionProblem::evaluate(int index, double, const State&, const CmtmData& data, CostSeeds& seeds) {
  double h = 0.0;
  if (index >= running_) {  // via point or target: squared hinge on the end-effector position error
    const ViaPoint& via = s_.waypoint(static_cast<size_t>(index - running_));
    const Cmtm C = frameCmtm(data, s_.end_effector);
    const Vector3d e = C.T.p - via.position;
    const double excess = e.norm() - (1.0 - w_.via_margin) * via.tolerance;
    if (excess <= 0) return 0.0;
    const size_t link = static_cast<size_t>(s_.end_effector.link);
    seeds.g_x[link] += pointPositionSeed(data.oXi[link].T.R, s_.end_effector.offset.p, w_.via * excess * e / e.norm());
    return 0.5 * w_.via * excess * excess;
  }
  const double dt = s_.sample_period;
  h += 0.5 * w_.effort * dt * data.tau.squaredNorm();
  seeds.g_tau += (w_.effort * dt) * data.tau;
  for (int i = 0; i < n_; ++i) {
    const double excess = std::abs(data.tau[i]) - (1.0 - w_.torque_margin) * s_.torque_limit[i];
    if (!(excess > 0)) continue;  // also skips unlimited coordinates (inf)
    h += 0.5 * w_.torque_limit * excess * excess;
    seeds.g_tau[i] += w_.torque_limit * excess * (data.tau[i] < 0 ? -1.0 : 1.0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double threshold = s_.clearance + w_.clearance_margin;
  for (const LinkCapsule& c : s_.capsules) {
    const Pose3d& T = data.oXi[static_cast<size_t>(c.link)].T;
    const Vector3d pa = T.p + T.R * c.a, pb = T.p + T.R * c.b;
    for (const Obstacle& o : s_.obstacles)
      for (const Shape& shape : o.shapes) {
        if (capsuleDistanceLowerBound(pa, pb, c.radius, shape) >= threshold) continue;
        const CapsuleDistance d = capsuleDistance(pa, pb, c.radius, shape);
        const double excess = threshold - d.distance;
        if (excess <= 0) continue;
        h += 0.5 * w_.clearance * excess * excess;
        const double dh_dd = -w_.clearance * excess;
        seeds.g_x[static_cast<size_t>(c.link)] +=
            pointPositionSeed(T.R, c.a, dh_dd * d.grad_a) + pointPositionSeed(T.R, c.b, dh_dd * d.grad_b);
      }
  }
  geometry_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  return h;
}

double MotionProblem::minDistance(const CmtmData& data) const {
  double best = std::numeric_limits<double>::infinity();
  for (const LinkCapsule& c : s_.capsules) {
    const Pose3d& T = data.oXi[static_cast<size_t>(c.link)].T;
    for (const Obstacle& o : s_.obstacles)
      for (const Shape& shape : o.shapes)
        best = std::min(best, capsuleDistance(T.p + T.R * c.a, T.p + T.R * c.b, c.radius, shape).distance);
  }
  return best;
}

ConstraintReport MotionProblem::constraints(const double* x) {
  const Eigen::MatrixXd c = controlPoints(x);
  ConstraintReport r;
  r.max_abs_torque = VectorXd::Zero(n_);
  r.min_clearance = r.min_clearance_fine = std::numeric_limits<double>::infinity();
  TrajectoryData& w0 = *ws_.workers[0];
  CmtmData& data = w0.cmtm;
  const int fine = 4 * (running_ - 1);
  for (int i = 0; i <= fine; ++i) {
    const double t = s_.horizon * i / fine;
    spline_.sample(c, t, w0.state);
    computeCmtmDynamics(s_.model, w0.state, data);
    const double d = minDistance(data);
    r.min_clearance_fine = std::min(r.min_clearance_fine, d);
    if (i % 4) continue;
    r.min_clearance = std::min(r.min_clearance, d);
    r.max_abs_torque = r.max_abs_torque.cwiseMax(data.tau.cwiseAbs());
  }
  r.torque_violation = (r.max_abs_torque - s_.torque_limit).cwiseMax(0.0);
  r.torque_ok = r.torque_violation.maxCoeff() == 0.0;
  r.clearance_ok = r.min_clearance >= s_.clearance;
  for (size_t v = 0; v < s_.numWaypoints(); ++v) {
    const ViaPoint& via = s_.waypoint(v);
    spline_.sample(c, via.time, w0.state);
    computeCmtmDynamics(s_.model, w0.state, data);
    r.via_error.push_back((frameCmtm(data, s_.end_effector).T.p - via.position).norm());
    if (r.via_error.back() > via.tolerance) r.via_ok = false;
  }
  return r;
}

SampledTrajectory MotionProblem::sampled(const double* x) {
  const Eigen::MatrixXd c = controlPoints(x);
  SampledTrajectory out;
  const int S = running_;
  out.q.resize(S, n_), out.dq.resize(S, n_), out.ddq.resize(S, n_), out.tau.resize(S, n_);
  out.end_effector.resize(S, 3);
  out.min_distance.resize(S);
  TrajectoryData& w0 = *ws_.workers[0];
  CmtmData& data = w0.cmtm;
  for (int i = 0; i < S; ++i) {
    const double t = times_[static_cast<size_t>(i)];
    spline_.sample(c, t, w0.state);
    computeCmtmDynamics(s_.model, w0.state, data);
    out.t.push_back(t);
    out.q.row(i) = w0.state.q.transpose();
    out.dq.row(i) = w0.state.dq.transpose();
    out.ddq.row(i) = w0.state.ddq.transpose();
    out.tau.row(i) = data.tau.transpose();
    out.end_effector.row(i) = frameCmtm(data, s_.end_effector).T.p.transpose();
    out.min_distance[i] = minDistance(data);
    std::vector<std::pair<Vector3d, Vector3d>> caps;
    for (const LinkCapsule& cap : s_.capsules) {
      const Pose3d& T = data.oXi[static_cast<size_t>(cap.link)].T;
      caps.emplace_back(T.p + T.R * cap.a, T.p + T.R * cap.b);
    }
    out.capsules.push_back(std::move(caps));
  }
  return out;
}

}  // namespace cmtm
