#include "cmtm/motion/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/gradient/jacobian_route.hpp"

namespace cmtm {

SplineTrajectory::SplineTrajectory(int coordinates, int control_points, double knot_spacing)
    : n_(coordinates), K_(control_points), h_(knot_spacing) {
  if (coordinates < 1) throw Error("spline: need at least one coordinate");
  if (control_points < 4) throw Error("spline: a cubic B-spline needs at least 4 control points");
  if (!(knot_spacing > 0) || !std::isfinite(knot_spacing)) throw Error("spline: knot spacing must be positive");
}

void SplineTrajectory::basis(double t, int& first, double B[4], double dB[4], double ddB[4]) const {
  const double x = std::clamp(t, 0.0, horizon()) / h_;
  const int s = std::min(static_cast<int>(std::floor(x)), K_ - 4);
  const double u = x - s, v = 1.0 - u;
  first = s;
  // Uniform cubic B-spline segment in u in [0, 1]; derivatives in t carry 1/h and 1/h^2.
  B[0] = v * v * v / 6;
  B[1] = (3 * u * u * u - 6 * u * u + 4) / 6;
  B[2] = (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6;
  B[3] = u * u * u / 6;
  const double ih = 1.0 / h_, ih2 = ih * ih;
  dB[0] = -v * v / 2 * ih;
  dB[1] = (3 * u * u - 4 * u) / 2 * ih;
  dB[2] = (-3 * u * u + 2 * u + 1) / 2 * ih;
  dB[3] = u * u / 2 * ih;
  ddB[0] = v * ih2;
  ddB[1] = (3 * u - 2) * ih2;
  ddB[2] = (-3 * u + 1) * ih2;
  ddB[3] = u * ih2;
}

State SplineTrajectory::sample(const Eigen::MatrixXd& control, double t) const {
  State s{VectorXd::Zero(n_), VectorXd::Zero(n_), VectorXd::Zero(n_)};
  sample(control, t, s);
  return s;
}

void SplineTrajectory::sample(const Eigen::MatrixXd& control, double t, State& s) const {
  if (control.rows() != K_ || control.cols() != n_)
    throw Error("spline: control points must be " + std::to_string(K_) + " x " + std::to_string(n_));
  int first = 0;
  double B[4], dB[4], ddB[4];
  basis(t, first, B, dB, ddB);
  s.q.setZero();
  s.dq.setZero();
  s.ddq.setZero();
  for (int k = 0; k < 4; ++k) {
    s.q.noalias() += B[k] * control.row(first + k).transpose();
    s.dq.noalias() += dB[k] * control.row(first + k).transpose();
    s.ddq.noalias() += ddB[k] * control.row(first + k).transpose();
  }
}

void SplineTrajectory::accumulateGradient(double t, const VectorXd& g, Eigen::MatrixXd& gradient) const {
  int first = 0;
  double B[4], dB[4], ddB[4];
  basis(t, first, B, dB, ddB);
  for (int k = 0; k < 4; ++k)
    gradient.row(first + k).noalias() +=
        (B[k] * g.head(n_) + dB[k] * g.segment(n_, n_) + ddB[k] * g.tail(n_)).transpose();
}


TrajectoryData::TrajectoryData(const Model& model)
    : GradientData(model), state{VectorXd::Zero(model.nv()), VectorXd::Zero(model.nv()), VectorXd::Zero(model.nv())} {}

double splineSmoothness(const Eigen::MatrixXd& c, double knot_spacing, double weight, Eigen::MatrixXd* gradient) {
  const double scale = weight / (knot_spacing * knot_spacing * knot_spacing);
  double total = 0.0;
  for (int k = 1; k + 1 < c.rows(); ++k) {
    const auto d = c.row(k + 1) - 2 * c.row(k) + c.row(k - 1);  // an expression: no temporary vector
    total += 0.5 * scale * d.squaredNorm();
    if (gradient) {
      gradient->row(k + 1) += scale * d;
      gradient->row(k) -= 2 * scale * d;
      gradient->row(k - 1) += scale * d;
    }
  }
  return total;
}

namespace {

void checkTrajectory(const Model& model, const SplineTrajectory& spline, const SampleCost& cost, GradientRoute route) {
  if (route == GradientRoute::Generated && !cost.readsPosesAndTorquesOnly())
    throw Error("trajectory: the generated gradient route serves costs of torques and link poses only");
  if (model.nq() != model.nv())
    throw Error("trajectory: model '" + model.name() + "' has quaternion joints; spline rotation vectors (:coord)");
  if (spline.coordinates() != model.nv()) throw Error("trajectory: spline and model sizes differ");
}

// One sample: the CMTM pass (light for DGC or without a gradient, full for the Jacobian route), the cost and its
// seeds, and with `gradient` its partials w.r.t. (q, dq, ddq), returned (in ws.dgc or ws.route).
const VectorXd* sampleStep(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control, double t,
                           int index, SampleCost& cost, GradientRoute route, bool gradient, TrajectoryData& ws,
                           double& value) {
  spline.sample(control, t, ws.state);
  CostSeeds& seeds = preparePass(model, ws.state, route, ws, gradient);
  value = cost.evaluate(index, t, ws.state, ws.cmtm, seeds);
  if (!gradient) return nullptr;
  return &gradientFromSeeds(model, ws.state, route, ws);
}

}  // namespace

double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, SampleCost& cost, GradientRoute route,
                      TrajectoryData& ws, Eigen::MatrixXd* gradient) {
  checkTrajectory(model, spline, cost, route);
  if (gradient) {
    gradient->resize(spline.controlPoints(), model.nv());
    gradient->setZero();
  }
  double total = 0.0;
  for (size_t i = 0; i < times.size(); ++i) {
    double value = 0.0;
    const VectorXd* g = sampleStep(model, spline, control, times[i], static_cast<int>(i), cost, route, gradient, ws, value);
    total += value;
    if (g) spline.accumulateGradient(times[i], *g, *gradient);
  }
  return total;
}

ParallelTrajectoryData::ParallelTrajectoryData(const Model& model, int threads, int samples)
    : pool(threads), values(samples), partials(3 * model.nv(), samples), g(3 * model.nv()) {
  for (int w = 0; w < pool.size(); ++w) workers.push_back(std::make_unique<TrajectoryData>(model));
}

double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, SampleCost& cost, GradientRoute route,
                      ParallelTrajectoryData& ws, Eigen::MatrixXd* gradient) {
  checkTrajectory(model, spline, cost, route);
  const int samples = static_cast<int>(times.size());
  if (ws.values.size() != samples) throw Error("trajectory: workspace sized for another sample count");
  ws.pool.parallelFor(samples, [&](int i, int worker) {
    const VectorXd* g = sampleStep(model, spline, control, times[static_cast<size_t>(i)], i, cost, route, gradient,
                                   *ws.workers[static_cast<size_t>(worker)], ws.values[i]);
    if (g) ws.partials.col(i) = *g;
  });
  double total = 0.0;
  if (gradient) {
    gradient->resize(spline.controlPoints(), model.nv());
    gradient->setZero();
  }
  for (int i = 0; i < samples; ++i) {  // in sample order, as the serial loop
    total += ws.values[i];
    if (!gradient) continue;
    ws.g = ws.partials.col(i);
    spline.accumulateGradient(times[static_cast<size_t>(i)], ws.g, *gradient);
  }
  return total;
}

namespace {
struct SameCostEverySample : SampleCost {
  SameCostEverySample(const Model& m, const Cost& c) : model(m), cost(c) {}
  double evaluate(int, double, const State&, const CmtmData& data, CostSeeds& seeds) override {
    return evaluateCost(model, data, cost, seeds);
  }
  const Model& model;
  const Cost& cost;
};
}  // namespace

double trajectoryCost(const Model& model, const SplineTrajectory& spline, const Eigen::MatrixXd& control,
                      const std::vector<double>& times, const Cost& cost, GradientRoute route,
                      TrajectoryData& ws, Eigen::MatrixXd* gradient) {
  SameCostEverySample sample_cost(model, cost);
  return trajectoryCost(model, spline, control, times, sample_cost, route, ws, gradient);
}

}  // namespace cmtm
