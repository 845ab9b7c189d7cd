// Google Benchmark suite: the reference RNEA on serial:N, the time unit every derivative method is compared to.
#include <benchmark/benchmark.h>

#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/multibody/generators.hpp"

namespace {

void BM_ReferenceRnea(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const cmtm::Model model = cmtm::makeSerialArm(n, 1);
  const cmtm::State x = cmtm::randomState(model, 7);
  cmtm::RneaData<double> data(model);
  for (auto _ : st) benchmark::DoNotOptimize(cmtm::inverseDynamics(model, x, data).data());
  st.counters["n"] = n;
}
BENCHMARK(BM_ReferenceRnea)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);

}  // namespace
