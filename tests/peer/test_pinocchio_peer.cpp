// Agreement with Pinocchio (peer library): torques and the full torque Jacobian (computeRNEADerivatives) on real
// robots from example-robot-data and on our generators, to round-off. Runs under the ctest label `peer`.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/multibody/joint_jet.hpp"
#include "pinocchio_peer.hpp"
#include "cmtm/core/error.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

struct Robot {
  std::string spec;
  bool floating;
  bool singular_mass_matrix = false;  // massless moving links: forward dynamics undefined
};

std::string robot(const std::string& relative) { return std::string(CMTM_EXAMPLE_ROBOT_DATA) + "/" + relative; }

}  // namespace

class PinocchioAgreement : public ::testing::TestWithParam<Robot> {};

TEST_P(PinocchioAgreement, TorquesTorqueJacobianAndAllTorqueGradient) {
  ModelOptions o;
  o.floating_base = GetParam().floating;
  const Model model = loadModel(GetParam().spec, o);
  peer::PinocchioPeer pin(model);
  CmtmData ws(model);
  CmtmData cmtm(model);
  DgcData dgc(model);
  const Cost cost = parseCost(model, "torque");
  for (std::uint64_t seed : {1u, 2u}) {
    const State s = randomState(model, seed);
    computeCmtmDerivatives(model, s, ws);
    EXPECT_LT(relativeError(ws.tau, pin.rnea(s)), 1e-12);
    Eigen::MatrixXd ours(model.nv(), 3 * model.nv()), theirs(model.nv(), 3 * model.nv());
    torqueJacobian(model, ws, ours);
    pin.torqueDerivatives(s, theirs);
    EXPECT_LT(relativeError(ours, theirs), 1e-9);
    // Body velocity and acceleration Jacobians of every moving link (Pinocchio: LOCAL frame).
    Eigen::MatrixXd link(18, 3 * model.nv()), pin_link(12, 3 * model.nv());
    for (int j = 0; j < model.numLinks(); ++j) {
      const Link& L = model.link(j);
      if (L.nv == 0) continue;
      linkJacobian(model, ws, Frame{L.name, j, Pose3d::identity()}, link);
      pin.linkMotionDerivatives(s, L.joint_name, pin_link);
      EXPECT_LT(relativeError(link.bottomRows(12), pin_link), 1e-9) << L.joint_name;
    }
    VectorXd g;
    dgcGradient(model, s, cost, cmtm, dgc);
    pin.allTorqueCostGradient(s, g);
    EXPECT_LT(relativeError(dgc.gradient, g), 1e-9);
  }
}

// Forward dynamics and its derivatives against Pinocchio's aba and computeABADerivatives, at generic torques (the
// torques of a random state plus noise, so that ddq is not the state's).
TEST_P(PinocchioAgreement, ForwardDynamicsAndItsDerivatives) {
  ModelOptions o;
  o.floating_base = GetParam().floating;
  const Model model = loadModel(GetParam().spec, o);
  peer::PinocchioPeer pin(model);
  ForwardDynamicsDerivativesData ours(model);
  RneaData<double> rnea(model);
  Eigen::MatrixXd theirs(model.nv(), 3 * model.nv());
  for (std::uint64_t seed : {3u, 4u}) {
    const State s = randomState(model, seed);
    VectorXd tau = inverseDynamics(model, s, rnea);
    Rng rng(seed);
    for (int k = 0; k < tau.size(); ++k) tau[k] += rng.uniform(-1, 1);
    if (GetParam().singular_mass_matrix) {  // massless finger links: an error naming one, where Pinocchio divides
      EXPECT_THROW(computeForwardDynamicsDerivatives(model, s.q, s.dq, tau, ours), Error);
      EXPECT_FALSE(pin.forwardDynamics(s.q, s.dq, tau).allFinite());
      continue;
    }
    computeForwardDynamicsDerivatives(model, s.q, s.dq, tau, ours);
    // Both libraries' forward error grows with the condition number of M (icub's hands: 3e9, both 2e-9 from
    // autodiff there): 1e-9 up to a condition of 1e8, in proportion beyond.
    const Eigen::MatrixXd M = ours.torque_jacobian.rightCols(model.nv());
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues();
    const double tol = 1e-9 * std::max(1.0, eig.maxCoeff() / eig.minCoeff() / 1e8);
    EXPECT_LT(relativeError(ours.aba.ddq, pin.forwardDynamics(s.q, s.dq, tau)), tol);
    pin.forwardDynamicsDerivatives(s.q, s.dq, tau, theirs);
    // Per block, relative to the block's own scale: M^-1 is orders of magnitude below d ddq/dq on a heavy robot.
    for (int b = 0; b < 3; ++b)
      EXPECT_LT(relativeError(ours.jacobian.middleCols(b * model.nv(), model.nv()),
                              theirs.middleCols(b * model.nv(), model.nv())),
                tol)
          << "block " << b << " seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Robots, PinocchioAgreement,
    ::testing::Values(Robot{robot("ur_description/urdf/ur5_robot.urdf"), false},
                      Robot{robot("panda_description/urdf/panda.urdf"), false},
                      Robot{robot("kinova_description/robots/kinova.urdf"), false},
                      Robot{robot("solo_description/robots/solo12.urdf"), true},
                      Robot{robot("anymal_c_simple_description/urdf/anymal.urdf"), true},
                      Robot{robot("go2_description/urdf/go2.urdf"), true},
                      Robot{robot("talos_data/robots/talos_full_v2.urdf"), true},
                      Robot{robot("romeo_description/urdf/romeo.urdf"), true, true},
                      Robot{robot("g1_description/urdf/g1_29dof_rev_1_0.urdf"), true},
                      Robot{robot("icub_description/robots/icub.urdf"), true}, Robot{"serial:40", false},
                      Robot{"tree:30:tangent", false}, Robot{"humanoid:tangent", false},
                      Robot{"spherical:5:tangent", false}),
    [](const auto& info) { return test::paramName(info.param.spec); });

TEST(PinocchioPeer, RefusesRotationVectorJoints) {
  EXPECT_THROW(peer::PinocchioPeer(loadModel("spherical:3")), Error);
}

// The contracted Hessian of lambda^T tau against Pinocchio's ComputeRNEASecondOrderDerivatives contracted with the
// same lambda. Pinocchio differentiates dtau/dq in the local frame at each configuration: on coordinate joints that is
// the Hessian; on a tangent joint's q rows it differs from the fixed chart by the chart term of docs/theory.md §15,
// 1/2 e_k x* g (g = dtau/dq^T lambda, the joint's entries), which is taken off ours before the comparison.
TEST_P(PinocchioAgreement, ContractedTorqueHessian) {
  ModelOptions o;
  o.floating_base = GetParam().floating;
  const Model model = loadModel(GetParam().spec, o);
  const int nv = model.nv(), n = 3 * nv;
  peer::PinocchioPeer pin(model);
  HessianData data(model);
  Rng rng(1561);
  VectorXd lambda(nv);
  for (int k = 0; k < nv; ++k) lambda[k] = rng.uniform(-1.0, 1.0);
  const State s = randomState(model, 1562);
  Eigen::MatrixXd ours(n, n), theirs(n, n);
  torqueHessian(model, s, lambda, data, ours);
  pin.contractedTorqueHessian(s, lambda, theirs);
  torqueHessianVector(model, s, lambda, VectorXd::Zero(n), data);  // data.gradient = dtau/dx^T lambda
  toLocalFrameHessian(model, data.gradient, ours);
  EXPECT_LT(relativeError(ours, theirs), 1e-9);
}

// The four tensors entry by entry (ours: one contracted Hessian per torque, in Pinocchio's local-frame convention).
TEST_P(PinocchioAgreement, SecondOrderTensorsEntryByEntry) {
  ModelOptions o;
  o.floating_base = GetParam().floating;
  const Model model = loadModel(GetParam().spec, o);
  if (model.nv() > 64) GTEST_SKIP() << "nv > 64: ours is O(N^3) with 2 nv^2 products";
  peer::PinocchioPeer pin(model);
  HessianData data(model);
  const State s = randomState(model, 1571);
  TorqueTensors ours, theirs;
  torqueSecondDerivatives(model, s, data, ours, true);
  pin.torqueSecondDerivatives(s, theirs);
  EXPECT_LT(relativeError(ours.dqdq, theirs.dqdq), 1e-9);
  EXPECT_LT(relativeError(ours.dvdv, theirs.dvdv), 1e-9);
  EXPECT_LT(relativeError(ours.dqdv, theirs.dqdv), 1e-9);
  EXPECT_LT(relativeError(ours.dadq, theirs.dadq), 1e-9);
  // Control: in the fixed chart a floating or quaternion model's q-q tensor is not Pinocchio's.
  bool tangent = false;
  for (int j = 0; j < model.numLinks(); ++j) tangent = tangent || isTangentJoint(model.link(j));
  if (tangent) {
    TorqueTensors fixed;
    torqueSecondDerivatives(model, s, data, fixed, false);
    EXPECT_GT(relativeError(fixed.dqdq, theirs.dqdq), 1e-6);
  }
}

