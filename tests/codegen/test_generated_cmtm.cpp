// The CMTM code generator (lib/include/cmtm/codegen/cmtm_codegen.hpp) compiled and loaded (peer/generated_cmtm.hpp)
// against the generic library on every joint type the generator specializes (revolute, prismatic, fixed, spherical
// and free in the tangent parameterization), fixed and floating bases: torques, the figure joint's torque rows, the
// gradients of 1/2 |tau|^2 and 1/2 |tau_j|^2 (DGC), lambda^T dtau/dx for a random lambda and the full Jacobian, to
// 1e-13 relative. Negative control: code generated for a model whose one inertia differs must disagree. And the
// generator's contracts: rotation-vector joints refused with the joint's name, the same model gives the same bytes.
//
// The generated code is compiled at -O1 here (CMTM_CODEGEN_FLAGS): agreement does not depend on the optimization
// level (no -ffast-math), and gcc -O3 on 15k-line functions is what the benchmarks pay, not the tests.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "bench_case.hpp"
#include "cmtm/codegen/cmtm_codegen.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/multibody/generators.hpp"
#include "generated_cmtm.hpp"
#include "test_support.hpp"

using namespace cmtm;
using cmtm::test::relativeError;
using peer::GeneratedCmtm;
using F = CodegenFunction;

namespace {

constexpr double kTolerance = 1e-13;

peer::CompileSettings testSettings() {
  setenv("CMTM_CODEGEN_FLAGS", "-O1", 1);
  peer::CompileSettings s = peer::compileSettings();
  unsetenv("CMTM_CODEGEN_FLAGS");
  s.max_code_mb = 1;  // the humanoid's full Jacobian (35 adjoints, 1.3 MB) would double the suite's time
  return s;
}

struct Generic {
  VectorXd tau, grad_all, grad_one, vjp, lambda;
  Eigen::MatrixXd full, row;
};

Generic generic(const Model& m, const State& s, int row_link) {
  Generic g;
  CmtmData ws(m);
  DgcData dgc(m);
  computeCmtmDerivatives(m, s, ws);
  g.tau = ws.tau;
  g.full.resize(m.nv(), 3 * m.nv());
  torqueJacobian(m, ws, g.full);
  const Link& L = m.link(row_link);
  g.row = g.full.middleRows(L.v_index, L.nv);
  CmtmData ws2(m);
  dgcGradient(m, s, parseCost(m, "torque"), ws2, dgc);
  g.grad_all = dgc.gradient;
  dgcGradient(m, s, parseCost(m, "torque:" + L.joint_name), ws2, dgc);
  g.grad_one = dgc.gradient;
  Rng rng(11);
  g.lambda = VectorXd(m.nv());
  for (int k = 0; k < m.nv(); ++k) g.lambda[k] = rng.uniform(-1, 1);
  g.vjp = g.full.transpose() * g.lambda;
  return g;
}

class GeneratedAgreement : public ::testing::TestWithParam<const char*> {};

TEST_P(GeneratedAgreement, EveryFunctionEqualsTheGenericLibrary) {
  const Model m = loadModel(GetParam());
  const int row_link = methods::figureLink(m);
  GeneratedCmtm gen(m, row_link, testSettings());
  for (std::uint64_t seed : {3u, 8u}) {
    const State s = randomState(m, seed);
    const Generic g = generic(m, s, row_link);
    EXPECT_LE(relativeError(gen.value(F::Rnea, s), g.tau), kTolerance);
    EXPECT_LE(relativeError(gen.value(F::Row, s), g.row), kTolerance);
    EXPECT_LE(relativeError(gen.value(F::GradientAll, s), g.grad_all), kTolerance);
    EXPECT_LE(relativeError(gen.value(F::GradientOne, s), g.grad_one), kTolerance);
    gen.prepare(s);
    VectorXd vjp;
    gen.torqueVjp(g.lambda, vjp);
    EXPECT_LE(relativeError(vjp, g.vjp), kTolerance);
    if (gen.refusal(F::Full).empty())
      EXPECT_LE(relativeError(gen.value(F::Full, s), g.full), kTolerance);
    else
      EXPECT_GT(m.nv(), 20) << gen.refusal(F::Full);  // only large models may go without it
  }
}

// serial: random axes and offsets (nothing folds); tree: revolute, prismatic, spherical and fixed joints; the
// spherical arm and the humanoid in tangent coordinates (the humanoid floating, 35 DOF); a URDF with a fixed root.
INSTANTIATE_TEST_SUITE_P(Models, GeneratedAgreement,
                         ::testing::Values("serial:7", "tree:10:tangent", "spherical:3:tangent", "humanoid:tangent",
                                           CMTM_FIXTURES_DIR "/branching_tree.urdf"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string n = std::filesystem::path(info.param).filename().string();
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(GeneratedCmtm, NegativeControlAChangedInertiaDisagrees) {
  const Model m = loadModel("serial:5");
  ModelBuilder b;
  for (int j = 0; j < m.numLinks(); ++j) {
    LinkSpec spec = linkSpec(m, j);
    if (j == 2) spec.inertia.mass *= 1.01;
    b.addLink(spec);
  }
  const Model changed = std::move(b).build();
  GeneratedCmtm gen(changed, methods::figureLink(changed), testSettings());
  const State s = randomState(m, 3);
  const Generic g = generic(m, s, methods::figureLink(m));
  EXPECT_GT(relativeError(gen.value(F::Rnea, s), g.tau), 1e-6);
  EXPECT_GT(relativeError(gen.value(F::GradientAll, s), g.grad_all), 1e-6);
}

TEST(GeneratedCmtm, RotationVectorJointsAreRefusedWithTheirName) {
  const Model m = loadModel("humanoid");  // free and spherical joints in rotation-vector coordinates
  const std::string why = cmtmCodegenRefusal(m);
  EXPECT_NE(why.find("rotation-vector"), std::string::npos) << why;
  EXPECT_NE(why.find(m.link(0).joint_name), std::string::npos) << why;
  EXPECT_THROW(GeneratedCmtm(m, methods::figureLink(m), testSettings()), Error);
  EXPECT_TRUE(cmtmCodegenRefusal(loadModel("humanoid:tangent")).empty());
}

TEST(GeneratedCmtm, TheSameModelGivesTheSameBytes) {
  const Model m = loadModel("tree:9:tangent");
  const int row = methods::figureLink(m);
  for (int k = 0; k < kCodegenFunctions; ++k) {
    const F f = static_cast<F>(k);
    EXPECT_EQ(generateCmtmFunction(m, f, row).source, generateCmtmFunction(loadModel("tree:9:tangent"), f, row).source)
        << toString(f);
  }
  EXPECT_THROW(generateCmtmFunction(m, F::Rnea, -1), Error);
}

// Folding: an axis-aligned revolute chain's generated RNEA needs fewer operations than one with random axes.
TEST(GeneratedCmtm, AxisAlignedJointsFold) {
  ModelBuilder aligned, random;
  Rng rng(5);
  for (int j = 0; j < 6; ++j) {
    LinkSpec s;
    s.name = "l" + std::to_string(j);
    s.parent = j ? "l" + std::to_string(j - 1) : "";
    s.joint_name = "j" + std::to_string(j);
    s.type = JointType::Revolute;
    s.offset.p = Vector3d(0, 0, 0.3);
    s.inertia.mass = 1;
    s.inertia.com = Vector3d(0, 0, 0.15);
    s.inertia.inertia_com = Matrix3d::Identity() * 0.01;
    s.axis = j % 2 ? Vector3d::UnitY() : Vector3d::UnitZ();
    aligned.addLink(s);
    s.axis = Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    random.addLink(s);
  }
  const Model a = std::move(aligned).build(), r = std::move(random).build();
  const int ops_a = generateCmtmFunction(a, F::GradientAll, 0).operations;
  const int ops_r = generateCmtmFunction(r, F::GradientAll, 0).operations;
  EXPECT_LT(ops_a, 0.8 * ops_r) << ops_a << " vs " << ops_r;
}

}  // namespace

namespace {

// The cache: a second session on the same model compiles nothing; a changed model compiles anew (the key is the
// generated source, so neither a changed model nor a changed generator can meet a stale library).
TEST(GeneratedCmtm, TheCacheServesTheSameModelOnlyAndSessionsReportTheirCost) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cmtm-gen-test-cache-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  peer::CompileSettings settings = testSettings();
  settings.cache_dir = dir.string();
  const Model m = loadModel("serial:4");
  const auto all = [](const std::vector<peer::PeerSetupCost>& costs, bool cached) {
    for (const peer::PeerSetupCost& c : costs)
      if (c.cached != cached || !c.refusal.empty() || c.code_bytes <= 0) return false;
    return costs.size() == static_cast<size_t>(kCodegenFunctions);
  };
  EXPECT_TRUE(all(GeneratedCmtm(m, 0, settings).setupCosts(), false));
  EXPECT_TRUE(all(GeneratedCmtm(m, 0, settings).setupCosts(), true));
  ModelBuilder b;
  for (int j = 0; j < m.numLinks(); ++j) {
    LinkSpec spec = linkSpec(m, j);
    if (j == 3) spec.inertia.com.x() += 1e-3;
    b.addLink(spec);
  }
  EXPECT_TRUE(all(GeneratedCmtm(std::move(b).build(), 0, settings).setupCosts(), false));
  std::filesystem::remove_all(dir);
}

}  // namespace
