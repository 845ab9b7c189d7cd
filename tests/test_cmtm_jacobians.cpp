// Every CMTM Jacobian against two independent references (forward-mode autodiff and central finite differences of
// the reference Newton-Euler dynamics) on every joint type and both parameterizations, plus structural identities.
#include <gtest/gtest.h>

#include "cmtm/generators.hpp"
#include "cmtm/quantity.hpp"
#include "test_support.hpp"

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
  CmtmWorkspace ws(model);
  double worst_ad = 0, worst_fd = 0;
  for (const Quantity& q : allQuantities(model)) {
    const JacobianResult c = cmtmJacobian(model, s, q, ws);
    const JacobianResult ad = autodiffJacobian(model, s, q);
    const JacobianResult fd = finiteDifferenceJacobian(model, s, q);
    EXPECT_LT(relativeError(c.value, ad.value), 1e-12) << q.name;
    const double e_ad = relativeError(c.jacobian, ad.jacobian), e_fd = relativeError(c.jacobian, fd.jacobian);
    EXPECT_LT(e_ad, 1e-10) << q.name;
    EXPECT_LT(e_fd, 1e-6) << q.name;
    worst_ad = std::max(worst_ad, e_ad);
    worst_fd = std::max(worst_fd, e_fd);
  }
  RecordProperty("worst_autodiff", std::to_string(worst_ad));
  RecordProperty("worst_fd", std::to_string(worst_fd));
}

TEST_P(CmtmAgainstReferences, SingleRowsEqualRowsOfTheFullJacobianAndDdqBlockIsTheMassMatrix) {
  const Model model = loadModel(GetParam().spec);
  const State s = stateFor(model, GetParam().seed);
  CmtmWorkspace ws(model);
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
                         [](const auto& info) {
                           std::string n = info.param.spec.substr(info.param.spec.find_last_of('/') + 1);
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });
