// The coordinate-axis fast path of the joint model (joint_model.hpp): a revolute joint about +-e_k is recognized by
// ModelBuilder, its placement and v x nu agree with the general formulas, and the passes that take the fast path
// (our RNEA, the CMTM light pass, DGC, the adjoint row, the full Jacobian) agree with autodiff of the reference
// dynamics, which keeps the general formula, on a chain with all six signed axes and general ones in between.
#include <gtest/gtest.h>

#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/gradient/cost.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/multibody/joint_model.hpp"
#include "cmtm/multibody/state.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

RigidInertia randomInertia(Rng& rng) {
  RigidInertia in;
  in.mass = rng.uniform(0.5, 2.0);
  in.com = rng.vector3(-0.1, 0.1);
  const Matrix3d R = rng.rotation();
  in.inertia_com = R * rng.vector3(0.01, 0.05).asDiagonal() * R.transpose();
  return in;
}

// Revolute joints about +x, -x, +y, -y, +z, -z and two general axes, in a chain with random offsets; a branch
// so that a link has two children.
Model signedAxisChain(std::uint64_t seed) {
  Rng rng(seed);
  const std::vector<Vector3d> axes = {Vector3d::UnitX(),  -Vector3d::UnitX(), Vector3d(0, 0.6, 0.8),
                                      Vector3d::UnitY(),  -Vector3d::UnitY(), Vector3d::UnitZ(),
                                      -3.0 * Vector3d::UnitZ(), rng.unitVector()};
  ModelBuilder b("signed-axes");
  for (size_t j = 0; j < axes.size(); ++j) {
    LinkSpec s;
    s.name = "l" + std::to_string(j);
    s.parent = j == 0 ? "" : j == 6 ? "l3" : "l" + std::to_string(j - 1);
    s.joint_name = "j" + std::to_string(j);
    s.type = JointType::Revolute;
    s.offset = Pose3d{rng.rotation(), rng.vector3(-0.3, 0.3)};
    s.axis = axes[j];
    s.inertia = randomInertia(rng);
    b.addLink(s);
  }
  return std::move(b).build();
}

}  // namespace

TEST(CoordinateAxis, BuilderRecognizesExactlySignedUnitAxes) {
  const Model model = signedAxisChain(7);
  const std::vector<int> expected = {0, 0, -1, 1, 1, 2, 2, -1};
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    EXPECT_EQ(L.axis_coordinate, expected[static_cast<size_t>(j)]) << L.name;
    if (L.axis_coordinate >= 0) {
      EXPECT_EQ(std::abs(L.axis[L.axis_coordinate]), 1.0) << L.name;
      EXPECT_EQ(L.axis.squaredNorm(), 1.0) << L.name;
    }
  }
  EXPECT_EQ(model.link(1).axis[0], -1.0);
  EXPECT_EQ(model.link(6).axis[2], -1.0);  // -3 e_z normalized to exactly -e_z
  // Nearly a coordinate axis is a general axis; prismatic joints keep the general path.
  ModelBuilder b("near");
  LinkSpec s;
  s.name = "a";
  s.joint_name = "ja";
  s.type = JointType::Revolute;
  s.axis = Vector3d(1e-9, 0, 1);
  s.inertia.mass = 1.0;
  s.inertia.inertia_com = Matrix3d::Identity();
  b.addLink(s);
  s.name = "b";
  s.parent = "a";
  s.joint_name = "jb";
  s.type = JointType::Prismatic;
  s.axis = Vector3d::UnitZ();
  b.addLink(s);
  const Model near = std::move(b).build();
  EXPECT_EQ(near.link(0).axis_coordinate, -1);
  EXPECT_EQ(near.link(1).axis_coordinate, -1);
}

TEST(CoordinateAxis, PlacementAndCrossEqualTheGeneralFormulas) {
  const Model model = signedAxisChain(11);
  Rng rng(12);
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    if (L.axis_coordinate < 0) continue;
    for (int trial = 0; trial < 20; ++trial) {
      // Angles across several turns, including zero and +-pi.
      const double q = trial == 0 ? 0.0 : trial == 1 ? M_PI : trial == 2 ? -M_PI : rng.uniform(-10, 10);
      const double dq = rng.uniform(-3, 3), ddq = rng.uniform(-3, 3);
      JointMotion<double> general, fast;
      computeJointMotion<double>(L, &q, &dq, &ddq, nullptr, general);
      const Pose3d expected = L.offset * general.T;
      Pose3d placed;
      computeJointPlacement(L, &q, &dq, &ddq, fast, placed);  // the coordinate-axis path (axis_coordinate >= 0)
      EXPECT_LT((placed.R - expected.R).cwiseAbs().maxCoeff(), 1e-15) << L.name << " q " << q;
      EXPECT_EQ(placed.p, expected.p) << L.name;
      EXPECT_LT((fast.T.R - general.T.R).cwiseAbs().maxCoeff(), 1e-15) << L.name << " q " << q;
      EXPECT_EQ(fast.nu, general.nu) << L.name;
      EXPECT_EQ(fast.nudot, general.nudot) << L.name;
      const Vector6d v = (Vector6d() << rng.vector3(-2, 2), rng.vector3(-2, 2)).finished();
      Vector6d out = Vector6d::Zero();
      addCrossJointMotion(L, v, fast.nu, out);
      EXPECT_LT((out - crossMotion<double>(v, general.nu)).cwiseAbs().maxCoeff(), 1e-15) << L.name;
    }
  }
}

TEST(CoordinateAxis, FastPassesAgreeWithAutodiffOfTheReference) {
  const Model model = signedAxisChain(21);
  const State s = randomState(model, 22);
  // Our RNEA against the reference torques.
  RneaData<double> rnea(model);
  const VectorXd tau = inverseDynamics(model, s, rnea);
  RneaData<double> ref(model);
  referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), ref);
  EXPECT_LT(relativeError(tau, ref.tau), 1e-13);
  // The full torque Jacobian, the adjoint rows and DGC against autodiff.
  const JacobianResult ad = autodiffJacobian(model, s, parseQuantity(model, "torque"));
  CmtmData data(model);
  computeCmtmDerivatives(model, s, data);
  Eigen::MatrixXd full(model.nv(), 3 * model.nv());
  torqueJacobian(model, data, full);
  EXPECT_LT(relativeError(full, ad.jacobian), 1e-12);
  DgcData dgc(model);
  for (int j = 0; j < model.numLinks(); ++j) {
    Eigen::MatrixXd row(1, 3 * model.nv());
    torqueRowAdjoint(model, s, j, data, dgc, row);
    EXPECT_LT(relativeError(row, ad.jacobian.row(model.link(j).v_index)), 1e-12) << model.link(j).name;
  }
  const Cost cost = parseCost(model, "torque");
  VectorXd grad_ad;
  const double h_ad = autodiffGradient(model, s, cost, grad_ad);
  const double h = dgcGradient(model, s, cost, data, dgc);
  EXPECT_NEAR(h, h_ad, 1e-12 * std::max(1.0, std::abs(h)));
  EXPECT_LT(relativeError(dgc.gradient, grad_ad), 1e-12);
}
