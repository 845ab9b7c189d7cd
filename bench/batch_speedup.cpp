// Batch derivatives (batch/batch_derivatives.hpp) against the single calls they are made of, side by side in one
// run: per-state wall time of a loop of single calls, of the batch on 1 thread and on T threads, for RNEA, the full
// torque Jacobian, one torque row (the figure joint's, reverse mode) and the DGC gradient of 1/2 |tau|^2, the single
// calls writing each state's result where the batch does (B distinct Jacobians: memory traffic a caller pays either
// way); median of 15 interleaved repetitions. Usage:
//   cmtm-batch-bench [--threads T] [--states B] MODEL [MODEL ...]   (defaults T = 2, B = 64; paths or specs)
// Output: one CSV line per (model, function) on stdout, header first: the per-state microseconds and the ratios
// batch(1)/single (the batch's overhead) and batch(1)/batch(T) (the speed-up).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cmtm/batch/batch_derivatives.hpp"
#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/io/model_source.hpp"

using namespace cmtm;

namespace {

// Median seconds of each function over 15 rounds, the functions interleaved within a round (a loaded machine then
// slows all of them alike).
std::vector<double> interleavedMedians(const std::vector<std::function<void()>>& fs) {
  // Warm-up, 50 ms at least: a pool's new thread starts on its creator's core and stays there until the scheduler
  // moves it (measured: the first function of a run, RNEA at B = 64, came out 0.7-1.0x on 2 threads without this).
  const auto warm = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
  while (std::chrono::steady_clock::now() < warm)
    for (const auto& f : fs) f();
  std::vector<std::vector<double>> t(fs.size());
  for (int r = 0; r < 15; ++r)
    for (size_t i = 0; i < fs.size(); ++i) {
      const auto a = std::chrono::steady_clock::now();
      fs[i]();
      t[i].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    }
  std::vector<double> m;
  for (auto& x : t) {
    std::nth_element(x.begin(), x.begin() + 7, x.end());
    m.push_back(x[7]);
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, B = 64, first = 1;
  for (; first + 1 < argc && argv[first][0] == '-'; first += 2) {
    const std::string flag = argv[first];
    const std::optional<long> value = parseInteger(argv[first + 1]);
    if (!value || *value < 1 || *value > 100000 || (flag != "--threads" && flag != "--states")) {
      std::fprintf(stderr, "cmtm-batch-bench: bad option %s %s\n", argv[first], argv[first + 1]);
      return 2;
    }
    (flag == "--threads" ? threads : B) = static_cast<int>(*value);
  }
  if (first >= argc) {
    std::fprintf(stderr, "usage: cmtm-batch-bench [--threads T] [--states B] MODEL [MODEL ...]\n");
    return 2;
  }
  std::printf("model,nv,function,states,threads,single_us,batch1_us,batchT_us,batch1_over_single,speedup\n");
  for (int a = first; a < argc; ++a) {
    try {
      const Model model = loadModel(argv[a]);
      const int nv = model.nv();
      Eigen::MatrixXd Q(model.nq(), B), DQ(nv, B), DDQ(nv, B);
      for (int b = 0; b < B; ++b) {
        const State s = randomState(model, 100 + static_cast<std::uint64_t>(b));
        Q.col(b) = s.q, DQ.col(b) = s.dq, DDQ.col(b) = s.ddq;
      }
      int link = -1;
      for (int i = 0; i < model.numLinks() && link < 0; ++i)
        if (model.link(i).nv == 1) link = i;
      if (link < 0) throw Error("no 1-DOF joint for the torque row");
      const Cost cost = parseCost(model, "torque");
      BatchDerivatives one(model, 1), many(model, threads);
      RneaData<double> rnea(model);
      CmtmData cmtm(model);
      DgcData dgc(model);
      State s = randomState(model, 1);
      Eigen::MatrixXd tau(nv, B), gradients(3 * nv, B);
      VectorXd values(B);
      std::vector<double> jacobians(static_cast<size_t>(B) * nv * 3 * nv), rows(static_cast<size_t>(B) * 3 * nv);
      const auto state = [&](int b) { s.q = Q.col(b), s.dq = DQ.col(b), s.ddq = DDQ.col(b); };
      struct Case {
        const char* name;
        std::function<void()> single, batch1, batchT;
      };
      const std::vector<Case> cases = {
          {"rnea", [&] { for (int b = 0; b < B; ++b) { state(b); tau.col(b) = inverseDynamics(model, s, rnea); } },
           [&] { one.inverseDynamics(Q, DQ, DDQ, tau); }, [&] { many.inverseDynamics(Q, DQ, DDQ, tau); }},
          {"full-jacobian",  // the single calls write where the batch does: a caller keeps every Jacobian
           [&] {
             for (int b = 0; b < B; ++b) {
               state(b);
               computeCmtmDerivatives(model, s, cmtm);
               Eigen::Map<Eigen::MatrixXd> out(jacobians.data() + static_cast<size_t>(b) * nv * 3 * nv, nv, 3 * nv);
               torqueJacobian(model, cmtm, out);
             }
           },
           [&] { one.torqueJacobians(Q, DQ, DDQ, jacobians.data()); },
           [&] { many.torqueJacobians(Q, DQ, DDQ, jacobians.data()); }},
          {"torque-row",
           [&] {
             for (int b = 0; b < B; ++b) {
               state(b);
               Eigen::Map<Eigen::MatrixXd> out(rows.data() + static_cast<size_t>(b) * 3 * nv, 1, 3 * nv);
               torqueRowAdjoint(model, s, link, cmtm, dgc, out);
             }
           },
           [&] { one.torqueRows(Q, DQ, DDQ, link, rows.data()); }, [&] { many.torqueRows(Q, DQ, DDQ, link, rows.data()); }},
          {"dgc-gradient",
           [&] { for (int b = 0; b < B; ++b) { state(b); values[b] = dgcGradient(model, s, cost, cmtm, dgc); gradients.col(b) = dgc.gradient; } },
           [&] { one.costGradients(Q, DQ, DDQ, cost, values, gradients); },
           [&] { many.costGradients(Q, DQ, DDQ, cost, values, gradients); }},
      };
      for (const Case& c : cases) {
        const std::vector<double> m = interleavedMedians({c.single, c.batch1, c.batchT});
        std::printf("%s,%d,%s,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f\n", argv[a], nv, c.name, B, many.threads(), 1e6 * m[0] / B,
                    1e6 * m[1] / B, 1e6 * m[2] / B, m[1] / m[0], m[1] / m[2]);
      }
    } catch (const Error& e) {
      std::fprintf(stderr, "cmtm-batch-bench: %s: %s\n", argv[a], e.what());
      return 2;
    }
  }
  return 0;
}
