// Agreement with Pinocchio (peer library): torques and the full torque Jacobian (computeRNEADerivatives) on real
// robots from example-robot-data and on our generators, to round-off. Runs under the ctest label `peer`.
#include <gtest/gtest.h>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "pinocchio_peer.hpp"
#include "cmtm/core/error.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

struct Robot {
  std::string spec;
  bool floating;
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

INSTANTIATE_TEST_SUITE_P(
    Robots, PinocchioAgreement,
    ::testing::Values(Robot{robot("ur_description/urdf/ur5_robot.urdf"), false},
                      Robot{robot("panda_description/urdf/panda.urdf"), false},
                      Robot{robot("kinova_description/robots/kinova.urdf"), false},
                      Robot{robot("solo_description/robots/solo12.urdf"), true},
                      Robot{robot("anymal_c_simple_description/urdf/anymal.urdf"), true},
                      Robot{robot("go2_description/urdf/go2.urdf"), true},
                      Robot{robot("talos_data/robots/talos_full_v2.urdf"), true},
                      Robot{robot("romeo_description/urdf/romeo.urdf"), true},
                      Robot{robot("g1_description/urdf/g1_29dof_rev_1_0.urdf"), true},
                      Robot{robot("icub_description/robots/icub.urdf"), true}, Robot{"serial:40", false},
                      Robot{"tree:30:tangent", false}, Robot{"humanoid:tangent", false},
                      Robot{"spherical:5:tangent", false}),
    [](const auto& info) { return test::paramName(info.param.spec); });

TEST(PinocchioPeer, RefusesRotationVectorJoints) {
  EXPECT_THROW(peer::PinocchioPeer(loadModel("spherical:3")), Error);
}
