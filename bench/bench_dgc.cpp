// Google Benchmark suite for the paper's Figs. 3-5 on serial:N: one torque row by CMTM and by the Suleiman
// baseline, and the gradient of a torque cost by DGC and by the Jacobian route.
#include <benchmark/benchmark.h>

#include "cmtm/gradient/dgc.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/derivatives/suleiman.hpp"
#include "cmtm/gradient/jacobian_route.hpp"

namespace {

const std::vector<long> kSizes = {5, 10, 20, 40, 80, 160};

void BM_SuleimanTorqueRow(benchmark::State& st) {
  const cmtm::Model model = cmtm::makeSerialArm(static_cast<int>(st.range(0)), 1);
  const cmtm::State x = cmtm::randomState(model, 7);
  cmtm::SuleimanData ws(model);
  Eigen::MatrixXd row(1, 3 * model.nv());
  for (auto _ : st) {
    cmtm::suleimanTorqueRow(model, x, 0, ws, row);
    benchmark::DoNotOptimize(row.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}

// Gradient of 1/2 sum tau^2 (Fig. 5) or of 1/2 tau_1^2 (Fig. 4; range(1) = 1).
void BM_DgcTorqueCost(benchmark::State& st) {
  const cmtm::Model model = cmtm::makeSerialArm(static_cast<int>(st.range(0)), 1);
  const cmtm::State x = cmtm::randomState(model, 7);
  const cmtm::Cost cost = cmtm::parseCost(model, st.range(1) ? "torque:link1_joint" : "torque");
  cmtm::CmtmData cmtm(model);
  cmtm::DgcData ws(model);
  for (auto _ : st) benchmark::DoNotOptimize(cmtm::dgcGradient(model, x, cost, cmtm, ws));
  st.counters["n"] = static_cast<double>(st.range(0));
}

void BM_JacobianRouteTorqueCost(benchmark::State& st) {
  const cmtm::Model model = cmtm::makeSerialArm(static_cast<int>(st.range(0)), 1);
  const cmtm::State x = cmtm::randomState(model, 7);
  const cmtm::Cost cost = cmtm::parseCost(model, st.range(1) ? "torque:link1_joint" : "torque");
  cmtm::CmtmData cmtm(model);
  cmtm::JacobianRouteData ws(model);
  for (auto _ : st) benchmark::DoNotOptimize(cmtm::jacobianRouteGradient(model, x, cost, cmtm, ws));
  st.counters["n"] = static_cast<double>(st.range(0));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : kSizes) b->Arg(n);
}
void sizesAndRowFlag(benchmark::internal::Benchmark* b) {
  for (long one : {0, 1})
    for (long n : kSizes) b->Args({n, one});
}

BENCHMARK(BM_SuleimanTorqueRow)->Apply(sizes);
BENCHMARK(BM_DgcTorqueCost)->Apply(sizesAndRowFlag);
BENCHMARK(BM_JacobianRouteTorqueCost)->Apply(sizesAndRowFlag);

}  // namespace
