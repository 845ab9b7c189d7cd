// DGC gradients against the Jacobian route, autodiff and finite differences for every cost family; the Suleiman
// baseline against CMTM; no allocation in the DGC pass.
#include <gtest/gtest.h>

#include <optional>

#include "cmtm/gradient/dgc.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "test_support.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "cmtm/reference/autodiff.hpp"
#include "cmtm/gradient/jacobian_route.hpp"

using namespace cmtm;
using cmtm::test::fixture;
using cmtm::test::relativeError;

class DgcAgainstReferences : public ::testing::TestWithParam<std::string> {};

TEST_P(DgcAgainstReferences, EveryCostFamily) {
  const Model model = loadModel(GetParam());
  const State s = randomState(model, 401);
  CmtmData cmtm(model);
  DgcData dgc(model);
  JacobianRouteData ws(model);
  for (const std::string& text : validationCosts(model)) {
    const Cost cost = parseCost(model, text);
    const double h = dgcGradient(model, s, cost, cmtm, dgc);
    VectorXd route, ad, fd;
    const double h_route = jacobianRouteGradient(model, s, cost, cmtm, ws);
    route = ws.gradient;
    const double h_ad = autodiffGradient(model, s, cost, ad);
    finiteDifferenceGradient(model, s, cost, fd);
    EXPECT_NEAR(h, h_route, 1e-12 * std::max(1.0, std::abs(h))) << text;
    EXPECT_NEAR(h, h_ad, 1e-12 * std::max(1.0, std::abs(h))) << text;
    EXPECT_LT(relativeError(dgc.gradient, route), 1e-12) << text;
    EXPECT_LT(relativeError(dgc.gradient, ad), 1e-10) << text;
    EXPECT_LT(relativeError(dgc.gradient, fd), 1e-6) << text;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, DgcAgainstReferences,
                         ::testing::Values("serial:7", "tree:12", "tree:12:tangent", "spherical:5", "spherical:5:tangent",
                                           "humanoid", "humanoid:tangent", fixture("serial_arm.urdf")),
                         [](const auto& info) { return test::paramName(info.param); });

TEST(Dgc, NoAllocationPerEvaluation) {
  // Covered by test_no_allocation for the pass itself; here: repeated gradients give identical results.
  const Model model = loadModel("humanoid:tangent");
  const State s = randomState(model, 402);
  const Cost cost = parseCost(model, validationCosts(model).back());
  CmtmData cmtm(model);
  DgcData dgc(model);
  dgcGradient(model, s, cost, cmtm, dgc);
  const VectorXd first = dgc.gradient;
  dgcGradient(model, s, cost, cmtm, dgc);
  EXPECT_EQ(first, dgc.gradient);
}

TEST(CostParser, ErrorsNameTheTerm) {
  const Model model = loadModel("serial:4");
  const auto message = [&](const std::string& text) {
    try {
      parseCost(model, text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("torque,jerk").find("unknown cost term 'jerk'"), std::string::npos);
  EXPECT_NE(message("position:link4:1,2").find("expected 3 numbers"), std::string::npos);
  EXPECT_NE(message("position:nowhere:1,2,3").find("no link or frame named 'nowhere'"), std::string::npos);
  EXPECT_NE(message("torque*x").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(message("torque:elbow").find("no joint named 'elbow'"), std::string::npos);
  const Cost c = parseCost(model, "zmp:0.1,0.2,torque*3");
  ASSERT_EQ(c.terms.size(), 2u);
  EXPECT_EQ(c.terms[0].zmp_target, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(c.terms[1].weight, 3.0);
}

// Acceleration costs: weights per velocity coordinate, adding up across terms (a spherical joint's three together);
// never mixed with the state's terms; unknown or fixed joints and bad weights name the term.
TEST(CostParser, AccelerationCostWeights) {
  const Model model = loadModel("humanoid:tangent");  // r_upper_arm_joint: spherical, v_index 28, 3 coordinates
  EXPECT_FALSE(parseAccelerationCost(model, "torque,zmp:0.1,0.2").has_value());
  const std::optional<VectorXd> all = parseAccelerationCost(model, "acceleration-fd");
  ASSERT_TRUE(all.has_value());
  EXPECT_EQ(*all, VectorXd::Ones(model.nv()));
  const std::optional<VectorXd> mix =
      parseAccelerationCost(model, "acceleration-fd*0.5,acceleration-fd:r_upper_arm_joint*3,acceleration-fd:chest_joint");
  ASSERT_TRUE(mix.has_value());
  VectorXd expected = VectorXd::Constant(model.nv(), 0.5);
  expected.segment(28, 3).array() += 3.0;
  expected[18] += 1.0;  // chest_joint's coordinate
  EXPECT_EQ(*mix, expected);
  const auto message = [&](const std::string& text) {
    try {
      parseAccelerationCost(model, text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("acceleration-fd,torque").find("cannot be mixed"), std::string::npos);
  EXPECT_NE(message("torque,acceleration-fd:chest_joint").find("cannot be mixed"), std::string::npos);
  EXPECT_NE(message("acceleration-fd:elbow").find("no joint named 'elbow'"), std::string::npos);
  EXPECT_NE(message("acceleration-fd:camera_joint").find("joint is fixed"), std::string::npos);
  EXPECT_NE(message("acceleration-fd*-2").find("weight must be"), std::string::npos);
  EXPECT_NE(message("acceleration-fd,,acceleration-fd").find("empty term"), std::string::npos);
  // The state's parser points to the family instead of calling it unknown without a hint.
  try {
    parseCost(model, "acceleration-fd");
    ADD_FAILURE() << "parseCost accepted an acceleration-fd term";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("acceleration-fd[:JOINT]"), std::string::npos) << e.what();
  }
}

class SuleimanAgainstCmtm : public ::testing::TestWithParam<std::string> {};

TEST_P(SuleimanAgainstCmtm, FullJacobianAndRows) {
  const Model model = loadModel(GetParam());
  const State s = randomState(model, 403);
  CmtmData ws(model);
  computeCmtmDerivatives(model, s, ws);
  const int nv = model.nv();
  Eigen::MatrixXd cm(nv, 3 * nv), su(nv, 3 * nv), row(1, 3 * nv);
  torqueJacobian(model, ws, cm);
  SuleimanData sw(model);
  suleimanTorqueJacobian(model, s, sw, su);
  EXPECT_LT(relativeError(su, cm), 1e-12);
  for (int j = 0; j < model.numLinks(); ++j) {
    if (model.link(j).nv == 0) continue;
    suleimanTorqueRow(model, s, j, sw, row);
    EXPECT_LT(relativeError(row, cm.row(model.link(j).v_index)), 1e-12) << model.link(j).joint_name;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, SuleimanAgainstCmtm,
                         ::testing::Values("serial:7", "serial:20", fixture("serial_arm.urdf"),
                                           fixture("branching_tree.urdf"), fixture("branching_tree.json")),
                         [](const auto& info) { return test::paramName(info.param); });

TEST(Suleiman, RefusesSphericalAndFreeJoints) {
  for (const char* spec : {"spherical:3", "humanoid"}) {
    const Model model = loadModel(spec);
    try {
      SuleimanData ws(model);
      ADD_FAILURE() << spec << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("supports revolute, prismatic and fixed joints only"), std::string::npos);
    }
  }
}

// The reverse-mode torque row (DGC with the seed e_r) against the composite-based row of paper §4 and against
// autodiff, for every moving joint of models with every joint type and parameterization: 1-DOF joints, spherical
// joints in both forms (3 rows, near zero angle too) and free bases in both forms.
class TorqueRowAdjoint : public ::testing::TestWithParam<std::string> {};

TEST_P(TorqueRowAdjoint, EqualsTheCompositeRowAndAutodiff) {
  const Model model = loadModel(GetParam());
  for (std::uint64_t seed : {501u, 502u}) {
    State s = randomState(model, seed);
    if (seed == 502u)  // rotation vectors near zero, where the right Jacobian switches to its series
      for (const Link& L : model.links())
        if (L.type == JointType::Spherical && L.param == Parameterization::Coordinates)
          s.q.segment(L.q_index, 3) *= 1e-4;
    CmtmData composite(model), adjoint(model);
    DgcData dgc(model);
    computeCmtmDerivatives(model, s, composite);
    int rows_checked = 0;
    for (int j = 0; j < model.numLinks(); ++j) {
      const Link& L = model.link(j);
      if (L.nv == 0) continue;
      Eigen::MatrixXd a(L.nv, 3 * model.nv()), b(L.nv, 3 * model.nv());
      torqueRowJacobian(model, composite, j, a);
      torqueRowAdjoint(model, s, j, adjoint, dgc, b);
      EXPECT_LT(relativeError(b, a), 1e-12) << GetParam() << " joint " << L.joint_name;
      if (j % 3 == 0) {  // autodiff on a subset: it is the slow reference
        const Quantity q = parseQuantity(model, "torque-row:" + L.joint_name);
        EXPECT_LT(relativeError(b, autodiffJacobian(model, s, q).jacobian), 1e-9) << GetParam() << " " << L.joint_name;
      }
      rows_checked += L.nv;
    }
    EXPECT_EQ(rows_checked, model.nv());
  }
}

INSTANTIATE_TEST_SUITE_P(Models, TorqueRowAdjoint,
                         ::testing::Values("serial:9", "tree:14", "spherical:4", "spherical:4:tangent", "humanoid",
                                           "humanoid:tangent", fixture("branching_tree.urdf")),
                         [](const auto& info) { return test::paramName(info.param); });

TEST(TorqueRowAdjoint, ChecksTheOutputSize) {
  const Model model = loadModel("serial:4");
  CmtmData data(model);
  DgcData dgc(model);
  Eigen::MatrixXd wrong(2, 3 * model.nv());
  EXPECT_THROW(torqueRowAdjoint(model, randomState(model, 1), 1, data, dgc, wrong), Error);
}

// A cost holds its model's link indices: used on a model of another structure it is refused by every route (it read
// out of bounds before), and accepted on another build of the same model.
TEST(Cost, IsBoundToTheModelItWasParsedOn) {
  const Model small = loadModel("serial:2"), large = loadModel("serial:40");
  const Cost cost = parseCost(large, "torque:" + large.link(large.numLinks() - 1).joint_name + ",position:" +
                                         large.link(large.numLinks() - 1).name + ":0,0,1");
  const State s = randomState(small, 1);
  CmtmData data(small);
  DgcData dgc(small);
  JacobianRouteData route(small);
  VectorXd g;
  EXPECT_THROW(dgcGradient(small, s, cost, data, dgc), Error);
  EXPECT_THROW(jacobianRouteGradient(small, s, cost, data, route), Error);
  EXPECT_THROW(finiteDifferenceGradient(small, s, cost, g), Error);
  EXPECT_THROW(autodiffGradient(small, s, cost, g), Error);
  // The same model built again (another object, same structure) takes it.
  const Model again = loadModel("serial:40");
  CmtmData data40(again);
  DgcData dgc40(again);
  EXPECT_NO_THROW(dgcGradient(again, randomState(again, 1), cost, data40, dgc40));
  EXPECT_NE(small.structureFingerprint(), large.structureFingerprint());
  EXPECT_EQ(large.structureFingerprint(), again.structureFingerprint());
}

// Names holding the spec separators (a link "x*2", a joint "a,b:c", a quote) reach a cost only in quotes, and the
// specs the tool builds itself (validationCosts) quote them: each term then addresses the link it names. Before,
// validate's own spec "position:x*2:..." split at the '*' and failed on every such model.
TEST(CostParser, QuotedNamesHoldSeparators) {
  const std::vector<std::string> names = {"x*2", "a,b:c", "say \"hi\"", " pad ", "plain"};
  ModelBuilder b("separators");
  LinkSpec root;
  root.name = "base", root.type = JointType::Fixed, root.inertia.mass = 1, root.inertia.inertia_com = Matrix3d::Identity() * 0.1;
  b.addLink(root);
  std::string parent = "base";
  for (const std::string& n : names) {
    LinkSpec l = root;
    l.name = n, l.parent = parent, l.joint_name = "j " + n, l.type = JointType::Revolute, l.axis = Vector3d::UnitY();
    l.offset.p = Vector3d(0, 0, 0.1);
    b.addLink(l);
    parent = n;
  }
  const Model model = std::move(b).build();
  for (const std::string& n : names) {
    EXPECT_EQ(unquoteName(quoteName(n)), n);
    const Cost c = parseCost(model, "position:" + quoteName(n) + ":0,0,1*2,torque:" + quoteName("j " + n) + ",zmp:0,0");
    ASSERT_EQ(c.terms.size(), 3u) << n;
    EXPECT_EQ(model.link(c.terms[0].link).name, n);
    EXPECT_EQ(c.terms[0].weight, 2.0);
    EXPECT_EQ(model.link(c.terms[1].link).joint_name, "j " + n);
  }
  EXPECT_EQ(quoteName("plain"), "plain");
  EXPECT_EQ(quoteName("x*2"), "\"x*2\"");
  EXPECT_EQ(quoteName("say \"hi\""), "\"say \"\"hi\"\"\"");
  for (const std::string& spec : validationCosts(model)) EXPECT_NO_THROW(parseCost(model, spec)) << spec;
  EXPECT_THROW(parseCost(model, "position:\"x*2:0,0,1"), Error);        // no closing quote
  EXPECT_THROW(parseCost(model, "position:\"x\"*2\":0,0,1"), Error);    // text after the closing quote
}
