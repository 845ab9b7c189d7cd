// Agreement with MuJoCo (peer library): mj_inverse equals our RNEA on every joint type and parameterization, with
// and without a floating base (which checks each convention the adapter converts), and mjd_inverseFD's derivatives
// approach our analytic torque Jacobian, centred closer than forward. Runs under the ctest label `peer`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/derivatives/step_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/multibody/configuration.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "mujoco_peer.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

struct Case {
  std::string spec;
  bool floating;
};

std::vector<Case> cases() {
  std::vector<Case> c = {{"serial:8", false},        {"serial:5", true},          {"serial:5:tangent", true},
                         {"spherical:4", false},     {"spherical:4:tangent", false}, {"tree:12", false},
                         {"tree:12:tangent", true},  {"humanoid", false},         {"humanoid:tangent", false},
                         {test::fixture("branching_tree.urdf"), false}, {test::fixture("floating_quadruped.urdf"), false},
                         {test::fixture("scenarios/spherical-arm.model.json"), false}};
#ifdef CMTM_EXAMPLE_ROBOT_DATA
  c.push_back({std::string(CMTM_EXAMPLE_ROBOT_DATA) + "/ur_description/urdf/ur5_robot.urdf", false});
  c.push_back({std::string(CMTM_EXAMPLE_ROBOT_DATA) + "/solo_description/robots/solo12.urdf", true});
  c.push_back({std::string(CMTM_EXAMPLE_ROBOT_DATA) + "/talos_data/robots/talos_full_v2.urdf", true});
  c.push_back({std::string(CMTM_EXAMPLE_ROBOT_DATA) + "/talos_data/robots/talos_reduced.urdf", false});  // hinges only
#endif
  return c;
}

Model load(const Case& c) {
  ModelOptions o;
  o.floating_base = c.floating;
  return loadModel(c.spec, o);
}

}  // namespace

class MujocoAgreement : public ::testing::TestWithParam<Case> {};

TEST_P(MujocoAgreement, InverseDynamicsEqualsOurRnea) {
  const Model model = load(GetParam());
  peer::MujocoPeer mj(model);
  RneaData<double> rnea(model);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const State s = randomState(model, seed);
    const VectorXd ours = inverseDynamics(model, s, rnea);
    EXPECT_LT(relativeError(mj.rnea(s), ours), 1e-9) << "seed " << seed;
  }
}

// The other direction, which the simulation uses: our RNEA torques applied in MuJoCo's forward dynamics give back
// the state's accelerations.
TEST_P(MujocoAgreement, ForwardDynamicsUnderOurTorquesGivesTheAccelerations) {
  const Model model = load(GetParam());
  peer::MujocoPeer mj(model);
  RneaData<double> rnea(model);
  for (const Link& L : model.links()) {
    if (L.type == JointType::Free && L.param == Parameterization::Coordinates) {  // not offered: said so
      EXPECT_THROW(mj.forwardAcceleration(randomState(model, 5), VectorXd::Zero(model.nv())), Error);
      return;
    }
    if (L.nv > 0 && L.inertia.mass == 0.0)
      GTEST_SKIP() << "massless moving link '" << L.name << "': MuJoCo bounds it to 1e-12 kg, and its forward dynamics "
                   << "are then as ill-conditioned as that";
  }
  for (std::uint64_t seed : {5u, 6u}) {
    const State s = randomState(model, seed);
    const VectorXd tau = inverseDynamics(model, s, rnea);
    EXPECT_LT(relativeError(mj.forwardAcceleration(s, tau), s.ddq), 1e-8) << "seed " << seed;
  }
}

TEST_P(MujocoAgreement, FiniteDifferencesApproachOurTorqueJacobian) {
  const Model model = load(GetParam());
  peer::MujocoPeer mj(model);
  const std::vector<int>& c = mj.comparableCoordinates();
  if (c.empty()) GTEST_SKIP() << "no coordinate in MuJoCo's tangent convention";
  const int n = static_cast<int>(c.size()), nv = model.nv();
  bool rotation_vectors = false;  // the only coordinates left out; a tangent free joint's block is mapped and compared
  for (const Link& L : model.links())
    rotation_vectors = rotation_vectors || ((L.type == JointType::Free || L.type == JointType::Spherical) &&
                                            L.param != Parameterization::Tangent);
  if (!rotation_vectors) {
    EXPECT_EQ(n, nv);
  }
  const State s = randomState(model, 4);
  CmtmData data(model);
  computeCmtmDerivatives(model, s, data);
  Eigen::MatrixXd full(nv, 3 * nv), ours(n, 3 * n), forward(n, 3 * n), centred(n, 3 * n);
  torqueJacobian(model, data, full);
  for (int p = 0; p < 3; ++p)
    for (int col = 0; col < n; ++col)
      for (int row = 0; row < n; ++row) ours(row, p * n + col) = full(c[row], p * nv + c[col]);
  mj.inverseDerivativesFD(s, 1e-6, false, forward);
  mj.inverseDerivativesFD(s, 1e-6, true, centred);
  const double e_forward = relativeError(forward, ours), e_centred = relativeError(centred, ours);
  EXPECT_LT(e_forward, 1e-4);
  EXPECT_LT(e_centred, 1e-6);
  EXPECT_LT(e_centred, e_forward);
}

// One semi-implicit Euler step: MuJoCo's mj_step (integrator Euler, the torques as motor controls) equals ours to
// rounding, and mjd_transitionFD, mapped into our tangent (a free joint's world-frame position and linear velocity
// into its body frame), approaches our analytic A and B, centred closer than forward. Rotation-vector joints are
// refused (MuJoCo has no step in their coordinates).
TEST_P(MujocoAgreement, StepAndTransitionDerivativesMatchOurs) {
  const Model model = load(GetParam());
  peer::MujocoPeer mj(model);
  const int nv = model.nv();
  for (const Link& L : model.links())
    if ((L.type == JointType::Free || L.type == JointType::Spherical) && L.param != Parameterization::Tangent) {
      VectorXd qn, vn;  // refused, with the reason
      EXPECT_THROW(mj.step(randomState(model, 8).q, VectorXd::Zero(nv), VectorXd::Zero(nv), 0.002, qn, vn), Error);
      GTEST_SKIP() << "a rotation-vector joint: MuJoCo has no step in its coordinates";
    }
  for (const Link& L : model.links())
    if (L.nv > 0 && L.inertia.mass == 0.0) GTEST_SKIP() << "massless moving link '" << L.name << "'";
  const State s = randomState(model, 8);
  RneaData<double> rnea(model);
  const VectorXd tau = inverseDynamics(model, s, rnea) + VectorXd::Constant(nv, 0.5);
  const double h = 0.002;
  StepDerivativesData ours(model);
  computeStepDerivatives(model, s.q, s.dq, tau, h, ours);
  VectorXd q_next, v_next;
  mj.step(s.q, s.dq, tau, h, q_next, v_next);
  EXPECT_LT(relativeError(differenceConfiguration(model, ours.q_next, q_next), VectorXd::Zero(nv)), 1e-10);
  EXPECT_LT(relativeError(v_next, ours.v_next), 1e-8);
  Eigen::MatrixXd A_forward(2 * nv, 2 * nv), B_forward(2 * nv, nv), A_centred(2 * nv, 2 * nv), B_centred(2 * nv, nv);
  mj.transitionFD(s.q, s.dq, tau, h, 1e-6, false, A_forward, B_forward);
  mj.transitionFD(s.q, s.dq, tau, h, 1e-6, true, A_centred, B_centred);
  const double eA_forward = relativeError(A_forward, ours.A), eA_centred = relativeError(A_centred, ours.A);
  // B is Va M^-1 on the velocity rows and Qa M^-1 on the configuration rows (order h and h^2): relative to its scale.
  const double B_scale = ours.B.cwiseAbs().maxCoeff();
  const double eB_forward = (B_forward - ours.B).cwiseAbs().maxCoeff() / B_scale;
  const double eB_centred = (B_centred - ours.B).cwiseAbs().maxCoeff() / B_scale;
  // Centred differences of step 1e-6 reach 1e-6 on most models; Talos's light wrist and gripper links (large rows of
  // M^-1) leave 1.2e-6 of rounding: the bound is 1e-5, and centred must beat forward.
  EXPECT_LT(eA_forward, 1e-4);
  EXPECT_LT(eA_centred, 1e-5);
  EXPECT_LT(eB_forward, 1e-4);
  EXPECT_LT(eB_centred, 1e-6);
  EXPECT_LE(eA_centred, eA_forward);
}

// How many digits our analytic A, B hold beyond MuJoCo's finite differences, against an exact reference: on a fixed
// base of hinges and slides the step is v' = v + h F(q, v, tau), q' = q + h v', so A = [I + h^2 F_q, h I + h^2 F_v;
// h F_q, I + h F_v] and B = [h^2 F_tau; h F_tau] with F's Jacobian by forward-mode autodiff (ceres::Jet) of the
// reference forward dynamics (mass matrix from the reference RNEA, dense Cholesky): exact to rounding and independent
// of our code. Ours must equal it to 1e-12; mjd_transitionFD's forward differences (step 1e-6) are 6 or more digits
// behind on A (docs/results.md, "One simulation step", has the measured digits).
TEST_P(MujocoAgreement, OnHingesOurStepDerivativesAreExactAndMujocosDifferencesAreNot) {
  const Model model = load(GetParam());
  for (const Link& L : model.links()) {
    if (L.nv > 0 && !isConstantAxisJoint(L)) GTEST_SKIP() << "joint '" << L.name << "' is not a hinge or a slide";
    if (L.nv > 0 && L.inertia.mass == 0.0) GTEST_SKIP() << "massless moving link '" << L.name << "'";
  }
  const int nv = model.nv();
  const State s = randomState(model, 8);
  RneaData<double> rnea(model);
  const VectorXd tau = inverseDynamics(model, s, rnea) + VectorXd::Constant(nv, 0.5);
  const double h = 0.002;
  const JacobianResult F = autodiffForwardDynamicsJacobian(model, s.q, s.dq, tau);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nv, nv);
  const auto Fq = F.jacobian.leftCols(nv), Fv = F.jacobian.middleCols(nv, nv), Ft = F.jacobian.rightCols(nv);
  Eigen::MatrixXd A_exact(2 * nv, 2 * nv), B_exact(2 * nv, nv);
  A_exact << I + h * h * Fq, h * I + h * h * Fv, h * Fq, I + h * Fv;
  B_exact << h * h * Ft, h * Ft;
  StepDerivativesData ours(model);
  computeStepDerivatives(model, s.q, s.dq, tau, h, ours);
  peer::MujocoPeer mj(model);
  Eigen::MatrixXd A_forward(2 * nv, 2 * nv), B_forward(2 * nv, nv), A_centred(2 * nv, 2 * nv), B_centred(2 * nv, nv);
  mj.transitionFD(s.q, s.dq, tau, h, 1e-6, false, A_forward, B_forward);
  mj.transitionFD(s.q, s.dq, tau, h, 1e-6, true, A_centred, B_centred);
  // Relative to each matrix's largest entry (B's rows are of order h and h^2).
  const auto error = [](const Eigen::MatrixXd& X, const Eigen::MatrixXd& exact) {
    return (X - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff();
  };
  const double ours_A = error(ours.A, A_exact), ours_B = error(ours.B, B_exact);
  const double mj_A = error(A_forward, A_exact), mj_B = error(B_forward, B_exact);
  const double mj_A_centred = error(A_centred, A_exact), mj_B_centred = error(B_centred, B_exact);
  EXPECT_LE(ours_A, 1e-12);
  EXPECT_LE(ours_B, 1e-12);
  // A: forward differences carry their truncation error, 6 digits and more behind ours (measured 7.5-8.8). B: the
  // step is linear in tau, so only the differences' rounding (about 1e-16 / 1e-6) is left: 1-3 digits behind.
  EXPECT_GE(mj_A, 1e6 * std::max(ours_A, 1e-16));
  EXPECT_GE(mj_B, 10 * std::max(ours_B, 1e-16));
  const auto digits = [](double theirs, double mine) { return std::log10(theirs / std::max(mine, 1e-17)); };
  RecordProperty("digits_A_forward", std::to_string(digits(mj_A, ours_A)));
  RecordProperty("digits_B_forward", std::to_string(digits(mj_B, ours_B)));
  std::printf("%s: error against autodiff, A / B: ours %.1e / %.1e, mjd_transitionFD forward %.1e / %.1e (%.1f / %.1f "
              "digits more for ours), centred %.1e / %.1e\n",
              GetParam().spec.c_str(), ours_A, ours_B, mj_A, mj_B, digits(mj_A, ours_A), digits(mj_B, ours_B),
              mj_A_centred, mj_B_centred);
}

// One RK4 step: MuJoCo's mj_step with integrator RK4 (four mj_forward, the classic tableau) equals our
// rungeKutta4Step to rounding on hinges and slides. Ball and free joints are left out: our rule is mj_RungeKutta's
// as its 3.x source writes it (stage positions by mj_integratePos from the start), while the MuJoCo 4.0 wheel we run
// moves their quaternions otherwise (measured: 1.7e-6 apart at h = 20 ms on two balls; adding quaternion coordinates
// and normalizing comes within 1e-10), and it holds a free joint's control as a world-frame force across the stages,
// where we hold the body-frame tau (docs/theory.md §14). MuJoCo has no derivative of RK4 (mjd_transitionFD refuses
// it); ours is checked by finite differences in test_simulation_step.cpp.
TEST_P(MujocoAgreement, RungeKutta4StepMatchesOurs) {
  const Model model = load(GetParam());
  const int nv = model.nv();
  for (const Link& L : model.links()) {
    if (L.type == JointType::Free || L.type == JointType::Spherical)
      GTEST_SKIP() << "a ball or free joint: MuJoCo 4.0's RK4 moves quaternions by another rule";
    if (L.nv > 0 && L.inertia.mass == 0.0) GTEST_SKIP() << "massless moving link '" << L.name << "'";
  }
  peer::MujocoPeer mj(model);
  const State s = randomState(model, 9);
  RneaData<double> rnea(model);
  const VectorXd tau = inverseDynamics(model, s, rnea) + VectorXd::Constant(nv, -0.3);
  AbaData aba(model);
  RungeKutta4Stages stages;
  for (double h : {0.002, 0.02}) {
    VectorXd q_ours, v_ours, q_mj, v_mj, q_euler, v_euler;
    rungeKutta4Step(model, s.q, s.dq, tau, h, aba, stages, q_ours, v_ours);
    mj.step(s.q, s.dq, tau, h, q_mj, v_mj, Integrator::RungeKutta4);
    const double scale = std::max(1.0, v_ours.cwiseAbs().maxCoeff());
    EXPECT_LT(differenceConfiguration(model, q_ours, q_mj).cwiseAbs().maxCoeff(), 1e-10 * scale) << "h " << h;
    EXPECT_LT(relativeError(v_mj, v_ours), 1e-8) << "h " << h;
    // Control: MuJoCo's Euler step from the same state is a different step (the comparison can tell them apart).
    mj.step(s.q, s.dq, tau, h, q_euler, v_euler);
    EXPECT_GT((v_euler - v_ours).cwiseAbs().maxCoeff(), 1e3 * (v_mj - v_ours).cwiseAbs().maxCoeff()) << "h " << h;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, MujocoAgreement, ::testing::ValuesIn(cases()),
                         [](const auto& info) {
                           return test::paramName(info.param.spec) + (info.param.floating ? "_floating" : "");
                         });
