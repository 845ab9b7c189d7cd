// Reference RNEA against physics that does not come from the code under test: mass-matrix symmetry and
// definiteness, power balance along trajectories, textbook closed forms, and invariance under fixed-joint merging.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/io/json_model.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/spatial/so3.hpp"
#include "cmtm/io/urdf_loader.hpp"
#include "test_support.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/reference/finite_difference.hpp"

using namespace cmtm;
using cmtm::test::fixture;
using cmtm::test::relativeError;

class EveryModel : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryModel, MassMatrixIsSymmetricPositiveDefinite) {
  const Model model = loadModel(GetParam());
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const Eigen::MatrixXd M = test::massMatrixFromRnea(model, randomState(model, seed).q);
    EXPECT_LT(relativeError(M, M.transpose()), 1e-13) << "seed " << seed;
    const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff();
    EXPECT_GT(min_eig, 0.0) << "seed " << seed;
  }
}

// d/dt (T + V) = dq . tau along a smooth trajectory, checked by central differences in time. Every joint moves
// along a polynomial in its coordinates; tangent joints follow the same rotation, converted to quaternions and
// body rates (omega = J_r(phi) dphi), so both parameterizations are tested on the same motion.
TEST_P(EveryModel, PowerBalanceAlongTrajectory) {
  const Model model = loadModel(GetParam());
  // The coordinate twin of the model: same links, every spherical/free joint in rotation-vector coordinates.
  ModelBuilder b(model.name());
  b.setGravity(model.gravity());
  for (int i = 0; i < model.numLinks(); ++i) {
    LinkSpec s = linkSpec(model, i);
    s.param = Parameterization::Coordinates;
    b.addLink(s);
  }
  const Model coord = std::move(b).build();
  Rng rng(21);
  VectorXd c0(coord.nq()), c1(coord.nq()), c2(coord.nq()), c3(coord.nq());
  c0 = randomState(coord, 22).q;
  for (int k = 0; k < coord.nq(); ++k) {
    c1[k] = rng.uniform(-1, 1);
    c2[k] = rng.uniform(-1, 1);
    c3[k] = rng.uniform(-1, 1);
  }
  // The coordinate trajectory at time t, and the model's own state on it.
  const auto coordState = [&](double t) {
    return State{c0 + t * c1 + t * t * c2 + t * t * t * c3, c1 + 2 * t * c2 + 3 * t * t * c3, 2 * c2 + 6 * t * c3};
  };
  const auto modelState = [&](double t) {
    const State x = coordState(t);
    State s = neutralState(model);
    for (int i = 0; i < model.numLinks(); ++i) {
      const Link& L = model.link(i);
      const Link& C = coord.link(i);
      if (L.param != Parameterization::Tangent) {
        s.q.segment(L.q_index, L.nq) = x.q.segment(C.q_index, C.nq);
        s.dq.segment(L.v_index, L.nv) = x.dq.segment(C.v_index, C.nv);
        s.ddq.segment(L.v_index, L.nv) = x.ddq.segment(C.v_index, C.nv);
        continue;
      }
      JointMotion<double> m;
      computeJointMotion<double>(C, x.q.data() + C.q_index, x.dq.data() + C.v_index, x.ddq.data() + C.v_index,
                                 static_cast<const double*>(nullptr), m);
      const int rot = L.type == JointType::Free ? 3 : 0;
      if (rot) s.q.segment<3>(L.q_index) = x.q.segment<3>(C.q_index);
      s.q.segment<4>(L.q_index + rot) = rotationToQuaternion(m.T.R);
      s.dq.segment(L.v_index, L.nv) = (L.type == JointType::Free ? m.nu : Vector6d(m.nu)).tail(L.nv);
      s.ddq.segment(L.v_index, L.nv) = m.nudot.tail(L.nv);
    }
    return s;
  };
  RneaData<double> data(model);
  const auto energy = [&](double t) {
    const State s = modelState(t);
    referenceForwardKinematics<double>(model, s.q, s.dq, s.ddq, VectorXd(), data);
    return kineticEnergy(model, data) + potentialEnergy(model, data);
  };
  for (double t : {0.0, 0.13, 0.31}) {
    const double h = 1e-5;
    const double dE = (energy(t + h) - energy(t - h)) / (2 * h);
    const State s = modelState(t);
    const double power = s.dq.dot(inverseDynamics(model, s, data));
    EXPECT_NEAR(dE, power, 1e-6 * std::max(1.0, std::abs(power))) << "t = " << t;
  }
}

// The RNEA unit (gravity folded into the root acceleration, docs/theory.md §4) against the reference recursion that
// adds -M_j g_j per link: the same torques, wrench, twists and forces; its accelerations are a_j - R_j^T g; world
// poses only when asked for. Negative control: gravity really enters (turning it off changes the torques).
TEST_P(EveryModel, RneaUnitWithFoldedGravityEqualsTheReference) {
  const Model model = loadModel(GetParam());
  for (std::uint64_t seed : {21u, 22u}) {
    const State s = randomState(model, seed);
    RneaData<double> ref(model), fast(model);
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), ref);
    inverseDynamics(model, s, fast, {true});
    EXPECT_LT(relativeError(fast.tau, ref.tau), 1e-13) << "seed " << seed;
    EXPECT_LT(relativeError(fast.fw, ref.fw), 1e-13) << "seed " << seed;
    for (int j = 0; j < model.numLinks(); ++j) {
      const size_t u = static_cast<size_t>(j);
      EXPECT_LT(relativeError(fast.v[u], ref.v[u]), 1e-13) << "link " << j;
      const Vector6d a_rel = ref.a[u] - bodyGravity<double>(ref.oMi[u].R, model.gravity());
      EXPECT_LT(relativeError(fast.a[u], a_rel), 1e-13) << "link " << j;
      EXPECT_LT(relativeError(fast.f[u], ref.f[u]), 1e-13) << "link " << j;
      EXPECT_LT(relativeError(fast.fJ[u], ref.fJ[u]), 1e-13) << "link " << j;
      EXPECT_LT((fast.oMi[u].R - ref.oMi[u].R).cwiseAbs().maxCoeff(), 1e-14) << "link " << j;
      EXPECT_LT(relativeError(fast.oMi[u].p, ref.oMi[u].p), 1e-14) << "link " << j;
    }
    if (model.totalMass() > 0) {
      ModelBuilder b(model.name());
      b.setGravity(Vector3d::Zero());
      for (int j = 0; j < model.numLinks(); ++j) b.addLink(linkSpec(model, j));
      const Model weightless = std::move(b).build();
      RneaData<double> none(weightless);
      EXPECT_GT(relativeError(inverseDynamics(weightless, s, none), ref.tau), 1e-6) << "gravity left no trace";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(test::allModelSpecs()));

// A single free rigid body against the textbook Newton-Euler equations written at the COM in the world frame.
TEST(ReferenceDynamics, SingleRigidBodyMatchesNewtonEulerAtTheCom) {
  Rng rng(31);
  const double m = 2.5;
  const Vector3d c(0.1, -0.05, 0.2);
  const Matrix3d Q = rng.rotation();
  const Matrix3d Ic = Q * Vector3d(0.03, 0.05, 0.06).asDiagonal() * Q.transpose();
  LinkSpec spec;
  spec.name = "body";
  spec.type = JointType::Free;
  spec.param = Parameterization::Tangent;
  spec.inertia = RigidInertia{m, c, Ic};
  const Vector3d g(0.3, -0.2, -9.81);
  ModelBuilder b("body");
  b.setGravity(g);
  b.addLink(spec);
  const Model model = std::move(b).build();
  const State s = randomState(model, 32);
  RneaData<double> data(model);
  const VectorXd tau = inverseDynamics(model, s, data);

  const Matrix3d R = quaternionToRotation<double>(s.q.segment<4>(3));
  const Vector3d p = s.q.head<3>(), nu = s.dq.head<3>(), w = s.dq.tail<3>(), nud = s.ddq.head<3>(),
                 wd = s.ddq.tail<3>();
  const Vector3d ac = R * (nud + wd.cross(c) + w.cross(nu + w.cross(c)));  // world COM acceleration
  const Vector3d Fw = m * (ac - g);
  const Matrix3d Iw = R * Ic * R.transpose();
  const Vector3d ww = R * w;
  const Vector3d nc = Iw * (R * wd) + ww.cross(Iw * ww);  // Euler's equation about the COM
  const Vector3d Fb = R.transpose() * Fw;
  const Vector3d nb = R.transpose() * nc + c.cross(Fb);
  Vector6d expected;
  expected << Fb, nb;
  EXPECT_LT(relativeError(tau, expected), 1e-14);
  Vector6d fw;
  fw << Fw, (p + R * c).cross(Fw) + nc;
  EXPECT_LT(relativeError(data.fw, fw), 1e-14);
}

// Two-link planar arm (rotation about z, gravity along -y) against the closed-form M(q), Coriolis and gravity.
TEST(ReferenceDynamics, TwoLinkPlanarArmMatchesClosedForm) {
  const double m1 = 1.3, m2 = 0.8, l1 = 0.6, lc1 = 0.25, lc2 = 0.3, I1 = 0.04, I2 = 0.02, g = 9.81;
  const auto link = [](const std::string& name, const std::string& parent, double x, double mass, double lc,
                       double izz) {
    LinkSpec s;
    s.name = name;
    s.parent = parent;
    s.type = JointType::Revolute;
    s.axis = Vector3d::UnitZ();
    s.offset.p = Vector3d(x, 0, 0);
    s.inertia = RigidInertia{mass, Vector3d(lc, 0, 0), Vector3d(0.01, 0.03, izz).asDiagonal()};
    return s;
  };
  ModelBuilder b("planar2");
  b.setGravity(Vector3d(0, -g, 0));
  b.addLink(link("l1", "", 0, m1, lc1, I1));
  b.addLink(link("l2", "l1", l1, m2, lc2, I2));
  const Model model = std::move(b).build();
  RneaData<double> data(model);
  Rng rng(41);
  for (int trial = 0; trial < 5; ++trial) {
    State s{Eigen::Vector2d(rng.uniform(-3, 3), rng.uniform(-3, 3)), Eigen::Vector2d(rng.uniform(-2, 2), rng.uniform(-2, 2)),
            Eigen::Vector2d(rng.uniform(-2, 2), rng.uniform(-2, 2))};
    const double q1 = s.q[0], q2 = s.q[1], dq1 = s.dq[0], dq2 = s.dq[1];
    const double M11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * std::cos(q2)) + I1 + I2;
    const double M12 = m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2;
    const double M22 = m2 * lc2 * lc2 + I2;
    const double h = -m2 * l1 * lc2 * std::sin(q2);
    const double G1 = (m1 * lc1 + m2 * l1) * g * std::cos(q1) + m2 * lc2 * g * std::cos(q1 + q2);
    const double G2 = m2 * lc2 * g * std::cos(q1 + q2);
    const Eigen::Vector2d expected(M11 * s.ddq[0] + M12 * s.ddq[1] + h * dq2 * dq2 + 2 * h * dq1 * dq2 + G1,
                                   M12 * s.ddq[0] + M22 * s.ddq[1] - h * dq1 * dq1 + G2);
    EXPECT_LT(relativeError(inverseDynamics(model, s, data), expected), 1e-14) << "trial " << trial;
  }
}

// Torques of the URDF branching tree (neck merged into the torso by the loader) equal those of the hand-written
// JSON model that keeps the neck as its own fixed-joint link, matched by joint name.
TEST(ReferenceDynamics, FixedJointMergingLeavesTorquesUnchanged) {
  const Model merged = loadUrdf(fixture("branching_tree.urdf"));
  const Model unmerged = loadJsonModel(fixture("branching_tree.json"));
  ASSERT_EQ(merged.nv(), unmerged.nv());
  ASSERT_LT(merged.numLinks(), unmerged.numLinks());
  const State a = randomState(merged, 51);
  State u = neutralState(unmerged);
  for (const Link& L : merged.links()) {
    if (L.nv == 0) continue;
    const Link& U = unmerged.link(unmerged.findLink(L.name));
    ASSERT_EQ(U.joint_name, L.joint_name);
    u.q[U.q_index] = a.q[L.q_index];
    u.dq[U.v_index] = a.dq[L.v_index];
    u.ddq[U.v_index] = a.ddq[L.v_index];
  }
  RneaData<double> dm(merged), du(unmerged);
  const VectorXd tm = inverseDynamics(merged, a, dm, {true}), tu = inverseDynamics(unmerged, u, du, {true});
  for (const Link& L : merged.links()) {
    if (L.nv == 0) continue;
    const Link& U = unmerged.link(unmerged.findLink(L.name));
    EXPECT_NEAR(tm[L.v_index], tu[U.v_index], 1e-12 * std::max(1.0, std::abs(tu[U.v_index]))) << L.joint_name;
  }
  EXPECT_LT(relativeError(dm.fw, du.fw), 1e-13);
  // The merged link stays addressable, at the same world pose.
  const Frame neck = merged.frame("neck");
  const Pose3d Tm = dm.oMi[static_cast<size_t>(neck.link)] * neck.offset;
  const Pose3d& Tu = du.oMi[static_cast<size_t>(unmerged.findLink("neck"))];
  EXPECT_LT((Tm.p - Tu.p).norm() + (Tm.R - Tu.R).norm(), 1e-13);
}

// Spherical joints in both parameterizations describe the same physics: tau_coord = J_r^T tau_tangent.
TEST(ReferenceDynamics, CoordinateAndTangentSphericalJointsAgree) {
  const Model coord = makeSphericalArm(5, 61, Parameterization::Coordinates);
  const Model tan = makeSphericalArm(5, 61, Parameterization::Tangent);
  const State c = randomState(coord, 62);
  State t = neutralState(tan);
  for (int i = 0; i < coord.numLinks(); ++i) {
    JointMotion<double> m;
    const Link& L = coord.link(i);
    computeJointMotion<double>(L, c.q.data() + L.q_index, c.dq.data() + L.v_index, c.ddq.data() + L.v_index,
                               static_cast<const double*>(nullptr), m);
    t.q.segment<4>(4 * i) = rotationToQuaternion(m.T.R);
    t.dq.segment<3>(3 * i) = m.nu.tail<3>();
    t.ddq.segment<3>(3 * i) = m.nudot.tail<3>();
  }
  RneaData<double> dc(coord), dt(tan);
  const VectorXd tc = inverseDynamics(coord, c, dc), tt = inverseDynamics(tan, t, dt);
  for (int i = 0; i < 5; ++i) {
    const Matrix3d Jr = rightJacobian<double>(Vector3d(c.q.segment<3>(3 * i)));
    EXPECT_LT(relativeError(tc.segment<3>(3 * i), Jr.transpose() * tt.segment<3>(3 * i)), 1e-12) << i;
  }
}

TEST(ReferenceDynamics, ExternalWrenchEqualsRootJointForceInWorld) {
  for (const std::string spec : {"humanoid", "humanoid:tangent", "serial:5"}) {
    const Model model = loadModel(spec);
    RneaData<double> data(model);
    inverseDynamics(model, randomState(model, 71), data, {true});
    const int r = model.roots()[0];
    const Vector6d expected = data.oMi[static_cast<size_t>(r)].actForce(data.fJ[static_cast<size_t>(r)]);
    EXPECT_LT(relativeError(data.fw, expected), 1e-14) << spec;
  }
}

TEST(ReferenceDynamics, ZmpOfAStandingBodyIsUnderItsCom) {
  // A body at rest: the ground reaction is m g at the COM, so the ZMP is the COM's projection on the plane.
  ModelBuilder b("block");
  LinkSpec s;
  s.name = "block";
  s.type = JointType::Free;
  s.param = Parameterization::Tangent;
  s.inertia = RigidInertia{3.0, Vector3d(0.1, 0.2, 0.3), Matrix3d::Identity() * 0.01};
  b.addLink(s);
  const Model model = std::move(b).build();
  State x = neutralState(model);
  x.q.head<3>() = Vector3d(0.5, -0.4, 1.0);
  RneaData<double> data(model);
  inverseDynamics(model, x, data);
  const Eigen::Vector2d zmp = zmpOnPlane(data.fw, 0.05);
  EXPECT_NEAR(zmp.x(), 0.6, 1e-14);
  EXPECT_NEAR(zmp.y(), -0.2, 1e-14);
}

TEST(ReferenceDynamics, ZmpWithoutVerticalForceIsAnError) {
  Vector6d fw = Vector6d::Zero();
  fw[0] = 3.0;
  fw[2] = 1e-9;
  EXPECT_THROW(zmpOnPlane(fw, 0.0), Error);
}

// A robot falling at almost g has |F_z| far below its weight but far above 1e-6 N: the absolute threshold reported
// a ZMP metres away (found by the first hostile-input round); the threshold relative to the weight makes it an error, on the CMTM and the
// reference routes alike.
TEST(ReferenceDynamics, ZmpThresholdIsRelativeToTheWeight) {
  const Model model = loadModel("humanoid");  // free base in coordinates, first 6 DOF
  const double weight = model.totalMass() * model.gravity().norm();
  EXPECT_DOUBLE_EQ(zmpMinVerticalForce(model), 1e-3 * weight);
  State x = neutralState(model);
  x.ddq[2] = -9.81 * (1.0 - 1e-5);  // the whole robot accelerates down at 0.99999 g
  RneaData<double> data(model);
  inverseDynamics(model, x, data);
  ASSERT_GT(std::abs(data.fw[2]), 1e-6);
  ASSERT_LT(std::abs(data.fw[2]), 1e-3 * weight);
  const Quantity zmp = parseQuantity(model, "zmp");
  CmtmData cmtm(model);
  EXPECT_THROW(cmtmJacobian(model, x, zmp, cmtm), Error);
  EXPECT_THROW(finiteDifferenceJacobian(model, x, zmp), Error);
  const Cost cost = parseCost(model, "zmp:0,0");
  DgcData dgc(model);
  EXPECT_THROW(dgcGradient(model, x, cost, cmtm, dgc), Error);
  x.ddq[2] = 0.0;  // standing still: defined
  EXPECT_NO_THROW(cmtmJacobian(model, x, zmp, cmtm));
}

TEST(ReferenceDynamics, WrongStateSizeIsAnError) {
  const Model model = loadModel("serial:3");
  RneaData<double> data(model);
  State s = randomState(model, 1);
  s.dq.resize(2);
  EXPECT_THROW(inverseDynamics(model, s, data), Error);
}
