// The hot paths allocate nothing once their workspace exists: counted by replacing the global operator new.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "cmtm/cmtm_derivatives.hpp"
#include "cmtm/dgc.hpp"
#include "cmtm/suleiman.hpp"
#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace cmtm;

TEST(NoAllocation, ReferenceRneaCmtmPassAndTorqueJacobians) {
  for (const char* spec : {"serial:20", "humanoid", "humanoid:tangent", "spherical:5", "tree:15"}) {
    const Model model = loadModel(spec);
    const State s = randomState(model, 1);
    Data data(model);
    CmtmWorkspace ws(model);
    Eigen::MatrixXd full(model.nv(), 3 * model.nv()), row(model.link(model.numLinks() - 1).nv, 3 * model.nv());
    const Cost cost = parseCost(model, "torque,zmp:0.1,0.0,position:" + model.link(model.numLinks() - 1).name + ":0,0,1");
    DgcWorkspace dgc(model);
    g_allocations = 0;
    g_counting = true;
    inverseDynamics(model, s, data);
    computeCmtmDerivatives(model, s, ws);
    torqueJacobian(model, ws, full);
    torqueRowJacobian(model, ws, model.numLinks() - 1, row);
    wrenchJacobian(model, ws, Eigen::Ref<Eigen::MatrixXd>(full.topRows(6)));
    dgcGradient(model, s, cost, dgc);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << spec;
  }
}

TEST(NoAllocation, SuleimanPasses) {
  const Model model = loadModel("serial:12");
  const State s = randomState(model, 2);
  SuleimanWorkspace ws(model);
  Eigen::MatrixXd row(1, 3 * model.nv());
  g_allocations = 0;
  g_counting = true;
  suleimanTorqueRow(model, s, 0, ws, row);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(NoAllocation, CounterDetectsAllocations) {
  // The counter itself works: a vector that grows allocates.
  g_allocations = 0;
  g_counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 2);
}
