// Micro benchmarks for developers: CMTM algebra, the light CMTM pass (FK + dynamics) and each Jacobian getter.
#include <benchmark/benchmark.h>

#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/core/random.hpp"
#include "serial_arm_fixture.hpp"

namespace {

cmtm::Cmtm randomCmtm(cmtm::Rng& rng) {
  cmtm::Vector6d v, a;
  for (int k = 0; k < 6; ++k) v[k] = rng.uniform(-1, 1), a[k] = rng.uniform(-1, 1);
  return cmtm::Cmtm{cmtm::Pose3d{rng.rotation(), rng.vector3(-1, 1)}, v, a};
}

void BM_CmtmProduct(benchmark::State& st) {
  cmtm::Rng rng(1);
  const cmtm::Cmtm A = randomCmtm(rng), B = randomCmtm(rng);
  for (auto _ : st) benchmark::DoNotOptimize((A * B).v);
}
BENCHMARK(BM_CmtmProduct);

void BM_CmtmInverse(benchmark::State& st) {
  cmtm::Rng rng(2);
  const cmtm::Cmtm A = randomCmtm(rng);
  for (auto _ : st) benchmark::DoNotOptimize(A.inverse().v);
}
BENCHMARK(BM_CmtmInverse);

void BM_CmtmApplyJet(benchmark::State& st) {
  cmtm::Rng rng(3);
  const cmtm::Cmtm A = randomCmtm(rng);
  cmtm::Vector18d u;
  for (int k = 0; k < 18; ++k) u[k] = rng.uniform(-1, 1);
  for (auto _ : st) benchmark::DoNotOptimize(A.apply(u));
}
BENCHMARK(BM_CmtmApplyJet);

// serial:N with the derivative pass already run, for the getters below.
struct Arm : cmtm::bench::SerialArm {
  explicit Arm(int n) : SerialArm(n) { cmtm::computeCmtmDerivatives(model, x, ws); }
};

// Forward kinematics as a CMTM chain product plus inverse dynamics (what DGC needs).
void BM_CmtmDynamics(benchmark::State& st) {
  Arm arm(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    cmtm::computeCmtmDynamics(arm.model, arm.x, arm.ws);
    benchmark::DoNotOptimize(arm.ws.tau.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}
BENCHMARK(BM_CmtmDynamics)->Arg(10)->Arg(40)->Arg(160);

// Getters after one computeCmtmDerivatives: end-effector link Jacobian, joint force of the base, ZMP.
void BM_LinkJacobian(benchmark::State& st) {
  Arm arm(static_cast<int>(st.range(0)));
  const cmtm::Frame tip = arm.model.frame(arm.model.link(arm.model.numLinks() - 1).name);
  Eigen::MatrixXd J(18, 3 * arm.model.nv());
  for (auto _ : st) {
    cmtm::linkJacobian(arm.model, arm.ws, tip, J);
    benchmark::DoNotOptimize(J.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}
BENCHMARK(BM_LinkJacobian)->Arg(10)->Arg(40)->Arg(160);

void BM_JointForceJacobian(benchmark::State& st) {
  Arm arm(static_cast<int>(st.range(0)));
  Eigen::MatrixXd J(6, 3 * arm.model.nv());
  for (auto _ : st) {
    cmtm::jointForceJacobian(arm.model, arm.ws, 0, J);
    benchmark::DoNotOptimize(J.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}
BENCHMARK(BM_JointForceJacobian)->Arg(10)->Arg(40)->Arg(160);

void BM_ZmpJacobian(benchmark::State& st) {
  Arm arm(static_cast<int>(st.range(0)));
  Eigen::MatrixXd J(2, 3 * arm.model.nv());
  for (auto _ : st) {
    cmtm::zmpJacobian(arm.model, arm.ws, 0.0, J, 0.0);
    benchmark::DoNotOptimize(J.data());
  }
  st.counters["n"] = static_cast<double>(st.range(0));
}
BENCHMARK(BM_ZmpJacobian)->Arg(10)->Arg(40)->Arg(160);

}  // namespace
