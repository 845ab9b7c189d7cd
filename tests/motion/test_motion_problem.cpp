// Motion optimization end to end: the penalized trajectory cost's gradient (DGC and Jacobian routes) against
// finite differences with every penalty family active, the scenario loader's errors, position IK, and a small
// scenario that must converge to a motion meeting every constraint (the pipeline check, not a timing test).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/motion/inverse_kinematics.hpp"
#include "io/json_read.hpp"
#include "cmtm/motion/motion_optimizer.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::fixture;
using nlohmann::json;

namespace {

Scenario smallScenario() { return loadScenario(fixture("scenarios/small-arm.json")); }

json smallJson() { return json_read::parseFile(fixture("scenarios/small-arm.json"), "scenario"); }

}  // namespace

TEST(MotionProblem, GradientMatchesFiniteDifferencesWithEveryPenaltyActive) {
  const Scenario s = smallScenario();
  MotionProblem p(s);
  const VectorXd x = p.initialGuess();
  // The initial guess collides, exceeds the torque limits and (with a tighter tolerance) misses the via points.
  const ConstraintReport c = p.constraints(x.data());
  ASSERT_LT(c.min_clearance, 0.0);
  ASSERT_FALSE(c.torque_ok);
  p.weights().via_margin = 0.99;  // so that the via/target hinges are active too
  p.weights().smoothness = 1e-3;
  VectorXd g_dgc(p.numParameters()), g_jac(p.numParameters());
  const double h = p.evaluate(x.data(), g_dgc.data(), GradientRoute::Dgc);
  const double h2 = p.evaluate(x.data(), g_jac.data(), GradientRoute::Jacobian);
  EXPECT_NEAR(h, h2, 1e-12 * h);
  EXPECT_LT(test::relativeError(g_dgc, g_jac), 1e-10);
  VectorXd fd(p.numParameters());
  const double e = 1e-6;
  for (int i = 0; i < p.numParameters(); ++i) {
    VectorXd xp = x, xm = x;
    xp[i] += e;
    xm[i] -= e;
    fd[i] = (p.evaluate(xp.data(), nullptr, GradientRoute::Dgc) - p.evaluate(xm.data(), nullptr, GradientRoute::Dgc)) / (2 * e);
  }
  EXPECT_LT(test::relativeError(g_dgc, fd), 1e-6);
}

// The Hessian-vector product of the whole penalized cost against central differences of its DGC gradient along the
// direction (an independent path: the first-order passes and the golden-section distances re-run at x +- e v), with
// every penalty family active at the initial guess (collisions, torque limits, via points); and its gradient part
// against DGC's. Without the clearance terms the product is exact to 1e-8 (the rest is smooth between the hinges'
// switches); with them the differences carry the golden-section search's noise (s to about 1e-8, so the gradient's
// noise over e = 1e-5 is about 1e-5 of the product, measured 4e-6; e = 1e-4 already crosses hinge switches, 3e-2).
// The control: the product without the clearance terms differs from the full one by more than 1 %.
TEST(MotionProblem, HessianVectorMatchesDifferencesOfTheGradient) {
  const Scenario s = smallScenario();
  Rng rng(31);
  const auto differences = [](MotionProblem& p, const VectorXd& x, const VectorXd& v, double e) {
    VectorXd gp(p.numParameters()), gm(p.numParameters());
    const VectorXd xp = x + e * v, xm = x - e * v;
    p.evaluate(xp.data(), gp.data(), GradientRoute::Dgc);
    p.evaluate(xm.data(), gm.data(), GradientRoute::Dgc);
    return VectorXd((gp - gm) / (2 * e));
  };
  for (const double clearance : {s.penalty.clearance, 0.0}) {
    MotionProblem p(s);
    p.weights().via_margin = 0.99;
    p.weights().smoothness = 1e-3;
    p.weights().clearance = clearance;
    const VectorXd x = p.initialGuess();
    const int n = p.numParameters();
    VectorXd g(n), g_dgc(n), hv(n);
    p.evaluate(x.data(), g_dgc.data(), GradientRoute::Dgc);
    for (int trial = 0; trial < 3; ++trial) {
      VectorXd v(n);
      for (int i = 0; i < n; ++i) v[i] = rng.uniform(-1, 1);
      const double h = p.hessianVector(x.data(), v.data(), g.data(), hv.data());
      EXPECT_NEAR(h, p.evaluate(x.data(), nullptr, GradientRoute::Dgc), 1e-12 * std::abs(h));
      EXPECT_LT(test::relativeError(g, g_dgc), 1e-12);
      if (clearance > 0) {
        EXPECT_LT(test::relativeError(hv, differences(p, x, v, 1e-5)), 1e-4) << "trial " << trial;
        MotionProblem blind(s);
        blind.weights() = p.weights();
        blind.weights().clearance = 0.0;
        VectorXd hv_blind(n);
        blind.hessianVector(x.data(), v.data(), nullptr, hv_blind.data());
        EXPECT_GT(test::relativeError(hv_blind, hv), 1e-2) << "trial " << trial;
      } else {
        EXPECT_LT(test::relativeError(hv, differences(p, x, v, 1e-6)), 1e-8) << "no clearance, trial " << trial;
      }
    }
    // Bad input: a non-finite direction is refused.
    VectorXd bad = VectorXd::Zero(n);
    bad[0] = std::nan("");
    EXPECT_THROW(p.hessianVector(x.data(), bad.data(), nullptr, hv.data()), Error);
  }
}

TEST(MotionProblem, ThreadsGiveBitwiseTheSerialCostAndGradient) {
  const Scenario s = smallScenario();
  MotionProblem one(s, 1), three(s, 3);
  const VectorXd x = one.initialGuess();
  for (GradientRoute route : {GradientRoute::Dgc, GradientRoute::Jacobian}) {
    VectorXd g1(one.numParameters()), g3(three.numParameters());
    const double h1 = one.evaluate(x.data(), g1.data(), route), h3 = three.evaluate(x.data(), g3.data(), route);
    EXPECT_EQ(h1, h3);
    EXPECT_TRUE(std::equal(g1.data(), g1.data() + g1.size(), g3.data())) << toString(route);
  }
  EXPECT_EQ(three.threads(), 3);
  // The Hessian-vector product too (per-sample results reduced in sample order).
  const int n = one.numParameters();
  VectorXd v(n), hv1(n), hv3(n), g1(n), g3(n);
  for (int i = 0; i < n; ++i) v[i] = std::sin(0.7 * i);
  for (int call = 0; call < 2; ++call) {  // the second call reuses the workers' buffers
    EXPECT_EQ(one.hessianVector(x.data(), v.data(), g1.data(), hv1.data()),
              three.hessianVector(x.data(), v.data(), g3.data(), hv3.data()));
    EXPECT_TRUE(std::equal(hv1.data(), hv1.data() + n, hv3.data())) << "call " << call;
    EXPECT_TRUE(std::equal(g1.data(), g1.data() + n, g3.data())) << "call " << call;
  }
}

TEST(MotionProblem, StartsAndEndsAtRest) {
  const Scenario s = smallScenario();
  MotionProblem p(s);
  const SampledTrajectory t = p.sampled(p.initialGuess().data());
  EXPECT_LT((t.q.row(0).transpose() - s.start).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::Index last = t.q.rows() - 1;
  for (const Eigen::MatrixXd* m : {&t.dq, &t.ddq}) {
    EXPECT_LT(m->row(0).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(m->row(last).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(MotionOptimizer, SmallScenarioConvergesToAFeasibleMotion) {
  const Scenario s = smallScenario();
  MotionProblem p(s);
  const VectorXd x0 = p.initialGuess();
  ASSERT_FALSE(p.constraints(x0.data()).feasible());
  MotionOptimizerOptions o;
  const MotionOptimizerResult r = optimizeMotion(p, x0, o);
  EXPECT_TRUE(r.constraints.feasible()) << "torque violation " << r.constraints.torque_violation.maxCoeff()
                                        << ", clearance " << r.constraints.min_clearance;
  EXPECT_GE(r.constraints.min_clearance_fine, 0.0);
  EXPECT_LT(r.final_cost, r.initial_cost);
  for (size_t v = 0; v < r.constraints.via_error.size(); ++v) EXPECT_LE(r.constraints.via_error[v], 0.01) << v;
  // Independent re-check of the result from its sampled trajectory (not the optimizer's own report).
  const SampledTrajectory t = p.sampled(r.x.data());
  for (int i = 0; i < t.tau.cols(); ++i) EXPECT_LE(t.tau.col(i).cwiseAbs().maxCoeff(), s.torque_limit[i]) << i;
  EXPECT_GE(t.min_distance.minCoeff(), 0.0);
}

TEST(InverseKinematics, ReachesAReachablePoint) {
  const Model m = loadModel("spherical:3");
  const Frame f = m.frame("tool");
  const IkResult r = solvePositionIk(m, f, Vector3d(0.3, 0.4, 0.5), VectorXd::Constant(9, 0.1));
  EXPECT_LT(r.error, 1e-5);
}

TEST(Scenario, LoadsTheShippedScenarios) {
  const Scenario s = loadScenario(fixture("scenarios/spherical-arm.json"));
  EXPECT_EQ(s.model.nv(), 15);
  EXPECT_EQ(s.control_points, 24);
  EXPECT_EQ(s.model.gravity().norm(), 0.0);
  EXPECT_EQ(s.capsules.size(), 5u);
  EXPECT_EQ(MotionProblem(s).sampleTimes().size(), 401u + s.via_points.size() + 1);
}

TEST(Scenario, RejectsBadInputNamingTheField) {
  const auto expectError = [](json j, const std::string& needle) {
    try {
      scenarioFromText(j.dump(), "test.json", std::string(CMTM_FIXTURES_DIR) + "/scenarios");
      ADD_FAILURE() << "accepted a scenario with " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  json j = smallJson();
  j["extra"] = 1;
  expectError(j, "extra: unknown field");
  j = smallJson();
  j["start"] = {0, 0.6, 0};
  expectError(j, "start: expected 9 joint coordinates");
  j = smallJson();
  j["obstacles"][0]["shapes"][0]["radius"] = -0.1;
  expectError(j, "obstacles[0].shapes[0].radius");
  j = smallJson();
  j["obstacles"][1]["shapes"][0]["type"] = "cone";
  expectError(j, "unknown shape 'cone'");
  j = smallJson();
  j["via_points"][0]["time"] = 3.0;
  expectError(j, "via_points[0].time");
  j = smallJson();
  j["torque_limits"]["joints"] = {{"elbow", 2.0}};
  expectError(j, "torque_limits.joints.elbow");
  j = smallJson();
  j["model"] = "spherical:3:tangent";
  expectError(j, "quaternion joints");
  j = smallJson();
  j["end_effector"] = "hand";
  expectError(j, "end_effector");
  j = smallJson();
  j["target"]["position"] = {0, std::nan(""), 0};
  expectError(j, "target.position");
  j = smallJson();
  j.erase("start");
  expectError(j, "missing field 'start'");
  // Sizes that overflowed or never ended (the first hostile-input round): a wrapping integer ran with 6 control points, a tiny sample
  // period overflowed the int sample count.
  j = smallJson();
  j["control_points"] = 4294967302ull;
  expectError(j, "control_points: must be between 6 and 100000");
  j = smallJson();
  j["control_points"] = 18446744073709551615ull;
  expectError(j, "control_points: integer out of range");
  j = smallJson();
  j["sample_period"] = 1e-12;
  expectError(j, "sample_period:");
  j = smallJson();
  j["optimizer"] = {{"max_iterations", 4294967296ll}};
  expectError(j, "optimizer.max_iterations: must be between 1 and");
}
