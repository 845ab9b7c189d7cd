#include "cmtm/motion/motion_problem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cmtm/core/error.hpp"
#include "cmtm/motion/inverse_kinematics.hpp"
#include "gradient/second_order_pass.hpp"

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
      gradient_(K_, n_),
      direction_(K_, n_),
      hessian_control_(K_, n_) {
  const int count = static_cast<int>(std::lround(s_.horizon / s_.sample_period));
  for (int i = 0; i <= count; ++i) times_.push_back(std::min(i * s_.sample_period, s_.horizon));
  running_ = static_cast<int>(times_.size());
  for (size_t v = 0; v < s_.numWaypoints(); ++v) times_.push_back(s_.waypoint(v).time);
  hessian_partials_.resize(3 * n_, static_cast<Eigen::Index>(times_.size()));
}

void MotionProblem::fillControlPoints(const double* x, Eigen::MatrixXd& c, bool direction) const {
  for (int k = 0; k < 3; ++k) {  // held at the start; a direction does not move them
    if (direction)
      c.row(k).setZero();
    else
      c.row(k) = s_.start.transpose();
  }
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
  if (gradient) reduceToFree(gradient_, gradient);
  return total;
}

void MotionProblem::reduceToFree(const Eigen::MatrixXd& per_control_point, double* out) const {
  Eigen::Map<Eigen::MatrixXd> free(out, n_, free_rows_);  // column r = free row r
  free = per_control_point.middleRows(3, free_rows_).transpose();
  free.col(free_rows_ - 1) += (per_control_point.row(K_ - 2) + per_control_point.row(K_ - 1)).transpose();
}

void MotionProblem::useSpecializedPass(std::shared_ptr<const SpecializedPass> pass) {
  specialized_ = std::move(pass);
  for (auto& w : ws_.workers) w->specialized = specialized_.get();
}

namespace {

// The capsule distance and its gradient w.r.t. the segment's end points on doubles, and on duals (the tangents from
// capsuleDistanceTangent along the end points' tangents): what the sample terms below need of geometry.hpp.
template <class S>
struct DistanceOn {
  S distance;
  Vec3<S> grad_a, grad_b;
};
DistanceOn<double> distanceOn(const Vector3d& a, const Vector3d& b, double radius, const Shape& shape) {
  const CapsuleDistance d = capsuleDistance(a, b, radius, shape);
  return {d.distance, d.grad_a, d.grad_b};
}
DistanceOn<Dual<double>> distanceOn(const Vec3<Dual<double>>& a, const Vec3<Dual<double>>& b, double radius,
                                    const Shape& shape) {
  const auto value = [](const Vec3<Dual<double>>& x) { return Vector3d(x[0].a, x[1].a, x[2].a); };
  const auto tangent = [](const Vec3<Dual<double>>& x) { return Vector3d(x[0].e, x[1].e, x[2].e); };
  const CapsuleDistance d = capsuleDistance(value(a), value(b), radius, shape);
  const CapsuleDistanceTangent t = capsuleDistanceTangent(value(a), value(b), shape, d, tangent(a), tangent(b));
  DistanceOn<Dual<double>> r;
  r.distance = Dual<double>(d.distance, t.distance);
  for (int k = 0; k < 3; ++k) {
    r.grad_a[k] = Dual<double>(d.grad_a[k], t.grad_a[k]);
    r.grad_b[k] = Dual<double>(d.grad_b[k], t.grad_b[k]);
  }
  return r;
}

// The sample cost of motion_problem.hpp on any scalar: doubles for the cost and its DGC seeds, duals for the
// Hessian-vector product (the same expressions, so that the second derivatives are those of the cost minimized).
// Reads the torques and the links' world poses `pose(j)` only; adds to the seeds of the torques and the link poses
// only (readsPosesAndTorquesOnly).
template <class S, class PoseOf>
S sampleTerms(const Scenario& s, const PenaltySettings& w, int index, int running, const VecX<S>& tau,
              const PoseOf& pose, VecX<S>& g_tau, std::vector<Vec6<S>>& g_x) {
  using std::sqrt;
  S h(0.0);
  if (index >= running) {  // via point or target: squared hinge on the end-effector position error
    const ViaPoint& via = s.waypoint(static_cast<size_t>(index - running));
    const size_t link = static_cast<size_t>(s.end_effector.link);
    const Pose<S>& T = pose(link);
    const Vec3<S> e = T.p + T.R * s.end_effector.offset.p.cast<S>() - via.position.cast<S>();
    const S distance = sqrt(e.squaredNorm());
    const S excess = distance - S((1.0 - w.via_margin) * via.tolerance);
    if (excess <= S(0.0)) return h;
    g_x[link] += pointPositionSeed<S>(T.R, s.end_effector.offset.p, (S(w.via) * excess / distance) * e);
    return S(0.5 * w.via) * excess * excess;
  }
  const int n = static_cast<int>(tau.size());
  const double dt = s.sample_period;
  h += S(0.5 * w.effort * dt) * tau.squaredNorm();
  g_tau += S(w.effort * dt) * tau;
  for (int i = 0; i < n; ++i) {
    const S excess = (tau[i] < S(0.0) ? -tau[i] : tau[i]) - S((1.0 - w.torque_margin) * s.torque_limit[i]);
    if (!(excess > S(0.0))) continue;  // also skips unlimited coordinates (inf)
    h += S(0.5 * w.torque_limit) * excess * excess;
    g_tau[i] += S(w.torque_limit) * excess * S(tau[i] < S(0.0) ? -1.0 : 1.0);
  }
  const double threshold = s.clearance + w.clearance_margin;
  for (const LinkCapsule& c : s.capsules) {
    const size_t link = static_cast<size_t>(c.link);
    const Pose<S>& T = pose(link);
    const Vec3<S> pa = T.p + T.R * c.a.cast<S>(), pb = T.p + T.R * c.b.cast<S>();
    for (const Obstacle& o : s.obstacles)
      for (const Shape& shape : o.shapes) {
        const Vector3d va(valueOf(pa[0]), valueOf(pa[1]), valueOf(pa[2]));
        const Vector3d vb(valueOf(pb[0]), valueOf(pb[1]), valueOf(pb[2]));
        if (capsuleDistanceLowerBound(va, vb, c.radius, shape) >= threshold) continue;
        const DistanceOn<S> d = distanceOn(pa, pb, c.radius, shape);
        const S excess = S(threshold) - d.distance;
        if (excess <= S(0.0)) continue;
        h += S(0.5 * w.clearance) * excess * excess;
        const S dh_dd = -S(w.clearance) * excess;
        g_x[link] += pointPositionSeed<S>(T.R, c.a, dh_dd * d.grad_a) + pointPositionSeed<S>(T.R, c.b, dh_dd * d.grad_b);
      }
  }
  return h;
}

}  // namespace

// Reads data.tau, data.oXi[j].T and the end effector's frame pose only (readsPosesAndTorquesOnly), and writes the
// seeds g_tau and g_x only: what a SpecializedPass computes and reads.
double MotionProblem::evaluate(int index, double, const State&, const CmtmData& data, CostSeeds& seeds) {
  const auto t0 = std::chrono::steady_clock::now();
  const double h = sampleTerms<double>(s_, w_, index, running_, data.tau,
                                       [&](size_t j) -> const Pose3d& { return data.oXi[j].T; }, seeds.g_tau, seeds.g_x);
  geometry_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  return h;
}

// The sample cost at one sample on the dual light pass, for sampleCostHessianVector.
struct MotionProblem::DualSample : DualSampleCost {
  const MotionProblem& problem;
  int index = 0;
  explicit DualSample(const MotionProblem& p) : problem(p) {}
  Dual<double> operator()(const RneaData<Dual<double>>& ws, Seeds<Dual<double>>& seeds) const override {
    return sampleTerms<Dual<double>>(problem.s_, problem.w_, index, problem.running_, ws.tau,
                                     [&](size_t j) -> const Pose<Dual<double>>& { return ws.oMi[j]; }, seeds.lambda,
                                     seeds.gx);
  }
};

// One worker's buffers of hessianVector: its second-order pass, the sample's state and direction.
struct MotionProblem::HessianWorker {
  HessianWorker(const MotionProblem& p, int n)
      : data(p.s_.model), sample(p), state{VectorXd::Zero(n), VectorXd::Zero(n), VectorXd::Zero(n)},
        direction_state(state), direction(3 * n) {}
  HessianData data;
  DualSample sample;
  State state, direction_state;
  VectorXd direction;
};

MotionProblem::~MotionProblem() = default;

double MotionProblem::hessianVector(const double* x, const double* v, double* gradient, double* hessian_vector) {
  fillControlPoints(x, control_);
  fillControlPoints(v, direction_, true);
  if (hessian_workers_.empty())
    for (int w = 0; w < ws_.pool.size(); ++w) hessian_workers_.push_back(std::make_unique<HessianWorker>(*this, n_));
  const int samples = static_cast<int>(times_.size());
  // Per sample on the pool (the spline is linear in the control points: the sample's direction is the spline of the
  // direction's), then reduced in sample order: 1 and N threads give bitwise the same result.
  ws_.pool.parallelFor(samples, [&](int i, int worker) {
    HessianWorker& w = *hessian_workers_[static_cast<size_t>(worker)];
    const double t = times_[static_cast<size_t>(i)];
    spline_.sample(control_, t, w.state);
    spline_.sample(direction_, t, w.direction_state);
    w.direction << w.direction_state.q, w.direction_state.dq, w.direction_state.ddq;
    w.sample.index = i;
    ws_.values[i] = sampleCostHessianVector(s_.model, w.state, w.sample, w.direction, w.data);
    ws_.partials.col(i) = w.data.gradient;
    hessian_partials_.col(i) = w.data.hessian_vector;
  });
  gradient_.setZero();
  hessian_control_.setZero();
  double total = 0.0;
  for (int i = 0; i < samples; ++i) {
    const double t = times_[static_cast<size_t>(i)];
    total += ws_.values[i];
    ws_.g = ws_.partials.col(i);
    spline_.accumulateGradient(t, ws_.g, gradient_);
    ws_.g = hessian_partials_.col(i);
    spline_.accumulateGradient(t, ws_.g, hessian_control_);
  }
  // The smoothness is quadratic in the control points: its gradient at the direction is its Hessian times it.
  const double h = spline_.horizon() / (K_ - 3);
  total += splineSmoothness(control_, h, w_.smoothness, &gradient_);
  splineSmoothness(direction_, h, w_.smoothness, &hessian_control_);
  if (gradient) reduceToFree(gradient_, gradient);
  reduceToFree(hessian_control_, hessian_vector);
  return total;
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
