// The §6.4 excitation problem (docs/theory.md §10): its gradient w.r.t. the control points by DGC matches central
// finite differences of its cost and the Jacobian route, threads change nothing (bitwise), the scenario reader names
// bad fields, and the synthetic identification recovers the parameters exactly without noise.
#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "cmtm/core/error.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/spatial/so3.hpp"
#include "cmtm/identification/least_squares.hpp"
#include "cmtm/motion/identification_problem.hpp"
#include "test_support.hpp"

using namespace cmtm;

namespace {

nlohmann::json smallScenario() {
  return nlohmann::json::parse(R"({
    "format": "cmtm-identification", "version": 1, "name": "small-pe", "model": "humanoid",
    "stance_foot": "l_sole", "swing_foot": "r_sole",
    "posture": {"joints": {"r_thigh_joint": -0.6, "r_shank_joint": 1.2, "r_ankle_joint": -0.6},
                "balance": {"roll": ["l_hip_roll_joint", "l_foot_joint"], "pitch": ["l_thigh_joint", "l_ankle_joint"]}},
    "horizon": 2.0, "sample_period": 0.02, "control_points": 12,
    "joint_limits": {"default": [-2.0, 2.0]}, "velocity_limit": 2.0,
    "initial_guess": {"amplitude": 0.3, "seed": 3},
    "penalty": {"condition": 10.0}
  })");
}

IdentificationScenario load(const nlohmann::json& j) { return identificationScenarioFromText(j.dump(), "small-pe.json", "."); }

}  // namespace

TEST(IdentificationScenario, PostureBalancedOnTheStanceSole) {
  const IdentificationScenario s = load(smallScenario());
  EXPECT_NEAR(s.floor_height, 0.0, 1e-12);
  EXPECT_EQ(s.numSamples(), 101);
  // The posture puts the centre of mass above the stance sole: the static ZMP is the sole centre.
  IdentificationProblem p(s, 1);
  VectorXd x(p.numParameters());
  for (int r = 0; r < p.numParameters() / s.model.nv(); ++r) x.segment(r * s.model.nv(), s.model.nv()) = s.posture;
  const IdentificationTrajectory tr = p.trajectory(x.data());
  EXPECT_LE((tr.zmp.row(0).transpose() - s.stance_pose.p.head<2>()).norm(), 1e-9);
  EXPECT_GT(tr.swing(0, 2), s.floor_height + s.swing_clearance);
}

TEST(IdentificationProblem, GradientMatchesFiniteDifferencesAndTheJacobianRoute) {
  const IdentificationScenario s = load(smallScenario());
  IdentificationProblem p(s, 1);
  const VectorXd x = p.initialGuess();
  const int n = p.numParameters();
  VectorXd by_dgc(n), by_jacobians(n);
  const double h = p.evaluate(x.data(), by_dgc.data(), GradientRoute::Dgc);
  EXPECT_DOUBLE_EQ(h, p.evaluate(x.data(), by_jacobians.data(), GradientRoute::Jacobian));
  EXPECT_TRUE(std::isfinite(h));
  EXPECT_LE(test::relativeError(by_dgc, by_jacobians), 1e-10);
  // Central FD on every third variable (35 coordinates x 6 free control points = 210; 3 and 35 are coprime, so every
  // coordinate is visited at two control points).
  VectorXd xp = x, xm = x;
  const double step = 1e-6;
  double worst = 0.0;
  for (int i = 0; i < n; i += test::sweepStride(3)) {
    xp[i] = x[i] + step;
    xm[i] = x[i] - step;
    const double fd = (p.evaluate(xp.data(), nullptr, GradientRoute::Dgc) - p.evaluate(xm.data(), nullptr, GradientRoute::Dgc)) / (2 * step);
    worst = std::max(worst, std::abs(fd - by_dgc[i]));
    xp[i] = xm[i] = x[i];
  }
  EXPECT_LE(worst / by_dgc.cwiseAbs().maxCoeff(), 1e-6) << "cost " << h << ", kappa " << p.lastKappa();
}

// The small scenario with torque limits and a leg self-collision clearance tight enough to be violated at the
// initial guess, so that both terms and their seeds are active.
nlohmann::json constrainedScenario() {
  nlohmann::json j = smallScenario();
  j["torque_limits"] = {{"default", 3.0}, {"joints", {{"l_ankle_joint", 1.0}}}};
  j["self_collision"] = {{"radius", 0.03}, {"clearance", 0.0},
                         {"groups", {{"l_thigh", "l_shank", "l_foot"}, {"r_thigh", "r_shank", "r_foot"}}}};
  j["penalty"]["torque_limit"] = 1.0;
  j["penalty"]["self_collision"] = 1e3;
  j["penalty"]["collision_margin"] = 0.1;  // the hinge starts 10 cm apart: active in the posture already
  return j;
}

TEST(IdentificationProblem, TorqueAndSelfCollisionGradientsMatchFiniteDifferences) {
  const IdentificationScenario plain = load(smallScenario()), s = load(constrainedScenario());
  ASSERT_EQ(s.collision_pairs.size(), 9u);
  IdentificationProblem p(s, 1), q(plain, 1);
  const VectorXd x = p.initialGuess();
  const IdentificationReport r = p.constraints(x.data(), 1);
  ASSERT_LT(r.torque_margin, 0.0) << "the torque term must be active";
  ASSERT_LT(r.collision_margin, 0.1) << "the self-collision term must be active";
  const int n = p.numParameters();
  VectorXd g(n), g_plain(n), by_jacobians(n);
  const double h = p.evaluate(x.data(), g.data(), GradientRoute::Dgc);
  ASSERT_GT(h - q.evaluate(x.data(), g_plain.data(), GradientRoute::Dgc), 1.0);
  p.evaluate(x.data(), by_jacobians.data(), GradientRoute::Jacobian);
  EXPECT_LE(test::relativeError(g, by_jacobians), 1e-10);
  // FD of the new terms alone (the difference of the two problems), so the kappa term does not mask them.
  const VectorXd d = g - g_plain;
  VectorXd xp = x, xm = x;
  const double step = 1e-6;
  double worst = 0.0;
  for (int i = 0; i < n; i += test::sweepStride(3)) {
    xp[i] = x[i] + step, xm[i] = x[i] - step;
    const double fd = ((p.evaluate(xp.data(), nullptr, GradientRoute::Dgc) - q.evaluate(xp.data(), nullptr, GradientRoute::Dgc)) -
                       (p.evaluate(xm.data(), nullptr, GradientRoute::Dgc) - q.evaluate(xm.data(), nullptr, GradientRoute::Dgc))) /
                      (2 * step);
    worst = std::max(worst, std::abs(fd - d[i]));
    xp[i] = xm[i] = x[i];
  }
  EXPECT_LE(worst / d.cwiseAbs().maxCoeff(), 1e-6);
}

// The torques under the contact against an independent formula: tau - J_c^T F_w, with J_c the stance sole's world
// Jacobian (velocity of the point at the world origin, angular velocity) by central differences of the reference
// forward kinematics. The floating base's rows of tau - J_c^T F_w vanish: the foot carries the whole wrench.
TEST(IdentificationProblem, ContactTorquesEqualRneaLessTheSoleJacobianTransposeWrench) {
  nlohmann::json j = smallScenario();
  j["torque_limits"] = {{"default", 1.0}};  // torque_ratio is then |tau_c|
  const IdentificationScenario s = load(j);
  IdentificationProblem p(s, 1);
  const IdentificationTrajectory tr = p.trajectory(p.initialGuess().data());
  const Model& m = s.model;
  RneaData<double> rnea(m);
  for (int k : {7, 40, 83}) {
    const VectorXd q = tr.q.row(k).transpose(), dq = tr.dq.row(k).transpose(), ddq = tr.ddq.row(k).transpose();
    referenceInverseDynamics<double>(m, q, dq, ddq, VectorXd(), rnea);
    const VectorXd tau = rnea.tau;
    const Vector6d fw = rnea.fw;
    Eigen::MatrixXd J(6, m.nv());
    const auto sole = [&](const VectorXd& qq) {
      referenceForwardKinematics<double>(m, qq, dq, ddq, VectorXd(), rnea);
      return rnea.oMi[s.stance.link] * s.stance.offset;
    };
    for (int c = 0; c < m.nv(); ++c) {
      VectorXd qp = q, qm = q;
      qp[c] += 1e-6, qm[c] -= 1e-6;
      const Pose3d Tp = sole(qp), Tm = sole(qm), T = sole(q);
      const Vector3d w = logSO3(Tp.R * Tm.R.transpose()) / 2e-6, v = (Tp.p - Tm.p) / 2e-6;
      J.col(c) << v - w.cross(T.p), w;
    }
    const VectorXd expected = tau - J.transpose() * fw;
    EXPECT_LE(expected.head<6>().norm(), 1e-6 * fw.norm()) << "sample " << k;
    for (const Link& L : m.links()) {  // the 1-DOF joints (limits on multi-DOF joints are not offered)
      if (L.nv == 1) {
        EXPECT_NEAR(tr.torque_ratio(k, L.v_index), std::abs(expected[L.v_index]), 1e-6 * fw.norm()) << L.joint_name;
      }
    }
  }
}

// The whole-body regressor ([Y_B; Y_tau] per sample): gradient against FD and the Jacobian route, threads bitwise,
// and a stack with more rows than the base-link one.
TEST(IdentificationProblem, WholeBodyRegressorGradientMatchesFiniteDifferences) {
  nlohmann::json j = smallScenario();
  j["regressor"] = "whole_body";
  const IdentificationScenario s = load(j), base_only = load(smallScenario());
  ASSERT_TRUE(s.whole_body);
  IdentificationProblem p(s, 1), p3(s, 3), b(base_only, 1);
  const VectorXd x = p.initialGuess();
  const int n = p.numParameters();
  VectorXd by_dgc(n), by_jacobians(n), by_three(n), base_gradient(n);
  const double h = p.evaluate(x.data(), by_dgc.data(), GradientRoute::Dgc);
  b.evaluate(x.data(), base_gradient.data(), GradientRoute::Dgc);
  EXPECT_NE(p.lastKappa(), b.lastKappa());  // other rows, another conditioning
  EXPECT_DOUBLE_EQ(h, p.evaluate(x.data(), by_jacobians.data(), GradientRoute::Jacobian));
  EXPECT_LE(test::relativeError(by_dgc, by_jacobians), 1e-10);
  EXPECT_EQ(h, p3.evaluate(x.data(), by_three.data(), GradientRoute::Dgc));
  EXPECT_TRUE(std::equal(by_dgc.data(), by_dgc.data() + n, by_three.data()));
  VectorXd xp = x, xm = x;
  const double step = 1e-6;
  double worst = 0.0;
  for (int i = 1; i < n; i += test::sweepStride(3)) {
    xp[i] = x[i] + step, xm[i] = x[i] - step;
    const double fd = (p.evaluate(xp.data(), nullptr, GradientRoute::Dgc) - p.evaluate(xm.data(), nullptr, GradientRoute::Dgc)) / (2 * step);
    worst = std::max(worst, std::abs(fd - by_dgc[i]));
    xp[i] = xm[i] = x[i];
  }
  EXPECT_LE(worst / by_dgc.cwiseAbs().maxCoeff(), 1e-6) << "kappa " << p.lastKappa();
}

TEST(IdentificationProblem, ThreadsGiveBitwiseTheSameCostAndGradient) {
  const IdentificationScenario s = load(smallScenario());
  IdentificationProblem one(s, 1), three(s, 3);
  const VectorXd x = one.initialGuess();
  VectorXd g1(one.numParameters()), g3(three.numParameters());
  const double h1 = one.evaluate(x.data(), g1.data(), GradientRoute::Dgc);
  const double h3 = three.evaluate(x.data(), g3.data(), GradientRoute::Dgc);
  EXPECT_EQ(h1, h3);
  EXPECT_TRUE(std::equal(g1.data(), g1.data() + g1.size(), g3.data()));
}

TEST(IdentificationScenario, BadFieldsAreNamed) {
  const auto expectError = [](nlohmann::json j, const std::string& fragment) {
    try {
      load(j);
      ADD_FAILURE() << "accepted; expected an error with '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  nlohmann::json j = smallScenario();
  j["stance_foot"] = "l_hand_sole";
  expectError(j, "stance_foot: no link or frame named 'l_hand_sole'");
  j = smallScenario();
  j["model"] = "serial:4";
  expectError(j, "has no floating base");
  j = smallScenario();
  j["posture"]["joints"]["elbow"] = 0.3;
  expectError(j, "posture.joints.elbow: no 1-DOF joint named 'elbow'");
  j = smallScenario();
  j["regressor"] = "whole-body";
  expectError(j, "regressor: unknown 'whole-body' (expected \"base\"");
  j = smallScenario();
  j["joint_limits"]["default"] = {1.0, -1.0};
  expectError(j, "joint_limits.default: lower must be below upper");
  j = constrainedScenario();
  j["self_collision"]["groups"][1][0] = "r_knee";
  expectError(j, "self_collision.groups[1]: no link named 'r_knee'");
  j = constrainedScenario();
  j["self_collision"]["groups"][1][0] = "l_thigh";
  expectError(j, "self_collision.groups: link 'l_thigh' is in both groups");
  j = constrainedScenario();
  j["torque_limits"]["default"] = "urdf";
  expectError(j, "torque_limits.default: expected a number or \"model\"");
  j = smallScenario();
  j["zmp_box"] = {{"front", -0.01}};
  expectError(j, "zmp_box.front: must be > 0");
}

TEST(SyntheticIdentification, ExactWithoutNoiseAndDegradesWithIt) {
  const IdentificationScenario s = load(smallScenario());
  std::vector<State> states;
  for (std::uint64_t k = 0; k < 80; ++k) states.push_back(randomState(s.model, 100 + k));
  const SyntheticIdentification clean = syntheticIdentification(s.model, s.base, states, 0.0, 1);
  EXPECT_LE(clean.relative_error, 1e-8);
  const SyntheticIdentification noisy = syntheticIdentification(s.model, s.base, states, 0.01, 1);
  EXPECT_GT(noisy.relative_error, 10 * clean.relative_error);
  EXPECT_EQ(noisy.relative_error, syntheticIdentification(s.model, s.base, states, 0.01, 1).relative_error);
  // With the joint torques measured too (whole-body rows): exact without noise, and the extra rows help.
  const SyntheticIdentification whole_clean = syntheticIdentification(s.model, s.base, states, 0.0, 1, true);
  EXPECT_LE(whole_clean.relative_error, 1e-8);
  const SyntheticIdentification whole_noisy = syntheticIdentification(s.model, s.base, states, 0.01, 1, true);
  EXPECT_LT(whole_noisy.relative_error, noisy.relative_error);
}

TEST(SyntheticIdentification, StatisticsOverSeedsAreThoseOfTheSingleDraws) {
  const IdentificationScenario s = load(smallScenario());
  std::vector<State> states;
  for (std::uint64_t k = 0; k < 80; ++k) states.push_back(randomState(s.model, 100 + k));
  // Five draws one by one (seeds 11..15), sorted by hand: the median is the third.
  std::vector<double> errors, worst;
  for (std::uint64_t seed = 11; seed < 16; ++seed) {
    const SyntheticIdentification r = syntheticIdentification(s.model, s.base, states, 0.01, seed);
    errors.push_back(r.relative_error), worst.push_back(r.worst_parameter);
  }
  std::sort(errors.begin(), errors.end()), std::sort(worst.begin(), worst.end());
  const NoiseStatistics st = syntheticIdentificationOverSeeds(s.model, s.base, states, 0.01, 11, 5);
  EXPECT_EQ(st.seeds, 5);
  EXPECT_EQ(st.error_median, errors[2]);
  EXPECT_EQ(st.error_min, errors[0]);
  EXPECT_EQ(st.error_max, errors[4]);
  EXPECT_EQ(st.worst_median, worst[2]);
  EXPECT_EQ(st.worst_max, worst[4]);
  EXPECT_LT(st.error_min, st.error_max);  // the draws differ
  // An even count: the mean of the middle two (seeds 11..14).
  const NoiseStatistics four = syntheticIdentificationOverSeeds(s.model, s.base, states, 0.01, 11, 4);
  std::vector<double> first4;
  for (std::uint64_t seed = 11; seed < 15; ++seed)
    first4.push_back(syntheticIdentification(s.model, s.base, states, 0.01, seed).relative_error);
  std::sort(first4.begin(), first4.end());
  EXPECT_EQ(four.error_median, 0.5 * (first4[1] + first4[2]));
  EXPECT_THROW(syntheticIdentificationOverSeeds(s.model, s.base, states, 0.01, 1, 0), Error);
}
