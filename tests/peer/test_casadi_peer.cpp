// Agreement with CasADi (peer library): Pinocchio's RNEA on casadi::SX differentiated by CasADi, on its virtual
// machine and as generated, compiled code, against CMTM (torques, full torque Jacobian, torque row, the gradients of
// 1/2 |tau|^2 and 1/2 tau_j^2 by DGC); and the code cache: content keys, the compile budget, a missing compiler.
// Runs under the ctest label `peer`. Each test uses its own cache directory (a fresh machine's first run).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "bench_case.hpp"
#include "casadi_peer.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;
using peer::CasadiPeer;
using Backend = CasadiPeer::Backend;
using Function = CasadiPeer::Function;

namespace {

// A private cache directory for one test, removed afterwards; the environment is restored.
class ScopedCache {
 public:
  explicit ScopedCache(const std::string& name)
      : dir_(std::filesystem::temp_directory_path() / ("cmtm-casadi-test-" + name + "-" + std::to_string(getpid()))) {
    std::filesystem::remove_all(dir_);
    setenv("CMTM_CODEGEN_CACHE", dir_.c_str(), 1);
  }
  ~ScopedCache() {
    unsetenv("CMTM_CODEGEN_CACHE");
    unsetenv("CMTM_CODEGEN_BUDGET");
    unsetenv("CMTM_CODEGEN_CC");
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

 private:
  std::filesystem::path dir_;
};

// Our references for one state: torques, the full Jacobian, the figure joint's row, the two DGC gradients.
struct Ours {
  VectorXd tau;
  Eigen::MatrixXd full, row;
  VectorXd grad_all, grad_one;
};

Ours ours(const Model& model, const State& s) {
  CmtmData ws(model);
  DgcData dgc(model);
  Ours o;
  computeCmtmDerivatives(model, s, ws);
  o.tau = ws.tau;
  o.full.resize(model.nv(), 3 * model.nv());
  torqueJacobian(model, ws, o.full);
  const Link& J = model.link(methods::figureLink(model));
  o.row = o.full.middleRows(J.v_index, J.nv);
  dgcGradient(model, s, parseCost(model, "torque"), ws, dgc);
  o.grad_all = dgc.gradient;
  dgcGradient(model, s, parseCost(model, "torque:" + quoteName(J.joint_name)), ws, dgc);
  o.grad_one = dgc.gradient;
  return o;
}

void expectAgreement(CasadiPeer& peer, Backend b, const Model& model, const State& s, double tol) {
  const Ours o = ours(model, s);
  EXPECT_LT(relativeError(peer.value(Function::Rnea, b, s), o.tau), tol);
  EXPECT_LT(relativeError(peer.value(Function::Full, b, s), o.full), tol);
  EXPECT_LT(relativeError(peer.value(Function::Row, b, s), o.row), tol);
  EXPECT_LT(relativeError(peer.value(Function::GradientAll, b, s), o.grad_all), tol);
  EXPECT_LT(relativeError(peer.value(Function::GradientOne, b, s), o.grad_one), tol);
}

struct Case {
  std::string spec;
  bool floating;
};

Model load(const Case& c) {
  ModelOptions o;
  o.floating_base = c.floating;
  return loadModel(c.spec, o);
}

}  // namespace

// The virtual machine on every joint type, fixed and floating bases, quaternion joints near the identity.
class CasadiVirtualMachine : public ::testing::TestWithParam<Case> {};

TEST_P(CasadiVirtualMachine, AgreesWithCmtmToRounding) {
  const Model model = load(GetParam());
  CasadiPeer peer(model, false);
  for (std::uint64_t seed : {1u, 2u}) expectAgreement(peer, Backend::VirtualMachine, model, randomState(model, seed), 1e-12);
  // Spherical and free joints at (almost) the identity rotation: the tangent convention's delicate point.
  State s = randomState(model, 3);
  for (const Link& L : model.links())
    if (L.type == JointType::Spherical || L.type == JointType::Free) {
      const int w = L.type == JointType::Free ? L.q_index + 3 : L.q_index;  // Pinocchio's quaternion order x, y, z, w
      s.q.segment(w, 4) << 1e-9, -2e-9, 3e-9, 1.0;
      s.q.segment(w, 4).normalize();
    }
  expectAgreement(peer, Backend::VirtualMachine, model, s, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Models, CasadiVirtualMachine,
                         ::testing::Values(Case{"serial:7", false}, Case{test::fixture("branching_tree.urdf"), false},
                                           Case{"spherical:4:tangent", false}, Case{"tree:9:tangent", true},
                                           Case{"humanoid:tangent", false},
                                           Case{test::fixture("floating_quadruped.urdf"), true}),
                         [](const auto& info) { return test::paramName(info.param.spec); });

// Generated code: equal to the virtual machine (the same expressions, compiled) and so to CMTM.
TEST(CasadiGeneratedCode, AgreesWithCmtmAndTheVirtualMachine) {
  ScopedCache cache("agree");
  for (const Case& c : {Case{test::fixture("branching_tree.urdf"), false}, Case{"spherical:3:tangent", true}}) {
    const Model model = load(c);
    CasadiPeer peer(model);
    for (int f = 0; f < CasadiPeer::kFunctions; ++f)
      ASSERT_EQ(peer.generatedCodeRefusal(static_cast<Function>(f)), "") << c.spec;
    const State s = randomState(model, 5);
    expectAgreement(peer, Backend::GeneratedCode, model, s, 1e-12);
    for (int f = 0; f < CasadiPeer::kFunctions; ++f) {
      const auto fn = static_cast<Function>(f);
      EXPECT_LT(relativeError(peer.value(fn, Backend::GeneratedCode, s), peer.value(fn, Backend::VirtualMachine, s)), 1e-14)
          << CasadiPeer::name(fn);
    }
  }
}

// The cache: a second session loads without compiling and gives the same bits; a changed inertia is another key.
TEST(CasadiGeneratedCode, CacheIsKeyedByModelContent) {
  ScopedCache cache("key");
  const Model model = loadModel("serial:3");
  const State s = randomState(model, 2);
  CasadiPeer first(model);
  for (const peer::PeerSetupCost& c : first.setupCosts()) EXPECT_FALSE(c.cached) << c.function;
  CasadiPeer second(model);
  for (const peer::PeerSetupCost& c : second.setupCosts()) EXPECT_TRUE(c.cached) << c.function;
  EXPECT_EQ(first.value(Function::Full, Backend::GeneratedCode, s), second.value(Function::Full, Backend::GeneratedCode, s));

  ModelBuilder builder(model.name());
  builder.setGravity(model.gravity());
  for (int i = 0; i < model.numLinks(); ++i) {
    LinkSpec spec = linkSpec(model, i);
    if (i + 1 == model.numLinks()) spec.inertia.mass *= 2;  // same structure, other dynamics: stale code would not see it
    builder.addLink(spec);
  }
  const Model heavier = std::move(builder).build();
  ASSERT_EQ(heavier.structureFingerprint(), model.structureFingerprint());
  CasadiPeer third(heavier);
  for (const peer::PeerSetupCost& c : third.setupCosts()) EXPECT_FALSE(c.cached) << c.function;
  const Ours o = ours(heavier, s);
  EXPECT_LT(relativeError(third.value(Function::Rnea, Backend::GeneratedCode, s), o.tau), 1e-12);
}

// Over the budget: no generated code, the refusal says why, the virtual machine still works, and the refusal is
// cached (the next session does not wait again).
TEST(CasadiGeneratedCode, CompileBudgetRefusesAndIsRemembered) {
  ScopedCache cache("budget");
  setenv("CMTM_CODEGEN_BUDGET", "0.001", 1);
  const Model model = loadModel("serial:4");
  CasadiPeer peer(model);
  EXPECT_NE(peer.generatedCodeRefusal(Function::Full).find("exceeded the 0.001 s budget"), std::string::npos)
      << peer.generatedCodeRefusal(Function::Full);
  EXPECT_THROW(peer.value(Function::Full, Backend::GeneratedCode, randomState(model, 1)), Error);
  expectAgreement(peer, Backend::VirtualMachine, model, randomState(model, 1), 1e-12);
  CasadiPeer again(model);
  for (const peer::PeerSetupCost& c : again.setupCosts()) {
    EXPECT_TRUE(c.cached) << c.function;
    EXPECT_FALSE(c.refusal.empty()) << c.function;
  }
}

TEST(CasadiGeneratedCode, MissingCompilerIsAnErrorNamingIt) {
  ScopedCache cache("cc");
  setenv("CMTM_CODEGEN_CC", "/nonexistent/cc", 1);
  try {
    CasadiPeer peer(loadModel("serial:2"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cc"), std::string::npos) << e.what();
  }
}

TEST(CasadiPeer, RefusesRotationVectorJoints) { EXPECT_THROW(CasadiPeer(loadModel("spherical:3"), false), Error); }
