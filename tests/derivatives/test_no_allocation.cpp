// The hot paths allocate nothing once their workspace exists: counted by interposing malloc (see below).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/motion/motion_problem.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "test_support.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

// Count at the malloc level: Eigen's dynamic matrices call std::malloc directly, not operator new, so counting
// operator new alone would miss them. glibc lets the executable interpose malloc; operator new goes through it.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, size);
}

using namespace cmtm;

namespace {
// Keeps the compiler from dropping an allocation whose result is unused.
void benchmark_guard(const Eigen::VectorXd& x) { asm volatile("" : : "r"(x.data()) : "memory"); }
}  // namespace

// Every getter of cmtm_derivatives.hpp, the passes, DGC and the reverse-mode row: none allocates.
TEST(NoAllocation, ReferenceRneaCmtmPassAndEveryGetter) {
  for (const char* spec : {"serial:20", "humanoid", "humanoid:tangent", "spherical:5", "tree:15"}) {
    const Model model = loadModel(spec);
    const State s = randomState(model, 1);
    RneaData<double> data(model);
    CmtmData ws(model);
    const int nv = model.nv(), last = model.numLinks() - 1;
    Eigen::MatrixXd full(nv, 3 * nv), row(model.link(last).nv, 3 * nv);
    Eigen::MatrixXd link(18, 3 * nv), world(9, 3 * nv), force(6, 3 * nv), zmp(2, 3 * nv);
    Frame tip;
    tip.link = last;
    tip.offset.p = Vector3d(0.1, -0.2, 0.3);
    const Cost cost = parseCost(model, "torque,zmp:0.1,0.0,position:" + model.link(model.numLinks() - 1).name + ":0,0,1");
    DgcData dgc(model);
    g_allocations = 0;
    g_counting = true;
    inverseDynamics(model, s, data);
    computeCmtmDerivatives(model, s, ws);
    torqueJacobian(model, ws, full);
    torqueRowJacobian(model, ws, model.numLinks() - 1, row);
    wrenchJacobian(model, ws, Eigen::Ref<Eigen::MatrixXd>(full.topRows(6)));
    linkJacobian(model, ws, tip, link);
    linkWorldJacobian(model, ws, tip, world);
    inertialForceJacobian(model, ws, last, force);
    jointForceJacobian(model, ws, last, force);
    const Matrix6x18d M = inertialForceOperator(model, ws, last);
    const Cmtm C = frameCmtm(ws, tip);
    if (std::abs(ws.fw[2]) > 1e-3) zmpJacobian(model, ws, 0.05, zmp);
    dgcGradient(model, s, cost, ws, dgc);
    torqueRowAdjoint(model, s, model.numLinks() - 1, ws, dgc, row);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << spec;
    EXPECT_TRUE(M.allFinite() && C.v.allFinite() && link.allFinite() && world.allFinite() && force.allFinite());
  }
}

TEST(NoAllocation, SuleimanPasses) {
  const Model model = loadModel("serial:12");
  const State s = randomState(model, 2);
  SuleimanData ws(model);
  Eigen::MatrixXd row(1, 3 * model.nv());
  g_allocations = 0;
  g_counting = true;
  suleimanTorqueRow(model, s, 0, ws, row);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(NoAllocation, MotionProblemEvaluationsBothRoutes) {
  // Cost and gradient of the penalized trajectory (spline sampling, CMTM pass, penalties and distances, DGC or
  // the Jacobian route, chain rule), evaluated once first so that the workspaces exist.
  const Scenario s = loadScenario(test::fixture("scenarios/small-arm.json"));
  MotionProblem p(s);
  const VectorXd x = p.initialGuess();
  VectorXd g(p.numParameters());
  for (GradientRoute route : {GradientRoute::Dgc, GradientRoute::Jacobian}) {
    p.evaluate(x.data(), g.data(), route);
    g_allocations = 0;
    g_counting = true;
    p.evaluate(x.data(), g.data(), route);
    p.evaluate(x.data(), nullptr, route);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << toString(route);
  }
}

TEST(NoAllocation, CounterDetectsAllocations) {
  // The counter itself works: operator new and Eigen's dynamic vectors are both seen.
  g_allocations = 0;
  g_counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 2);
  g_allocations = 0;
  g_counting = true;
  {
    const Eigen::VectorXd x = Eigen::VectorXd::Ones(50);
    benchmark_guard(x);
  }
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 1);
}
