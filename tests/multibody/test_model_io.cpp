// Model construction, generators, URDF and JSON loading: sizes, validation errors that name the problem, the
// JSON round trip, and determinism of seeded generators and states.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/io/json_model.hpp"
#include "cmtm/io/urdf_loader.hpp"
#include "test_support.hpp"
#include "cmtm/io/state_json.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"

using namespace cmtm;
using cmtm::test::fixture;

namespace {

// Runs `load` and returns the error message it throws (fails the test if it does not throw).
template <class F>
std::string errorOf(F&& load) {
  try {
    load();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected cmtm::Error";
  return "";
}

}  // namespace

TEST(Generators, SizesMatchTheirDescription) {
  EXPECT_EQ(loadModel("serial:80").nv(), 80);
  const Model sph = loadModel("spherical:5");
  EXPECT_EQ(sph.nv(), 15);
  EXPECT_EQ(sph.nq(), 15);
  const Model sph_tan = loadModel("spherical:5:tangent");
  EXPECT_EQ(sph_tan.nv(), 15);
  EXPECT_EQ(sph_tan.nq(), 20);
  const Model h = loadModel("humanoid:tangent");
  EXPECT_GE(h.nv(), 30);
  EXPECT_LE(h.nv(), 40);
  EXPECT_EQ(h.link(0).type, JointType::Free);
  EXPECT_EQ(h.nq(), h.nv() + 1 + 2);  // free quaternion adds 1, two spherical shoulders add 1 each
  EXPECT_NEAR(h.totalMass(), 39.6, 0.1 * 39.6);
  EXPECT_EQ(loadModel("tree:20").numLinks(), 20);
}

TEST(Generators, SameSeedSameModelOtherSeedOtherModel) {
  const auto dump = [](const std::string& spec, std::uint64_t seed) {
    ModelOptions o;
    o.seed = seed;
    return modelToJson(loadModel(spec, o)).dump();
  };
  for (const char* spec : {"serial:6", "tree:9", "humanoid", "spherical:3"}) {
    EXPECT_EQ(dump(spec, 5), dump(spec, 5)) << spec;
    EXPECT_NE(dump(spec, 5), dump(spec, 6)) << spec;
  }
}

TEST(Generators, RandomTreeHasEveryJointKindAndBranches) {
  const Model m = loadModel("tree:40");
  int count[5] = {0, 0, 0, 0, 0};
  int branching = 0;
  for (const Link& L : m.links()) {
    ++count[static_cast<int>(L.type)];
    if (L.children.size() > 1) ++branching;
  }
  EXPECT_GT(count[static_cast<int>(JointType::Revolute)], 0);
  EXPECT_GT(count[static_cast<int>(JointType::Prismatic)], 0);
  EXPECT_GT(count[static_cast<int>(JointType::Spherical)], 0);
  EXPECT_GT(count[static_cast<int>(JointType::Fixed)], 0);
  EXPECT_GT(branching, 0);
}

TEST(ModelSource, BadGeneratorNamesAreErrors) {
  EXPECT_NE(errorOf([] { loadModel("serial:0"); }).find("positive"), std::string::npos);
  EXPECT_NE(errorOf([] { loadModel("serial:abc"); }).find("'abc'"), std::string::npos);
  EXPECT_NE(errorOf([] { loadModel("robotarm"); }).find("unknown model"), std::string::npos);
  EXPECT_NE(errorOf([] { loadModel("missing.urdf"); }).find("missing.urdf: cannot open"), std::string::npos);
}

TEST(ModelBuilder, RejectsUnphysicalOrInconsistentLinks) {
  const auto single = [](LinkSpec s) {
    ModelBuilder b;
    b.addLink(s);
  };
  LinkSpec s;
  s.name = "arm";
  s.type = JointType::Revolute;
  s.inertia.mass = -1;
  EXPECT_NE(errorOf([&] { single(s); }).find("link 'arm': negative mass"), std::string::npos);
  s.inertia.mass = 1;
  s.inertia.inertia_com << 1, 0, 0, 0, 1, 0, 0, 0.5, 1;
  EXPECT_NE(errorOf([&] { single(s); }).find("not symmetric"), std::string::npos);
  s.inertia.inertia_com = Matrix3d::Identity();
  s.axis.setZero();
  EXPECT_NE(errorOf([&] { single(s); }).find("zero or non-finite axis"), std::string::npos);
  s.axis = Vector3d::UnitX();
  s.offset.p.x() = std::nan("");
  EXPECT_NE(errorOf([&] { single(s); }).find("finite"), std::string::npos);
  s.offset.p.setZero();
  s.offset.R(0, 0) = 2.0;
  EXPECT_NE(errorOf([&] { single(s); }).find("rotation"), std::string::npos);
  EXPECT_NE(errorOf([] {
              ModelBuilder b;
              LinkSpec a;
              a.name = "a";
              b.addLink(a).addLink(a);
            }).find("duplicate link name"),
            std::string::npos);
}

TEST(ModelBuilder, FloatingBaseOption) {
  ModelOptions o;
  o.floating_base = true;
  const Model serial = loadModel("serial:4", o);  // revolute root: a massless free link is inserted
  EXPECT_EQ(serial.nv(), 10);
  EXPECT_EQ(serial.link(0).type, JointType::Free);
  EXPECT_EQ(serial.link(0).param, Parameterization::Tangent);
  const Model arm = loadModel(fixture("serial_arm.urdf"), o);  // fixed root becomes free
  EXPECT_EQ(arm.nv(), 13);
  EXPECT_EQ(arm.numLinks(), loadModel(fixture("serial_arm.urdf")).numLinks());
  EXPECT_NE(errorOf([&] { loadModel("humanoid", o); }).find("already free-floating"), std::string::npos);
}

TEST(UrdfLoader, LoadsFixturesWithMergedFixedJointsAsFrames) {
  const Model arm = loadUrdf(fixture("serial_arm.urdf"));
  EXPECT_EQ(arm.nv(), 7);
  EXPECT_EQ(arm.numLinks(), 8);  // base + 7 moving links; flange, tool, tcp merged
  EXPECT_EQ(arm.frame("tcp").link, arm.findLink("link7"));
  EXPECT_EQ(arm.frame("flange").link, arm.findLink("link7"));
  EXPECT_NEAR(arm.totalMass(), 4.0 + 3.2 + 2.9 + 2.1 + 1.8 + 1.2 + 0.9 + 0.45 + 0.2 + 0.6, 1e-12);
  EXPECT_THROW(arm.frame("no_such_frame"), Error);

  std::vector<std::string> warnings;
  const Model tree = loadUrdf(fixture("branching_tree.urdf"), {}, &warnings);
  EXPECT_EQ(tree.nv(), 9);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("r_finger_b"), std::string::npos);

  const Model quad = loadUrdf(fixture("floating_quadruped.urdf"));
  EXPECT_EQ(quad.nv(), 18);
  EXPECT_EQ(quad.nq(), 19);
  EXPECT_EQ(quad.link(quad.findLink("trunk")).type, JointType::Free);
}

TEST(UrdfLoader, MergedInertiaEqualsTheSumOfItsParts) {
  // link7 carries link7 + flange + tool: total mass and first moment must add up.
  const Model arm = loadUrdf(fixture("serial_arm.urdf"));
  const RigidInertia& in = arm.link(arm.findLink("link7")).inertia;
  EXPECT_NEAR(in.mass, 0.45 + 0.2 + 0.6, 1e-14);
  const Pose3d flange = arm.frame("flange").offset, tool = arm.frame("tool").offset;
  const Vector3d first_moment = 0.45 * Vector3d(0, 0, 0.03) + 0.2 * (flange.R * Vector3d(0, 0, 0.01) + flange.p) +
                                0.6 * (tool.R * Vector3d(0, 0.01, 0.02) + tool.p);
  EXPECT_LT((in.mass * in.com - first_moment).norm(), 1e-14);
}

struct BadInput {
  const char* file;
  const char* expected;  // a phrase the message must contain, besides the file name
};

class BadModelFile : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadModelFile, GivesAnErrorNamingFileAndProblem) {
  const std::string path = fixture(std::string("bad/") + GetParam().file);
  const std::string msg = errorOf([&] { loadModel(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find(GetParam().expected), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BadModelFile,
    ::testing::Values(BadInput{"malformed.urdf", "invalid URDF"}, BadInput{"planar_joint.urdf", "planar"},
                      BadInput{"missing_limit.urdf", "does not specify limits"},
                      BadInput{"negative_mass.urdf", "link 'arm': negative mass"},
                      BadInput{"non_psd_inertia.urdf", "link 'arm': inertia matrix is not positive"},
                      BadInput{"nan_value.urdf", "[nan]"}, BadInput{"inf_mass.urdf", "mass [inf]"},
                      BadInput{"zero_axis.urdf", "joint 'j1': axis"}, BadInput{"malformed.json", "malformed JSON"},
                      BadInput{"unknown_joint_type.json", "links[1].joint.type: unknown joint type 'helical'"},
                      BadInput{"missing_inertia.json", "links[0].inertial: missing field 'inertia'"},
                      BadInput{"non_psd_inertia.json", "links[0].inertial.inertia"},
                      BadInput{"unknown_parent.json", "parent 'torso'"},
                      BadInput{"bad_parameterization.json", "parameterization: unknown value 'euler'"}));

class JsonRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(JsonRoundTrip, SummaryJsonLoadsBackToTheSameModel) {
  const Model a = loadModel(GetParam());
  const nlohmann::json j = modelSummaryJson(a);
  EXPECT_EQ(j.at("nq"), a.nq());
  EXPECT_EQ(j.at("nv"), a.nv());
  const Model b = modelFromJson(nlohmann::json::parse(j.dump()), "roundtrip");
  EXPECT_EQ(modelToJson(a).dump(), modelToJson(b).dump());
  const State s = randomState(a, 81);
  RneaData<double> da(a), db(b);
  EXPECT_EQ(inverseDynamics(a, s, da), inverseDynamics(b, s, db));  // bit-identical
}

INSTANTIATE_TEST_SUITE_P(Models, JsonRoundTrip, ::testing::ValuesIn(test::allModelSpecs()));

TEST(JsonModel, AcceptsRpyOriginsAndRejectsUnknownFields) {
  const nlohmann::json ok = nlohmann::json::parse(R"({"links": [{"name": "a", "joint": {"type": "revolute",
      "axis": [0, 0, 2], "origin": {"xyz": [0, 0, 1], "rpy": [0, 0, 1.5707963267948966]}}}]})");
  const Model m = modelFromJson(ok, "inline");
  EXPECT_NEAR(m.link(0).offset.R(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(m.link(0).axis.z(), 1.0, 1e-15);  // normalized
  nlohmann::json typo = ok;
  typo["links"][0]["joint"]["axsi"] = {1, 0, 0};
  EXPECT_NE(errorOf([&] { modelFromJson(typo, "inline"); }).find("links[0].joint.axsi: unknown field"),
            std::string::npos);
}

TEST(State, RandomStatesAreValidAndDeterministic) {
  for (const std::string& spec : test::allModelSpecs()) {
    const Model m = loadModel(spec);
    const State a = randomState(m, 3), b = randomState(m, 3);
    EXPECT_NO_THROW(validateState(m, a)) << spec;
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.ddq, b.ddq);
    for (const Link& L : m.links()) {
      if (L.type == JointType::Spherical && L.param == Parameterization::Coordinates) {
        EXPECT_LT(a.q.segment<3>(L.q_index).norm(), M_PI);
      }
    }
  }
}

TEST(State, JsonRoundTripAndErrors) {
  const Model m = loadModel("spherical:2:tangent");
  const State s = randomState(m, 4);
  const State r = stateFromJson(m, nlohmann::json::parse(stateToJson(s).dump()), "inline");
  EXPECT_EQ(s.q, r.q);
  EXPECT_EQ(s.dq, r.dq);
  nlohmann::json bad = stateToJson(s);
  bad["q"][0] = 2.0;  // breaks the unit norm of the first quaternion
  EXPECT_NE(errorOf([&] { stateFromJson(m, bad, "x.json"); }).find("x.json: field 'q[0..3]'"), std::string::npos);
  bad = stateToJson(s);
  bad["dq"].erase(0);
  EXPECT_NE(errorOf([&] { stateFromJson(m, bad, "x.json"); }).find("field 'dq': expected 6 values, got 5"),
            std::string::npos);
  bad = stateToJson(s);
  bad["ddq"][2] = "fast";
  EXPECT_NE(errorOf([&] { stateFromJson(m, bad, "x.json"); }).find("'ddq[2]' is not a number"), std::string::npos);
  const Model arm = loadModel("serial:7");
  EXPECT_NE(errorOf([&] { loadState(arm, fixture("bad/state_wrong_length.json")); }).find("field 'q': expected 7"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { loadState(arm, fixture("bad/state_nan.json")); }).find("malformed JSON"), std::string::npos);
  State inf = randomState(arm, 1);
  inf.dq[3] = INFINITY;
  EXPECT_NE(errorOf([&] { validateState(arm, inf); }).find("'dq[3]' is not finite"), std::string::npos);
}

// Model::inSubtree (depth-first tour times) against walking up the parents, on chains and trees (a
// depth-first order is not assumed by either).
TEST(Model, InSubtreeMatchesParentWalk) {
  for (const char* spec : {"tree:25", "humanoid", "serial:9", "fixtures/branching_tree.json"}) {
    const std::string s = spec, prefix = "fixtures/";
    const std::string name = s.rfind(prefix, 0) == 0 ? test::fixture(s.substr(prefix.size())) : s;
    const Model model = loadModel(name);
    int in = 0;
    for (int j = 0; j < model.numLinks(); ++j)
      for (int i = 0; i < model.numLinks(); ++i) {
        bool expected = false;
        for (int k = i; k >= 0; k = model.link(k).parent) expected = expected || k == j;
        EXPECT_EQ(model.inSubtree(i, j), expected) << spec << ": link " << i << " in sub(" << j << ")";
        in += expected;
      }
    EXPECT_GT(in, model.numLinks()) << spec;  // some proper descendants exist
  }
}

// Model::subtreeVelocityRuns against the velocity indices of the links inSubtree finds: the runs cover exactly
// them, in increasing order, maximal (two runs never touch), and the first starts at the link's own index. tree:25
// is not in depth-first order, so some subtree there has more than one run (the torque Jacobian's run-by-run path).
TEST(Model, SubtreeVelocityRunsCoverTheSubtreeInMaximalRuns) {
  int split = 0;
  for (const char* spec : {"tree:25", "humanoid", "serial:9", "tree:14:tangent"}) {
    const Model model = loadModel(spec);
    for (int j = 0; j < model.numLinks(); ++j) {
      std::vector<int> expected, got;
      for (int i = 0; i < model.numLinks(); ++i)
        if (model.inSubtree(i, j))
          for (int c = 0; c < model.link(i).nv; ++c) expected.push_back(model.link(i).v_index + c);
      std::sort(expected.begin(), expected.end());
      const std::vector<Model::VelocityRun>& runs = model.subtreeVelocityRuns(j);
      for (size_t r = 0; r < runs.size(); ++r) {
        EXPECT_LT(runs[r].begin, runs[r].end) << spec << " link " << j;
        if (r > 0) {
          EXPECT_LT(runs[r - 1].end, runs[r].begin) << spec << " link " << j << ": runs touch or overlap";
        }
        for (int v = runs[r].begin; v < runs[r].end; ++v) got.push_back(v);
      }
      EXPECT_EQ(got, expected) << spec << " link " << j;
      if (model.link(j).nv > 0) {
        ASSERT_FALSE(runs.empty());
        EXPECT_EQ(runs.front().begin, model.link(j).v_index) << spec << " link " << j;
      }
      split += runs.size() > 1;
    }
  }
  EXPECT_GT(split, 0) << "no subtree with several runs: the run-by-run path is not exercised";
}

namespace {
// A URDF of `links` links: "l0" the root, then a chain (or, with `cycle`, joint "back" from the last link to l1).
std::string chainUrdf(int links, bool cycle = false) {
  const std::string inertial =
      "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>";
  std::string x = "<robot name=\"chain\">\n";
  for (int i = 0; i < links; ++i) x += "<link name=\"l" + std::to_string(i) + "\">" + inertial + "</link>\n";
  const auto joint = [](const std::string& name, int parent, int child) {
    return "<joint name=\"" + name + "\" type=\"continuous\"><parent link=\"l" + std::to_string(parent) +
           "\"/><child link=\"l" + std::to_string(child) + "\"/><axis xyz=\"0 0 1\"/></joint>\n";
  };
  for (int i = 1; i < links; ++i) x += joint("j" + std::to_string(i), i - 1, i);
  if (cycle) x += joint("back", links - 1, 1);
  return x + "</robot>\n";
}
}  // namespace

// A cycle below a valid root crashed the loader by endless recursion (the first hostile-input round); now it is an error naming the
// joint and the link.
TEST(UrdfLoader, RejectsALinkReachedTwice) {
  try {
    parseUrdf(chainUrdf(4, true), "cycle.urdf");
    FAIL() << "a cycle was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cycle.urdf"), std::string::npos) << m;
    EXPECT_NE(m.find("reached a second time"), std::string::npos) << m;
  }
}

// A long chain overflowed the call stack of the recursive loader; the iterative one keeps the order.
TEST(UrdfLoader, LoadsALongChainWithoutRecursion) {
  const Model model = parseUrdf(chainUrdf(20000), "chain.urdf");
  ASSERT_EQ(model.numLinks(), 20000);
  EXPECT_EQ(model.nv(), 19999);
  for (int i = 1; i < model.numLinks(); i += 4999) {
    EXPECT_EQ(model.link(i).name, "l" + std::to_string(i));
    EXPECT_EQ(model.link(i).parent, i - 1);
  }
}

// A huge but finite axis overflowed its norm and was stored as zero (the joint then had no torque);
// it is normalized through its largest component now. A non-finite axis is still an error.
TEST(ModelBuilder, NormalizesAHugeAxisWithoutOverflow) {
  LinkSpec base;
  base.name = "base";
  LinkSpec arm;
  arm.name = "arm";
  arm.parent = "base";
  arm.type = JointType::Revolute;
  arm.axis = Vector3d(1e200, 1e200, 0.0);
  arm.inertia.mass = 1.0;
  arm.inertia.inertia_com = Matrix3d::Identity();
  ModelBuilder b("huge-axis");
  b.addLink(base).addLink(arm);
  const Model model = std::move(b).build();
  EXPECT_NEAR(model.link(1).axis.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(model.link(1).axis.y(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(model.link(1).axis.z(), 0.0);
  arm.axis = Vector3d(std::numeric_limits<double>::infinity(), 0.0, 0.0);
  ModelBuilder c("inf-axis");
  c.addLink(base);
  EXPECT_THROW(c.addLink(arm), Error);
}

// <limit> of the URDF reaches the model (position range, velocity, effort; none for a continuous joint), survives
// the JSON round trip and withFloatingBase, and the builder rejects limits that make no sense.
TEST(UrdfLoader, JointLimitsReachTheModelAndTheJson) {
  const Model arm = loadUrdf(fixture("serial_arm.urdf"));
  const Link& j4 = arm.link(arm.findJoint("j4"));
  EXPECT_EQ(j4.limits.lower, -3.0);
  EXPECT_EQ(j4.limits.upper, 0.1);
  EXPECT_EQ(j4.limits.velocity, 2.5);
  EXPECT_EQ(j4.limits.effort, 60.0);
  const Model back = modelFromJson(nlohmann::json::parse(modelToJson(arm).dump()), "roundtrip");
  const Link& b4 = back.link(back.findJoint("j4"));
  EXPECT_EQ(b4.limits.lower, -3.0);
  EXPECT_EQ(b4.limits.effort, 60.0);
  const Model floating = withFloatingBase(arm, Parameterization::Coordinates);
  EXPECT_EQ(floating.link(floating.findJoint("j4")).limits.upper, 0.1);
  EXPECT_FALSE(loadModel("serial:3").link(1).limits.any());  // generators give none
  LinkSpec spec;
  spec.name = "a";
  spec.type = JointType::Revolute;
  spec.limits.lower = 1.0, spec.limits.upper = -1.0;
  EXPECT_THROW(ModelBuilder().addLink(spec), Error);
  spec.limits.lower = -1.0, spec.limits.effort = 0.0;
  EXPECT_THROW(ModelBuilder().addLink(spec), Error);
  spec.type = JointType::Spherical, spec.limits.effort = 10.0;
  EXPECT_THROW(ModelBuilder().addLink(spec), Error);
}
