// Second-order derivatives (gradient/hessian.hpp, docs/theory.md §15) against two references: forward over forward
// mode through the reference dynamics (autodiffCostHessian, exact to rounding) and second differences of the cost's
// value (FD, ~1e-5). Every cost family, every joint type and both parameterizations, fixed and floating bases.
#include <gtest/gtest.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/multibody/configuration.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::fixture;
using cmtm::test::relativeError;

namespace {

VectorXd randomDirection(int n, std::uint64_t seed) {
  Rng rng(seed);
  VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = rng.uniform(-1.0, 1.0);
  return v;
}

// x (+) t v: the configuration moved by one exponential step (the chart of the Hessian), dq and ddq additively.
State moved(const Model& model, const State& s, const VectorXd& v, double t) {
  const int nv = model.nv();
  return State{integrateConfiguration(model, s.q, t * v.head(nv)), s.dq + t * v.segment(nv, nv),
               s.ddq + t * v.tail(nv)};
}

double costValue(const Model& model, const State& s, const Cost& cost) {
  CmtmData cmtm(model);
  DgcData dgc(model);
  return dgcGradient(model, s, cost, cmtm, dgc);
}

}  // namespace

class HessianAgainstReferences : public ::testing::TestWithParam<std::string> {};

// The Hessian of every validation cost equals forward-over-forward autodiff to 1e-9; its gradient part is DGC's;
// a product with a random direction is the reference Hessian times it; u^T H v matches second differences of h.
TEST_P(HessianAgainstReferences, EveryCostFamily) {
  const Model model = loadModel(GetParam());
  const State s = randomState(model, 1501);
  const int n = 3 * model.nv();
  HessianData data(model);
  CmtmData cmtm(model);
  DgcData dgc(model);
  const VectorXd v = randomDirection(n, 1502), u = randomDirection(n, 1503);
  const std::vector<std::string> costs = validationCosts(model);
  for (const std::string& text : costs) {
    // Under the sanitizers (ten times slower) the mixed cost only: every seed kind, the same code paths.
    if (test::kSanitized && text != costs.back()) continue;
    const Cost cost = parseCost(model, text);
    const Eigen::MatrixXd ref = autodiffCostHessian(model, s, cost);
    EXPECT_LT(relativeError(ref, ref.transpose()), 1e-12) << text << ": the reference is not symmetric";
    Eigen::MatrixXd H(n, n);
    costHessian(model, s, cost, data, H);
    EXPECT_LT(relativeError(H, ref), 1e-9) << text;
    const double h = costHessianVector(model, s, cost, v, data);
    const double h_dgc = dgcGradient(model, s, cost, cmtm, dgc);
    EXPECT_NEAR(h, h_dgc, 1e-12 * std::max(1.0, std::abs(h_dgc))) << text;
    EXPECT_LT(relativeError(data.gradient, dgc.gradient), 1e-12) << text;
    EXPECT_LT(relativeError(data.hessian_vector, ref * v), 1e-9) << text;
    // Second differences of the value along u and v, each point one exponential step x (+) t (+-u +-v) from x (two
    // steps in turn would measure the moving frame): step 1e-4, truncation ~1e-8 h''', rounding ~1e-16 h / 1e-8.
    const double t = 1e-4;
    const double fd = (costValue(model, moved(model, s, u + v, t), cost) - costValue(model, moved(model, s, u - v, t), cost) -
                       costValue(model, moved(model, s, v - u, t), cost) + costValue(model, moved(model, s, u + v, -t), cost)) /
                      (4 * t * t);
    const double uHv = u.dot(data.hessian_vector);
    EXPECT_NEAR(uHv, fd, 1e-4 * std::max(1.0, std::abs(uHv))) << text;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, HessianAgainstReferences,
                         ::testing::Values("serial:7", "tree:12", "tree:12:tangent", "spherical:5", "spherical:5:tangent",
                                           "humanoid", "humanoid:tangent", fixture("serial_arm.urdf"),
                                           fixture("floating_quadruped.urdf")),
                         [](const auto& info) { return test::paramName(info.param); });

class TorqueHessianAgainstReferences : public ::testing::TestWithParam<std::string> {};

// The contracted Hessian of lambda^T tau equals the reference; its ddq-ddq and dq-ddq blocks are exactly zero and
// its q-ddq block is lambda^T dM/dq (checked through the reference, which does not use the structure).
TEST_P(TorqueHessianAgainstReferences, ContractedHessian) {
  const Model model = loadModel(GetParam());
  const int nv = model.nv(), n = 3 * nv;
  HessianData data(model);
  for (std::uint64_t seed : {1511u, 1512u}) {
    const State s = randomState(model, seed);
    const VectorXd lambda = randomDirection(nv, seed + 100);
    const Eigen::MatrixXd ref = autodiffTorqueHessian(model, s, lambda);
    Eigen::MatrixXd H(n, n);
    torqueHessian(model, s, lambda, data, H);
    EXPECT_LT(relativeError(H, ref), 1e-9);
    EXPECT_EQ(H.bottomRightCorner(nv, nv).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(H.block(nv, 2 * nv, nv, nv).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(H, H.transpose());
    const VectorXd v = randomDirection(n, seed + 200);
    const double value = torqueHessianVector(model, s, lambda, v, data);
    RneaData<double> ws(model);
    EXPECT_NEAR(value, lambda.dot(inverseDynamics(model, s, ws)), 1e-12 * std::max(1.0, std::abs(value)));
    EXPECT_LT(relativeError(data.hessian_vector, ref * v), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, TorqueHessianAgainstReferences, ::testing::ValuesIn(test::allModelSpecs()),
                         [](const auto& info) { return test::paramName(info.param); });

// Why the chart term of the tangent joints is there (docs/theory.md §15): differences of DGC's gradient along
// q (+) t v differentiate it in a frame that moves with q, and miss H v by 1/2 v x* g at those joints. This control
// fails if the term is dropped from the product or if the reference stopped seeing it.
TEST(Hessian, TangentJointsNeedTheChartTerm) {
  const Model model = loadModel("spherical:5:tangent");
  const State s = randomState(model, 1521);
  const int n = 3 * model.nv();
  const Cost cost = parseCost(model, "torque");
  const VectorXd v = randomDirection(n, 1522);
  HessianData data(model);
  costHessianVector(model, s, cost, v, data);
  CmtmData cmtm(model);
  DgcData dgc(model);
  const double t = 1e-5;
  dgcGradient(model, moved(model, s, v, t), cost, cmtm, dgc);
  const VectorXd plus = dgc.gradient;
  dgcGradient(model, moved(model, s, v, -t), cost, cmtm, dgc);
  const VectorXd moving = (plus - dgc.gradient) / (2 * t);
  EXPECT_GT(relativeError(moving, data.hessian_vector), 1e-3);
  const Eigen::MatrixXd ref = autodiffCostHessian(model, s, cost);
  EXPECT_GT(relativeError(moving, ref * v), 1e-3);
  EXPECT_LT(relativeError(data.hessian_vector, ref * v), 1e-9);
}

TEST(Hessian, RefusesBadInput) {
  const Model model = loadModel("humanoid");
  const Model other = loadModel("serial:7");
  const State s = randomState(model, 1531);
  const int n = 3 * model.nv();
  HessianData data(model);
  const Cost cost = parseCost(model, "torque");
  EXPECT_THROW(costHessianVector(model, s, cost, VectorXd::Zero(n - 1), data), Error);
  VectorXd bad = VectorXd::Zero(n);
  bad[3] = std::nan("");
  EXPECT_THROW(costHessianVector(model, s, cost, bad, data), Error);
  EXPECT_THROW(costHessianVector(model, s, parseCost(other, "torque"), VectorXd::Zero(n), data), Error);
  EXPECT_THROW(torqueHessianVector(model, s, VectorXd::Zero(model.nv() + 1), VectorXd::Zero(n), data), Error);
  Eigen::MatrixXd wrong(n, n - 1);
  EXPECT_THROW(costHessian(model, s, cost, data, wrong), Error);
  HessianData foreign(other);
  EXPECT_THROW(costHessianVector(model, s, cost, VectorXd::Zero(n), foreign), Error);
}

// Same inputs, same bits.
TEST(Hessian, Deterministic) {
  const Model model = loadModel("humanoid:tangent");
  const State s = randomState(model, 1541);
  const Cost cost = parseCost(model, validationCosts(model).back());
  const VectorXd v = randomDirection(3 * model.nv(), 1542);
  HessianData data(model);
  costHessianVector(model, s, cost, v, data);
  const VectorXd first = data.hessian_vector;
  costHessianVector(model, s, cost, VectorXd::Ones(3 * model.nv()), data);
  costHessianVector(model, s, cost, v, data);
  EXPECT_EQ(first, data.hessian_vector);
}
