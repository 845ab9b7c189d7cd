// Forward dynamics (the articulated-body algorithm) and its derivatives against two independent references: the
// reference route (mass matrix from the reference RNEA, dense Cholesky) with finite differences and ceres::Jet
// autodiff through it, and the physics closure RNEA(q, dq, FD(q, dq, tau)) = tau. Every model covers every joint
// type and both parameterizations; spherical:5 adds joints at |phi| = 1e-3.
#include <gtest/gtest.h>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/forward_dynamics_derivatives.hpp"
#include "cmtm/dynamics/forward_dynamics.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;

namespace {

// A random state and torques: tau = RNEA(q, dq, ddq) of the random state plus noise, so that FD(q, dq, tau) is a
// generic acceleration (not the state's ddq), scaled like the model's own torques.
struct ForwardInput {
  VectorXd q, dq, tau;
};
ForwardInput randomForwardInput(const Model& model, std::uint64_t seed, bool small_angles = false) {
  State s = randomState(model, seed);
  if (small_angles)  // every rotation-vector joint at |phi| = 1e-3 (the series branch of J_r)
    for (const Link& L : model.links())
      if (hasTorqueCorrection(L)) {
        const int at = L.q_index + (L.type == JointType::Free ? 3 : 0);
        s.q.segment<3>(at) = Vector3d(0.6, -0.48, 0.64).normalized() * 1e-3;
      }
  RneaData<double> rnea(model);
  VectorXd tau = inverseDynamics(model, s, rnea);
  Rng rng(seed + 1000);
  for (int k = 0; k < tau.size(); ++k) tau[k] += rng.uniform(-1, 1);
  return {s.q, s.dq, tau};
}

// The backward error of a solve M X = B: max |M X - B| / (max |M| max |X|), rounding-sized for a stable solve
// however ill-conditioned M is (a humanoid's M spans six orders of magnitude).
double backwardError(const Eigen::MatrixXd& M, const Eigen::MatrixXd& X, const Eigen::MatrixXd& B) {
  return (M * X - B).cwiseAbs().maxCoeff() / (M.cwiseAbs().maxCoeff() * X.cwiseAbs().maxCoeff());
}

// The same links in another gravity field.
Model withGravity(const Model& model, const Vector3d& g) {
  ModelBuilder b(model.name());
  b.setGravity(g);
  for (int i = 0; i < model.numLinks(); ++i) b.addLink(linkSpec(model, i));
  return std::move(b).build();
}

}  // namespace

class ForwardDynamicsOnEveryModel : public ::testing::TestWithParam<std::string> {};

TEST_P(ForwardDynamicsOnEveryModel, AbaMatchesTheReferenceRouteAndClosesTheInverseDynamics) {
  const Model model = loadModel(GetParam());
  AbaData aba(model);
  RneaData<double> ref(model), rnea(model);
  const Model weightless = withGravity(model, Vector3d::Zero());
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const ForwardInput in = randomForwardInput(model, seed);
    const VectorXd ddq = forwardDynamics(model, in.q, in.dq, in.tau, aba);
    VectorXd ddq_ref;
    referenceForwardDynamics<double>(model, in.q, in.dq, in.tau, VectorXd(), ref, ddq_ref);
    EXPECT_LT(relativeError(ddq, ddq_ref), 1e-10) << "seed " << seed;
    const State s{in.q, in.dq, ddq};
    EXPECT_LT(relativeError(inverseDynamics(model, s, rnea), in.tau), 1e-10) << "seed " << seed;
    // Negative control: the same model without gravity (gravity enters only through the root acceleration) must
    // fail the closure, so the closure does see a dropped gravity term.
    AbaData weightless_data(weightless);
    const State w{in.q, in.dq, forwardDynamics(weightless, in.q, in.dq, in.tau, weightless_data)};
    EXPECT_GT(relativeError(inverseDynamics(model, w, rnea), in.tau), 1e-6) << "seed " << seed;
  }
}

TEST_P(ForwardDynamicsOnEveryModel, MassMatrixSolveWithTheArticulatedFactorsIsMInverse) {
  const Model model = loadModel(GetParam());
  AbaData aba(model);
  const ForwardInput in = randomForwardInput(model, 7);
  forwardDynamics(model, in.q, in.dq, in.tau, aba);
  const Eigen::MatrixXd M = test::massMatrixFromRnea(model, in.q);
  Rng rng(8);
  VectorXd b(model.nv()), x(model.nv());
  for (int k = 0; k < b.size(); ++k) b[k] = rng.uniform(-1, 1);
  solveMassMatrix(model, aba, b, x);
  EXPECT_LT(backwardError(M, x, b), 1e-13);
}

TEST_P(ForwardDynamicsOnEveryModel, FullJacobianMatchesAutodiffAndFiniteDifferences) {
  const Model model = loadModel(GetParam());
  ForwardDynamicsDerivativesData data(model);
  for (bool small : {false, true}) {
    const ForwardInput in = randomForwardInput(model, 5, small);
    computeForwardDynamicsDerivatives(model, in.q, in.dq, in.tau, data);
    const JacobianResult ad = autodiffForwardDynamicsJacobian(model, in.q, in.dq, in.tau);
    const JacobianResult fd = finiteDifferenceForwardDynamicsJacobian(model, in.q, in.dq, in.tau);
    EXPECT_LT(relativeError(data.aba.ddq, ad.value), 1e-10) << "small angles " << small;
    EXPECT_LT(relativeError(data.jacobian, ad.jacobian), 1e-9) << "small angles " << small;
    EXPECT_LT(relativeError(data.jacobian, fd.jacobian), 1e-5) << "small angles " << small;
    // The tau block is M^-1: symmetric, and M times it is the identity.
    const Eigen::MatrixXd Minv = data.jacobian.rightCols(model.nv());
    EXPECT_LT(relativeError(Minv, Minv.transpose()), 1e-12);
    EXPECT_LT(backwardError(test::massMatrixFromRnea(model, in.q), Minv,
                            Eigen::MatrixXd::Identity(model.nv(), model.nv())),
              1e-13);
  }
}

TEST_P(ForwardDynamicsOnEveryModel, RowsAndProductsEqualTheFullJacobian) {
  const Model model = loadModel(GetParam());
  ForwardDynamicsDerivativesData data(model), full(model);
  const ForwardInput in = randomForwardInput(model, 9);
  computeForwardDynamicsDerivatives(model, in.q, in.dq, in.tau, full);
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    if (L.nv == 0) continue;
    Eigen::MatrixXd row(L.nv, 3 * model.nv());
    forwardDynamicsRow(model, in.q, in.dq, in.tau, j, data, row);
    EXPECT_LT(relativeError(row, full.jacobian.middleRows(L.v_index, L.nv)), 1e-11) << L.joint_name;
  }
  Rng rng(10);
  VectorXd mu(model.nv()), product(3 * model.nv());
  for (int k = 0; k < mu.size(); ++k) mu[k] = rng.uniform(-1, 1);
  forwardDynamicsVectorJacobian(model, in.q, in.dq, in.tau, mu, data, product);
  EXPECT_LT(relativeError(product, (mu.transpose() * full.jacobian).transpose()), 1e-11);
  // 1/2 sum w ddq^2: its gradient is J^T (w .* ddq), J from autodiff (an independent reference of the whole chain).
  const JacobianResult ad = autodiffForwardDynamicsJacobian(model, in.q, in.dq, in.tau);
  const VectorXd w = mu.cwiseAbs();
  VectorXd gradient(3 * model.nv());
  const double h = accelerationCostGradient(model, in.q, in.dq, in.tau, w, data, gradient);
  EXPECT_NEAR(h, 0.5 * ad.value.dot(w.cwiseProduct(ad.value)), 1e-10 * std::max(1.0, h));
  EXPECT_LT(relativeError(gradient, ad.jacobian.transpose() * w.cwiseProduct(ad.value)), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Models, ForwardDynamicsOnEveryModel, ::testing::ValuesIn(test::allModelSpecs()),
                         [](const auto& info) { return test::paramName(info.param); });

// A massless free-floating base above a revolute root joint about its own z axis: the base's yaw and the joint are
// one motion, so M is exactly singular (rounding leaves a pivot of 1e-16): an error naming the base's joint.
TEST(ForwardDynamics, RedundantMasslessBaseIsSingular) {
  const Model model = withFloatingBase(loadModel("tree:10"));
  AbaData aba(model);
  const ForwardInput in = randomForwardInput(model, 21);
  try {
    forwardDynamics(model, in.q, in.dq, in.tau, aba);
    FAIL() << "no error for a redundant base";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("root_joint"), std::string::npos) << e.what();
  }
}

// A massless leaf makes M singular: an error naming its joint, not NaN.
TEST(ForwardDynamics, SingularMassMatrixIsAnErrorNamingTheJoint) {
  ModelBuilder b("massless_leaf");
  LinkSpec base;
  base.name = "base";
  base.joint_name = "j0";
  base.type = JointType::Revolute;
  base.inertia.mass = 1.0;
  base.inertia.com = Vector3d(0.1, 0, 0);
  base.inertia.inertia_com = Matrix3d::Identity() * 0.01;
  b.addLink(base);
  LinkSpec leaf = base;
  leaf.name = "tip";
  leaf.parent = "base";
  leaf.joint_name = "tip_joint";
  leaf.inertia = RigidInertia();  // no mass
  b.addLink(leaf);
  const Model model = std::move(b).build();
  AbaData aba(model);
  const VectorXd zero = VectorXd::Zero(2);
  try {
    forwardDynamics(model, zero, zero, zero, aba);
    FAIL() << "no error for a massless leaf";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tip_joint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
  // A point mass on the leaf's axis: mass but no inertia about the axis, singular as well.
  ModelBuilder b2("point_on_axis");
  b2.addLink(base);
  leaf.inertia.mass = 0.5;
  b2.addLink(leaf);
  const Model on_axis = std::move(b2).build();
  AbaData aba2(on_axis);
  EXPECT_THROW(forwardDynamics(on_axis, zero, zero, zero, aba2), Error);
}

TEST(ForwardDynamics, BadInputIsAnErrorNamingTheField) {
  const Model model = loadModel("serial:4");
  AbaData aba(model);
  const VectorXd ok = VectorXd::Zero(4);
  VectorXd nan = ok;
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  try {
    forwardDynamics(model, ok, ok, nan, aba);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tau[2]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(forwardDynamics(model, ok, ok, VectorXd::Zero(3), aba), Error);
  const Model other = loadModel("serial:5");
  EXPECT_THROW(forwardDynamics(other, VectorXd::Zero(5), VectorXd::Zero(5), VectorXd::Zero(5), aba), Error);
  AbaData fresh(model);
  VectorXd x(4);
  EXPECT_THROW(solveMassMatrix(model, fresh, ok, x), Error);  // no factors yet
  // Nothing moves: empty results, not an error and not a read of an empty pivot.
  ModelBuilder b("welded");
  LinkSpec only;
  only.name = "body";
  only.inertia.mass = 1.0;
  b.addLink(only);
  const Model welded = std::move(b).build();
  ForwardDynamicsDerivativesData data(welded);
  const VectorXd none(0), q = VectorXd::Zero(welded.nq());
  computeForwardDynamicsDerivatives(welded, q, none, none, data);
  EXPECT_EQ(data.jacobian.size(), 0);
  EXPECT_EQ(data.aba.ddq.size(), 0);
}

// Long chains take the dense route (Cholesky and blocked solves, dense_mass_matrix); branched trees the sparse one.
TEST(ForwardDynamics, DenseRouteOnLongChainsMatchesAutodiff) {
  for (const char* spec : {"serial:24", "spherical:7", "spherical:7:tangent"}) {
    const Model model = loadModel(spec);
    ForwardDynamicsDerivativesData data(model);
    EXPECT_TRUE(data.dense_mass_matrix) << spec;
    const ForwardInput in = randomForwardInput(model, 31);
    computeForwardDynamicsDerivatives(model, in.q, in.dq, in.tau, data);
    const JacobianResult ad = autodiffForwardDynamicsJacobian(model, in.q, in.dq, in.tau);
    EXPECT_LT(relativeError(data.jacobian, ad.jacobian), 1e-9) << spec;
  }
  EXPECT_FALSE(ForwardDynamicsDerivativesData(loadModel("humanoid")).dense_mass_matrix);
}
