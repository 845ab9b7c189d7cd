// Google Benchmark suite: the CMTM derivative pass, one torque row and the full torque Jacobian on serial:N, next
// to one reference RNEA call (bench_reference_dynamics.cpp) measured in the same run.
#include <benchmark/benchmark.h>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/multibody/generators.hpp"
#include "serial_arm_fixture.hpp"

namespace {

using Fixture = cmtm::bench::SerialArm;

void BM_CmtmPass(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    cmtm::computeCmtmDerivatives(f.model, f.x, f.ws);
    benchmark::DoNotOptimize(f.ws.tau.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}

// Fig. 3 of the paper: the Jacobian of the first joint's torque w.r.t. (q, dq, ddq), including the O(N) pass.
void BM_CmtmTorqueRow(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  Eigen::MatrixXd row(1, 3 * f.model.nv());
  for (auto _ : st) {
    cmtm::computeCmtmDerivatives(f.model, f.x, f.ws);
    cmtm::torqueRowJacobian(f.model, f.ws, 0, row);
    benchmark::DoNotOptimize(row.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}

void BM_CmtmTorqueJacobian(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  Eigen::MatrixXd J(f.model.nv(), 3 * f.model.nv());
  for (auto _ : st) {
    cmtm::computeCmtmDerivatives(f.model, f.x, f.ws);
    cmtm::torqueJacobian(f.model, f.ws, J);
    benchmark::DoNotOptimize(J.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}

BENCHMARK(BM_CmtmPass)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);
BENCHMARK(BM_CmtmTorqueRow)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);
BENCHMARK(BM_CmtmTorqueJacobian)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);

}  // namespace
