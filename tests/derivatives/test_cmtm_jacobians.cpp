// Every CMTM Jacobian against two independent references (forward-mode autodiff and central finite differences of
// the reference Newton-Euler dynamics) on every joint type and both parameterizations, plus structural identities.
#include <gtest/gtest.h>

#include <iomanip>
#include <sstream>

#include "cmtm/multibody/generators.hpp"
#include "cmtm/spatial/so3.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "test_support.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "derivatives/cmtm_pass.hpp"  // private: the pitfall policy of the negative controls

using namespace cmtm;
using cmtm::test::fixture;
using cmtm::test::relativeError;

namespace {

struct Case {
  std::string spec;
  std::uint64_t seed;
};

// spherical:5 states with one joint at |phi| = 1e-3 (series branch) and one at |phi| = 3.0 (near pi).
State stateFor(const Model& model, std::uint64_t seed) {
  State s = randomState(model, seed);
  if (model.name().rfind("spherical:", 0) == 0 && model.link(0).param == Parameterization::Coordinates) {
    s.q.segment<3>(0) = Vector3d(0.6, -0.48, 0.64).normalized() * 1e-3;
    s.q.segment<3>(3) = Vector3d(-0.2, 0.9, 0.3).normalized() * 3.0;
  }
  return s;
}

}  // namespace

class CmtmAgainstReferences : public ::testing::TestWithParam<Case> {};

TEST_P(CmtmAgainstReferences, EveryQuantityMatchesAutodiffAndFiniteDifferences) {
  const Model model = loadModel(GetParam().spec);
  const State s = stateFor(model, GetParam().seed);
  CmtmData ws(model);
  double worst_ad = 0, worst_fd = 0;
  for (const Quantity& q : allQuantities(model)) {
    const JacobianResult c = cmtmJacobian(model, s, q, ws);
    const JacobianResult ad = autodiffJacobian(model, s, q);
    const JacobianResult fd = finiteDifferenceJacobian(model, s, q);
    // Forward dynamics solves with M, whose condition number (1e4 on spherical:5) scales the rounding of ddq.
    EXPECT_LT(relativeError(c.value, ad.value), isForwardDynamicsQuantity(q.kind) ? 1e-10 : 1e-12) << q.name;
    const double e_ad = relativeError(c.jacobian, ad.jacobian), e_fd = relativeError(c.jacobian, fd.jacobian);
    EXPECT_LT(e_ad, 1e-10) << q.name;
    EXPECT_LT(e_fd, 1e-6) << q.name;
    worst_ad = std::max(worst_ad, e_ad);
    worst_fd = std::max(worst_fd, e_fd);
  }
  std::ostringstream worst;
  worst << std::scientific << std::setprecision(2) << "autodiff " << worst_ad << ", fd " << worst_fd;
  RecordProperty("worst_relative_error", worst.str());
}

TEST_P(CmtmAgainstReferences, SingleRowsEqualRowsOfTheFullJacobianAndDdqBlockIsTheMassMatrix) {
  const Model model = loadModel(GetParam().spec);
  const State s = stateFor(model, GetParam().seed);
  CmtmData ws(model);
  computeCmtmDerivatives(model, s, ws);
  const int nv = model.nv();
  Eigen::MatrixXd full(nv, 3 * nv);
  torqueJacobian(model, ws, full);
  for (const Link& L : model.links()) {
    if (L.nv == 0) continue;
    Eigen::MatrixXd row(L.nv, 3 * nv);
    torqueRowJacobian(model, ws, model.findLink(L.name), row);
    EXPECT_LT(relativeError(row, full.middleRows(L.v_index, L.nv)), 1e-15) << L.joint_name;
  }
  const Eigen::MatrixXd M = full.rightCols(nv);
  EXPECT_LT(relativeError(M, M.transpose()), 1e-14);
  EXPECT_LT(relativeError(M, test::massMatrixFromRnea(model, s.q)), 1e-13);
}

INSTANTIATE_TEST_SUITE_P(Models, CmtmAgainstReferences,
                         ::testing::Values(Case{"serial:7", 101}, Case{"tree:10", 102}, Case{"tree:14:tangent", 103},
                                           Case{"spherical:5", 104}, Case{"spherical:5:tangent", 105},
                                           Case{"humanoid", 106}, Case{"humanoid:tangent", 107},
                                           Case{fixture("serial_arm.urdf"), 108},
                                           Case{fixture("branching_tree.urdf"), 109},
                                           Case{fixture("floating_quadruped.urdf"), 110}),
                         [](const auto& info) { return test::paramName(info.param.spec); });

// Negative controls: each pitfall of docs/theory.md §9, injected on purpose, must be caught by the autodiff comparison.
struct Pitfall {
  const char* name;
  std::string spec;
  std::string quantity;
  void (*inject)(detail::PitfallInjection&);
};

class PitfallIsDetected : public ::testing::TestWithParam<Pitfall> {};

TEST_P(PitfallIsDetected, WrongVariantDiffersFromAutodiff) {
  const Pitfall& p = GetParam();
  const Model model = loadModel(p.spec);
  const State s = randomState(model, 201);
  const Quantity q = parseQuantity(model, p.quantity);
  const JacobianResult ad = autodiffJacobian(model, s, q);
  CmtmData data(model);
  JacobianResult r;
  // The release pass, and the same pass with no pitfall through the test-only policy: both correct.
  EXPECT_LT(relativeError(cmtmJacobian(model, s, q, data).jacobian, ad.jacobian), 1e-10) << "correct variant";
  detail::PitfallInjection pitfalls;
  detail::computeCmtmDerivativesWith(model, s, data, pitfalls);
  getQuantityJacobian(model, data, q, r);
  EXPECT_LT(relativeError(r.jacobian, ad.jacobian), 1e-10) << "policy without a pitfall";
  p.inject(pitfalls);
  detail::computeCmtmDerivativesWith(model, s, data, pitfalls);
  getQuantityJacobian(model, data, q, r);
  EXPECT_GT(relativeError(r.jacobian, ad.jacobian), 1e-3) << p.name << " not detected";
}

INSTANTIATE_TEST_SUITE_P(
    Spec9, PitfallIsDetected,
    ::testing::Values(
        Pitfall{"N1_drop_joint_frame_motion", "serial:6", "torque",
                [](detail::PitfallInjection& x) { x.drop_joint_frame_motion = true; }},
        Pitfall{"N6_unprimed_composite", "tree:10", "wrench", [](detail::PitfallInjection& x) { x.unprimed_composite = true; }},
        Pitfall{"N7_drop_gravity_term", "serial:6", "joint-force:link3_joint",
                [](detail::PitfallInjection& x) { x.drop_gravity_term = true; }},
        Pitfall{"N2_drop_torque_correction", "spherical:5", "torque",
                [](detail::PitfallInjection& x) { x.drop_torque_correction = true; }},
        Pitfall{"N2_drop_torque_correction_free", "humanoid", "torque-row:pelvis_joint",
                [](detail::PitfallInjection& x) { x.drop_torque_correction = true; }},
        Pitfall{"N3_naive_jet_coordinates", "spherical:5", "link:link5",
                [](detail::PitfallInjection& x) { x.naive_joint_jet = true; }},
        Pitfall{"N4_naive_jet_tangent", "humanoid:tangent", "link:l_hand",
                [](detail::PitfallInjection& x) { x.naive_joint_jet = true; }}),
    [](const auto& info) { return std::string(info.param.name); });

// Pitfall N8: a finite difference of a tangent free base that holds the world twist fixed computes a different
// Jacobian; ours holds the body twist (docs/theory.md §9 protocol) and must agree with CMTM where N8 does not.
TEST(FiniteDifferenceProtocol, TangentBaseHoldsTheBodyTwist) {
  const Model model = loadModel("humanoid:tangent");
  const State s = randomState(model, 202);
  const Quantity q = parseQuantity(model, "torque");
  CmtmData ws(model);
  const JacobianResult c = cmtmJacobian(model, s, q, ws);
  EXPECT_LT(relativeError(c.jacobian, finiteDifferenceJacobian(model, s, q).jacobian), 1e-6);
  // N8: perturb the base orientation while keeping its world-frame twist: dq_body = R_+^T R dq_body.
  const double h = 1e-6;
  RneaData<double> data(model);
  Eigen::MatrixXd wrong(model.nv(), 3);
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd t[2];
    for (int sign = 0; sign < 2; ++sign) {
      const double e = sign == 0 ? h : -h;
      VectorXd delta = VectorXd::Zero(model.nv());
      delta[3 + k] = e;
      const Matrix3d dR = expSO3<double>(Vector3d(Vector3d::Unit(k) * e));
      State p = s;
      p.dq.segment<3>(0) = dR.transpose() * s.dq.segment<3>(0);
      p.dq.segment<3>(3) = dR.transpose() * s.dq.segment<3>(3);
      p.ddq.segment<3>(0) = dR.transpose() * s.ddq.segment<3>(0);
      p.ddq.segment<3>(3) = dR.transpose() * s.ddq.segment<3>(3);
      referenceInverseDynamics<double>(model, p.q, p.dq, p.ddq, delta, data);
      t[sign] = data.tau;
    }
    wrong.col(k) = (t[0] - t[1]) / (2 * h);
  }
  EXPECT_GT(relativeError(c.jacobian.middleCols(3, 3), wrong), 1e-3);
}

// Forward kinematics as a chain of CMTM products equals the vector recursion of the reference to round-off.
TEST(CmtmForwardKinematics, ChainProductMatchesReferenceRecursion) {
  for (const std::string& spec : test::allModelSpecs()) {
    const Model model = loadModel(spec);
    const State s = randomState(model, 301);
    CmtmData ws(model);
    computeCmtmDerivatives(model, s, ws);
    RneaData<double> data(model);
    referenceInverseDynamics<double>(model, s.q, s.dq, s.ddq, VectorXd(), data);
    const VectorXd& tau = data.tau;
    for (int j = 0; j < model.numLinks(); ++j) {
      const size_t u = static_cast<size_t>(j);
      const Cmtm& C = ws.oXi[u];
      EXPECT_LT((C.T.R - data.oMi[u].R).cwiseAbs().maxCoeff(), 1e-14) << spec;
      EXPECT_LT(relativeError(C.T.p, data.oMi[u].p), 1e-14) << spec;
      EXPECT_LT(relativeError(C.v, data.v[u]), 1e-14) << spec;
      EXPECT_LT(relativeError(C.a, data.a[u]), 1e-13) << spec;
    }
    EXPECT_LT(relativeError(ws.tau, tau), 1e-14) << spec;
    EXPECT_LT(relativeError(ws.fw, data.fw), 1e-14) << spec;
  }
}

// Every per-model object is refused on another model: CmtmData of serial:7 on tree:5 (the same nv, other parents)
// filled its arrays by the wrong tree without a word; a Quantity parsed on one model read another's link indices.
TEST(ModelBoundObjects, AreRefusedOnAnotherModel) {
  const Model serial = loadModel("serial:7"), tree = loadModel("tree:5"), again = loadModel("serial:7");
  ASSERT_EQ(serial.nv(), tree.nv());
  ASSERT_NE(serial.structureFingerprint(), tree.structureFingerprint());
  CmtmData data(serial);
  const State s = randomState(tree, 1);
  EXPECT_THROW(computeCmtmDynamics(tree, s, data), Error);
  EXPECT_THROW(computeCmtmDerivatives(tree, s, data), Error);
  Eigen::MatrixXd out(tree.nv(), 3 * tree.nv());
  EXPECT_THROW(torqueJacobian(tree, data, out), Error);
  const Quantity q = parseQuantity(serial, "link:link5");
  CmtmData tree_data(tree);
  computeCmtmDerivatives(tree, s, tree_data);
  JacobianResult r;
  EXPECT_THROW(getQuantityJacobian(tree, tree_data, q, r), Error);
  try {
    computeCmtmDynamics(tree, s, data);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CmtmData was made for another model than 'tree:5'"), std::string::npos) << e.what();
  }
  // Another build of the same model takes them.
  EXPECT_NO_THROW(computeCmtmDerivatives(again, randomState(again, 1), data));
  EXPECT_NO_THROW(getQuantityJacobian(again, data, q, r));
}
