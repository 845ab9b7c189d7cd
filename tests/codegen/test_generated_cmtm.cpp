// The CMTM code generator (lib/include/cmtm/codegen/cmtm_codegen.hpp) compiled and loaded (peer/generated_cmtm.hpp)
// against the generic library on every joint type (revolute, prismatic, fixed, spherical
// and free in both parameterizations), fixed and floating bases: torques, the figure joint's torque rows, the
// gradients of 1/2 |tau|^2 and 1/2 |tau_j|^2 (DGC), lambda^T dtau/dx for a random lambda and the full Jacobian, the
// poses-and-torques pass, the gradient of torque and link-pose seeds and that of link-jet and wrench seeds, to 1e-13
// relative; the motion and identification problems' generated routes against DGC. Negative controls: code
// generated for a model whose one inertia differs must disagree; zeroed pose seeds must change the gradient. And the
// generator's contracts: rotation-vector joints at and near zero angle, the same model gives the same bytes.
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
#include "cmtm/motion/identification_problem.hpp"
#include "cmtm/motion/motion_problem.hpp"
#include "cmtm/motion/scenario.hpp"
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

// Random seeds in [-1, 1]: into a CostSeeds member (a per-link one, or g_tau) and as the array the generated
// functions read (6 x links, or nv).
Eigen::MatrixXd randomSeeds(Rng& rng, std::vector<Vector6d>& seeds) {
  Eigen::MatrixXd out(6, static_cast<int>(seeds.size()));
  for (size_t j = 0; j < seeds.size(); ++j)
    for (int c = 0; c < 6; ++c) out(c, static_cast<int>(j)) = seeds[j][c] = rng.uniform(-1, 1);
  return out;
}
VectorXd randomSeeds(Rng& rng, VectorXd& seeds) {
  for (int k = 0; k < seeds.size(); ++k) seeds[k] = rng.uniform(-1, 1);
  return seeds;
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

// The §6.3 pair: tau and every link's world pose, then the gradient of torque and link-pose seeds, against
// computeCmtmDynamics and dgcGradientFromSeeds with the same random seeds (every link seeded, so that every pose
// co-vector travels up the tree).
TEST_P(GeneratedAgreement, PosesTorquesAndSeedVjpEqualTheLightPassAndDgc) {
  const Model m = loadModel(GetParam());
  const GeneratedCmtm gen(m, methods::figureLink(m), testSettings(), {F::PosesTorques, F::SeedVjp});
  const int N = m.numLinks(), nv = m.nv();
  Rng rng(21);
  for (std::uint64_t seed : {4u, 9u}) {
    const State s = randomState(m, seed);
    CmtmData data(m);
    DgcData dgc(m);
    computeCmtmDynamics(m, s, data);
    VectorXd tau(nv), grad(3 * nv);
    Eigen::MatrixXd poses(12, N), generic_poses(12, N);
    gen.posesTorques(s.q.data(), s.dq.data(), s.ddq.data(), tau.data(), poses.data());
    for (int j = 0; j < N; ++j) {
      const Pose3d& T = data.oXi[static_cast<size_t>(j)].T;
      generic_poses.col(j) << Eigen::Map<const Eigen::Matrix<double, 9, 1>>(T.R.data()), T.p;
    }
    EXPECT_LE(relativeError(tau, data.tau), kTolerance);
    EXPECT_LE(relativeError(poses, generic_poses), kTolerance);
    dgc.seeds.clear();
    const VectorXd lambda = randomSeeds(rng, dgc.seeds.g_tau);
    Eigen::MatrixXd gx = randomSeeds(rng, dgc.seeds.g_x);
    dgcGradientFromSeeds(m, s, data, dgc);
    gen.seedVjp(s.q.data(), s.dq.data(), s.ddq.data(), lambda.data(), gx.data(), grad.data());
    EXPECT_LE(relativeError(grad, dgc.gradient), kTolerance);
    // Negative control: the pose seeds are read (without them the gradient differs).
    gx.setZero();
    gen.seedVjp(s.q.data(), s.dq.data(), s.ddq.data(), lambda.data(), gx.data(), grad.data());
    EXPECT_GT(relativeError(grad, dgc.gradient), 1e-6);
  }
}

// The §6.4 function: the gradient of torque, link-pose, link-velocity, link-acceleration and world-wrench seeds
// against dgcGradientFromSeeds with the same random seeds on every link. Negative controls: without the velocity,
// the acceleration or the wrench seeds the gradient differs (each is read).
TEST_P(GeneratedAgreement, JetSeedVjpEqualsDgc) {
  const Model m = loadModel(GetParam());
  const GeneratedCmtm gen(m, methods::figureLink(m), testSettings(), {F::JetSeedVjp});
  const int nv = m.nv();
  Rng rng(31);
  for (std::uint64_t seed : {6u, 12u}) {
    const State s = randomState(m, seed);
    CmtmData data(m);
    DgcData dgc(m);
    computeCmtmDynamics(m, s, data);
    VectorXd grad(3 * nv);
    Vector6d gw;
    dgc.seeds.clear();
    const VectorXd lambda = randomSeeds(rng, dgc.seeds.g_tau);
    const Eigen::MatrixXd gx = randomSeeds(rng, dgc.seeds.g_x);
    Eigen::MatrixXd gv = randomSeeds(rng, dgc.seeds.g_v), ga = randomSeeds(rng, dgc.seeds.g_a);
    for (int c = 0; c < 6; ++c) gw[c] = dgc.seeds.g_w[c] = rng.uniform(-1, 1);
    dgc.seeds.any_wrench = true;
    dgcGradientFromSeeds(m, s, data, dgc);
    const auto call = [&] {
      gen.jetSeedVjp(s.q.data(), s.dq.data(), s.ddq.data(), lambda.data(), gx.data(), gv.data(), ga.data(), gw.data(),
                     grad.data());
      return relativeError(grad, dgc.gradient);
    };
    EXPECT_LE(call(), kTolerance);
    for (Eigen::MatrixXd* zeroed : {&gv, &ga}) {
      const Eigen::MatrixXd kept = *zeroed;
      zeroed->setZero();
      EXPECT_GT(call(), 1e-6);
      *zeroed = kept;
    }
    gw.setZero();
    EXPECT_GT(call(), 1e-6);
  }
}

// A trajectory problem's generated route against its DGC route at the initial guess: the cost to 1e-13 (equal for
// the identification problem, whose cost is the generic light pass's on both routes), the gradient to 1e-12, and
// bitwise the same with 1 and 3 threads.
template <class Problem, class ScenarioT>
void expectGeneratedRouteEqualsDgc(const ScenarioT& s, const std::shared_ptr<const SpecializedPass>& pass,
                                   const std::string& label) {
  Problem p(s, 1), p3(s, 3);
  p.useSpecializedPass(pass);
  p3.useSpecializedPass(pass);
  const VectorXd x = p.initialGuess();
  const int n = p.numParameters();
  VectorXd by_dgc(n), generated(n), generated3(n);
  const double h = p.evaluate(x.data(), by_dgc.data(), GradientRoute::Dgc);
  const double hg = p.evaluate(x.data(), generated.data(), GradientRoute::Generated);
  EXPECT_LE(std::abs(hg - h), 1e-13 * std::abs(h)) << label;
  EXPECT_LE(relativeError(generated, by_dgc), 1e-12) << label;
  EXPECT_EQ(hg, p3.evaluate(x.data(), generated3.data(), GradientRoute::Generated)) << label;
  EXPECT_TRUE(std::equal(generated.data(), generated.data() + n, generated3.data())) << label;
  EXPECT_EQ(hg, p.evaluate(x.data(), nullptr, GradientRoute::Generated)) << label;
}

// The generated route of a motion problem (optimize --codegen): the same cost and gradient as DGC on the §6.3
// spherical arm (five spherical joints in rotation-vector coordinates, via points, obstacles, torque limits) and the
// small arm, bitwise the same with 1 and 3 threads; a cost that reads more than torques and poses is refused.
TEST(GeneratedSamplePass, MotionProblemsGiveTheGradientOfDgc) {
  for (const char* file : {"scenarios/spherical-arm.json", "scenarios/small-arm.json"}) {
    const Scenario s = loadScenario(std::string(CMTM_FIXTURES_DIR) + "/" + file);
    const auto pass = std::make_shared<peer::GeneratedSamplePass>(s.model, SpecializedPass::Scope::PosesTorques, testSettings());
    ASSERT_TRUE(pass->refusal().empty()) << pass->refusal();
    expectGeneratedRouteEqualsDgc<MotionProblem>(s, pass, file);
  }
  const Model m = loadModel("serial:4");
  const SplineTrajectory spline(m.nv(), 6, 0.2);
  TrajectoryData ws(m);
  const peer::GeneratedSamplePass pass(m, SpecializedPass::Scope::PosesTorques, testSettings());
  ws.specialized = &pass;
  Eigen::MatrixXd control = Eigen::MatrixXd::Zero(6, m.nv()), gradient;
  EXPECT_THROW(trajectoryCost(m, spline, control, {0.0, 0.1}, parseCost(m, "torque"), GradientRoute::Generated, ws,
                              &gradient),
               Error);
}

// The generated route of the identification problem (identify --codegen): the same cost and gradient as DGC on the
// §6.4 humanoid with the base-link and the whole-body regressor (regressor, wrench, ZMP, torque-limit, collision and
// sole seeds), bitwise the same with 1 and 3 threads. A torques-and-poses pass is refused by the problem, and that
// pass refuses a velocity seed rather than ignoring it.
TEST(GeneratedSamplePass, IdentificationGivesTheGradientOfDgc) {
  IdentificationScenario s = loadIdentificationScenario(std::string(CMTM_FIXTURES_DIR) + "/scenarios/humanoid-pe.json");
  const auto pass = std::make_shared<peer::GeneratedSamplePass>(s.model, SpecializedPass::Scope::JetsAndWrench, testSettings());
  ASSERT_TRUE(pass->refusal().empty()) << pass->refusal();
  for (bool whole_body : {false, true}) {
    s.whole_body = whole_body;
    expectGeneratedRouteEqualsDgc<IdentificationProblem>(s, pass, whole_body ? "whole body" : "base link");
  }
  IdentificationProblem p(s, 1);
  const auto poses = std::make_shared<peer::GeneratedSamplePass>(s.model, SpecializedPass::Scope::PosesTorques, testSettings());
  EXPECT_THROW(p.useSpecializedPass(poses), Error);
  CostSeeds seeds(s.model);
  seeds.g_v[3][1] = 1.0;
  VectorXd grad(3 * s.model.nv());
  EXPECT_THROW(poses->gradient(randomState(s.model, 2), seeds, grad), Error);
}

// serial: random axes and offsets (nothing folds); tree: revolute, prismatic, spherical and fixed joints; the
// spherical arm and the humanoid (floating, 35 DOF) in both parameterizations; a URDF with a fixed root.
INSTANTIATE_TEST_SUITE_P(Models, GeneratedAgreement,
                         ::testing::Values("serial:7", "tree:10:tangent", "spherical:3:tangent", "spherical:3",
                                           "humanoid:tangent", "humanoid", CMTM_FIXTURES_DIR "/branching_tree.urdf"),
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

// Rotation-vector joints near and at zero angle, where the generated code must take the series of J_r (the closed
// forms are 0/0 there) exactly where the generic code does, and just past the threshold, where it takes the closed
// forms: the spherical arm's three joints at |phi| = 0, 1e-7, 0.4999999 and 0.5000001.
TEST(GeneratedCmtm, RotationVectorJointsAtAndNearZeroAngle) {
  const Model m = loadModel("spherical:3");
  const int row_link = methods::figureLink(m);
  GeneratedCmtm gen(m, row_link, testSettings());
  for (double angle : {0.0, 1e-7, 0.4999999, 0.5000001}) {
    State s = randomState(m, 5);
    for (int j = 0; j < 3; ++j) {
      const Vector3d axis = Vector3d(1.0 + j, -0.5, 0.25 * j).normalized();
      s.q.segment<3>(3 * j) = angle * axis;
    }
    const Generic g = generic(m, s, row_link);
    EXPECT_LE(relativeError(gen.value(F::Rnea, s), g.tau), kTolerance) << angle;
    EXPECT_LE(relativeError(gen.value(F::GradientAll, s), g.grad_all), kTolerance) << angle;
    EXPECT_LE(relativeError(gen.value(F::Full, s), g.full), kTolerance) << angle;
  }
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

// Long functions are written in parts (expression_graph.hpp's kPartOperations), short ones as one function: the
// agreement tests above cover both (the humanoid's functions have several parts, spherical:3:tangent's RNEA one).
TEST(GeneratedCmtm, LongFunctionsAreWrittenInParts) {
  const Model humanoid = loadModel("humanoid");
  const GeneratedFunction g = generateCmtmFunction(humanoid, F::GradientAll, methods::figureLink(humanoid));
  ASSERT_GT(g.operations, 2000);
  EXPECT_NE(g.source.find("cmtm_gen_gradient_all_part1("), std::string::npos);
  const Model serial = loadModel("spherical:3:tangent");
  const GeneratedFunction r = generateCmtmFunction(serial, F::Rnea, methods::figureLink(serial));
  ASSERT_LT(r.operations, 1000);
  EXPECT_EQ(r.source.find("_part"), std::string::npos);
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
    return costs.size() == GeneratedCmtm::benchFunctions().size();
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
