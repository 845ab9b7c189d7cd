// Trajectory layer: B-spline derivatives vs finite differences in time, and the trajectory-cost gradient w.r.t.
// the control points by DGC vs the Jacobian route vs finite differences of the cost.
#include <gtest/gtest.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/motion/trajectory.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

Eigen::MatrixXd randomControl(int K, int n, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd c(K, n);
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < n; ++i) c(k, i) = rng.uniform(-0.8, 0.8);
  return c;
}

}  // namespace

TEST(Spline, DerivativesMatchFiniteDifferencesInTime) {
  const SplineTrajectory spline(3, 9, 0.1);
  const Eigen::MatrixXd c = randomControl(9, 3, 1);
  const double h = 1e-6;
  // Away from the knots (multiples of 0.1), where the third derivative jumps and central differences of dq lose O(h).
  for (double t : {0.013, 0.1037, 0.25, 0.31, 0.55}) {
    const State s = spline.sample(c, t), p = spline.sample(c, t + h), m = spline.sample(c, t - h);
    EXPECT_LT(relativeError(s.dq, (p.q - m.q) / (2 * h)), 1e-8) << t;
    EXPECT_LT(relativeError(s.ddq, (p.dq - m.dq) / (2 * h)), 1e-7) << t;
  }
  // Partition of unity: a constant control polygon gives a constant trajectory.
  const State flat = spline.sample(Eigen::MatrixXd::Constant(9, 3, 0.7), 0.37);
  EXPECT_LT((flat.q.array() - 0.7).abs().maxCoeff(), 1e-15);
  EXPECT_LT(flat.dq.cwiseAbs().maxCoeff(), 1e-12);
}

class TrajectoryGradient : public ::testing::TestWithParam<std::string> {};

TEST_P(TrajectoryGradient, DgcEqualsJacobianRouteAndFiniteDifferences) {
  const Model model = loadModel(GetParam());
  const int K = 7, n = model.nv();
  const SplineTrajectory spline(n, K, 0.1);
  std::vector<double> times;
  for (int i = 0; i <= 12; ++i) times.push_back(spline.horizon() * i / 12.0);
  const Link& last = model.link(model.numLinks() - 1);
  const Cost cost = parseCost(model, "torque*0.01,position:" + last.name + ":0.1,0.2,0.3,velocity:" + last.name +
                                         ":0,0,0,0,0,0*0.1");
  const Eigen::MatrixXd c = randomControl(K, n, 2);
  TrajectoryData ws(model);
  Eigen::MatrixXd g_dgc, g_route;
  const double h = trajectoryCost(model, spline, c, times, cost, GradientRoute::Dgc, ws, &g_dgc);
  const double h2 = trajectoryCost(model, spline, c, times, cost, GradientRoute::Jacobian, ws, &g_route);
  EXPECT_NEAR(h, h2, 1e-12 * std::abs(h));
  EXPECT_LT(relativeError(g_dgc, g_route), 1e-10);
  Eigen::MatrixXd fd(K, n);
  const double e = 1e-6;
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < n; ++i) {
      Eigen::MatrixXd cp = c, cm = c;
      cp(k, i) += e;
      cm(k, i) -= e;
      fd(k, i) = (trajectoryCost(model, spline, cp, times, cost, GradientRoute::Dgc, ws, nullptr) -
                  trajectoryCost(model, spline, cm, times, cost, GradientRoute::Dgc, ws, nullptr)) / (2 * e);
    }
  EXPECT_LT(relativeError(g_dgc, fd), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Models, TrajectoryGradient, ::testing::Values("serial:4", "spherical:3", "tree:6"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(TrajectoryGradient, RejectsQuaternionJoints) {
  const Model model = loadModel("spherical:2:tangent");
  const SplineTrajectory spline(model.nv(), 5, 0.1);
  TrajectoryData ws(model);
  Eigen::MatrixXd g;
  EXPECT_THROW(trajectoryCost(model, spline, Eigen::MatrixXd::Zero(5, model.nv()), {0.0}, parseCost(model, "torque"),
                              GradientRoute::Dgc, ws, &g),
               Error);
}
