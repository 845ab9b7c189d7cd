// The §6.4 identification problem's gradient (humanoid-pe, 401 samples, 189 base parameters) with 1 and 2 threads,
// and the parts of its serial step: kappa of the stacked reduced regressor (2406 x 189) by the tall-skinny QR of
// two row blocks (each factored on its own thread), then the QR of their stacked R factors and the extreme singular
// pairs of the r x r R (against a full SVD of R, the former method).
#include <benchmark/benchmark.h>

#include <Eigen/SVD>

#include "cmtm/core/random.hpp"
#include "cmtm/identification/base_parameters.hpp"
#include "cmtm/motion/identification_problem.hpp"

namespace {

constexpr int kRows = 2406, kColumns = 189;

Eigen::MatrixXd randomTall(int rows, int cols) {
  cmtm::Rng rng(3);
  Eigen::MatrixXd A(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) A(r, c) = rng.uniform(-1.0, 1.0) * (1.0 + c);  // kappa in the hundreds
  return A;
}

void BM_KappaFactorOneBlock(benchmark::State& st) {  // parallel part: one of the two row blocks
  const Eigen::MatrixXd A = randomTall(kRows / 2, kColumns);
  cmtm::ConditionData ws;
  cmtm::prepareBlocks(2, kColumns, ws);
  for (auto _ : st) cmtm::factorBlock(A, 0, ws);
}

void BM_KappaOfStackedFactors(benchmark::State& st) {  // serial part: QR of [R_1; R_2] and the SVD of R
  const Eigen::MatrixXd A = randomTall(kRows, kColumns);
  cmtm::ConditionData ws;
  cmtm::ExtremeSingularPairs pairs;
  cmtm::prepareBlocks(2, kColumns, ws);
  cmtm::factorBlock(A.topRows(kRows / 2), 0, ws);
  cmtm::factorBlock(A.bottomRows(kRows - kRows / 2), 1, ws);
  for (auto _ : st) benchmark::DoNotOptimize(cmtm::conditionNumberOfBlocks(ws, pairs));
}

void BM_KappaSvdOfR(benchmark::State& st) {  // a full SVD of R: how the extreme pairs were found before
  const Eigen::MatrixXd R = randomTall(kColumns, kColumns).triangularView<Eigen::Upper>();
  Eigen::BDCSVD<Eigen::MatrixXd> svd;
  for (auto _ : st) {
    svd.compute(R, Eigen::ComputeFullV);
    benchmark::DoNotOptimize(svd.singularValues().data());
  }
}

// One gradient evaluation of the humanoid-pe problem at its initial guess; range(0) = threads.
void BM_IdentificationGradient(benchmark::State& st) {
  static const cmtm::IdentificationScenario s = cmtm::loadIdentificationScenario(CMTM_FIXTURES_DIR "/scenarios/humanoid-pe.json");
  cmtm::IdentificationProblem p(s, static_cast<int>(st.range(0)));
  const cmtm::VectorXd x = p.initialGuess();
  cmtm::VectorXd g(p.numParameters());
  for (auto _ : st) benchmark::DoNotOptimize(p.evaluate(x.data(), g.data(), cmtm::GradientRoute::Dgc));
}

}  // namespace

BENCHMARK(BM_KappaFactorOneBlock)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KappaOfStackedFactors)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KappaSvdOfR)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IdentificationGradient)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
