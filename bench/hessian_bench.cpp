// Second-order derivatives (gradient/hessian.hpp, docs/theory.md §15) against their units, side by side in one run:
// our RNEA, DGC's gradient of 1/2 |tau|^2, the Hessian-vector product of that cost and of lambda^T tau, the contracted
// Hessian of lambda^T tau, our full first-order torque Jacobian, our four full tensors (torqueSecondDerivatives, one
// contracted Hessian per torque; timed up to nv 64, -1 beyond) and, with Pinocchio built, its rnea,
// computeRNEADerivatives and ComputeRNEASecondOrderDerivatives (the four tensors). Median of 15 rounds of interleaved
// repetitions per method, and the largest relative difference of our contracted Hessian from Pinocchio's tensors
// contracted with the same lambda (in Pinocchio's local-frame convention, toLocalFrameHessian). Usage:
//   cmtm-hessian-bench MODEL [MODEL ...]   (paths or generator specs; "+float:PATH" adds a free joint at the root)
// Output: a comment line with the build (revision, compiler and flags), then one CSV line per model on stdout (header
// first); times in microseconds.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "cmtm/core/error.hpp"
#include "cmtm/core/random.hpp"
#include "cmtm/core/version.hpp"
#include "cmtm/derivatives/cmtm_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/gradient/dgc.hpp"
#include "cmtm/gradient/hessian.hpp"
#include "cmtm/io/model_source.hpp"
#ifdef CMTM_HAVE_PINOCCHIO
#include "pinocchio_peer.hpp"
#endif

using namespace cmtm;

namespace {

// Median seconds per call of each function: 15 rounds, each running every function `inner` times in turn.
std::vector<double> interleavedMedians(const std::vector<std::function<double()>>& fs, int inner) {
  std::vector<std::vector<double>> t(fs.size());
  double sink = 0;
  for (int r = 0; r < 15; ++r)
    for (size_t m = 0; m < fs.size(); ++m) {
      const auto a = std::chrono::steady_clock::now();
      for (int k = 0; k < inner; ++k) sink += fs[m]();
      t[m].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count() / inner);
    }
  std::vector<double> out;
  for (auto& v : t) {
    std::nth_element(v.begin(), v.begin() + 7, v.end());
    out.push_back(v[7]);
  }
  if (sink == 1.2345) std::printf("#\n");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: cmtm-hessian-bench MODEL [MODEL ...]\n");
    return 2;
  }
  std::printf("# cmtm %s, revision %s, %s, %s\n", version(), gitRevision(), compilerDescription(), buildType());
  std::printf("model,nv,rnea_us,dgc_us,hvp_cost_us,hvp_torque_us,torque_hessian_us,full_jacobian_us,pin_rnea_us,"
              "pin_rnea_derivatives_us,pin_second_order_us,hvp_per_rnea,torque_hessian_per_full_jacobian,"
              "pin_second_order_per_torque_hessian,max_rel_diff_pinocchio,our_tensors_us,our_tensors_per_pin\n");
  for (int a = 1; a < argc; ++a) {
    try {
      std::string spec = argv[a];
      ModelOptions options;
      if (spec.rfind("+float:", 0) == 0) {
        options.floating_base = true;
        spec = spec.substr(7);
      }
      const Model model = loadModel(spec, options);
      const int nv = model.nv();
      const State s = randomState(model, 1601);
      Rng rng(1602);
      VectorXd v(3 * nv), lambda(nv);
      for (int i = 0; i < 3 * nv; ++i) v[i] = rng.uniform(-1.0, 1.0);
      for (int i = 0; i < nv; ++i) lambda[i] = rng.uniform(-1.0, 1.0);
      const Cost cost = parseCost(model, "torque");
      RneaData<double> rnea(model);
      CmtmData data(model), full_data(model);
      DgcData dgc(model);
      HessianData hessian(model);
      Eigen::MatrixXd H(3 * nv, 3 * nv), J(nv, 3 * nv);
      std::vector<std::function<double()>> fs = {
          [&] { return inverseDynamics(model, s, rnea)[0]; },
          [&] { return dgcGradient(model, s, cost, data, dgc); },
          [&] { return costHessianVector(model, s, cost, v, hessian); },
          [&] { return torqueHessianVector(model, s, lambda, v, hessian); },
          [&] {
            torqueHessian(model, s, lambda, hessian, H);
            return H(0, 0);
          },
          [&] {
            computeCmtmDerivatives(model, s, full_data);
            torqueJacobian(model, full_data, J);
            return J(0, 0);
          }};
#ifdef CMTM_HAVE_PINOCCHIO
      std::unique_ptr<peer::PinocchioPeer> pin;
      if (peer::pinocchioModelRefusal(model).empty()) {
        pin = std::make_unique<peer::PinocchioPeer>(model);
        pin->prepare(s);
        fs.push_back([&] { return pin->timedRnea(); });
        fs.push_back([&] { return pin->timedRneaDerivatives(); });
        fs.push_back([&] { return pin->timedRneaSecondOrder(); });
      }
#endif
      double agreement = -1;
#ifdef CMTM_HAVE_PINOCCHIO
      if (pin) {
        Eigen::MatrixXd theirs(3 * nv, 3 * nv);
        torqueHessian(model, s, lambda, hessian, H);
        torqueHessianVector(model, s, lambda, VectorXd::Zero(3 * nv), hessian);
        toLocalFrameHessian(model, hessian.gradient, H);
        pin->contractedTorqueHessian(s, lambda, theirs);
        agreement = (H - theirs).cwiseAbs().maxCoeff() / std::max(1.0, theirs.cwiseAbs().maxCoeff());
        pin->prepare(s);
      }
#endif
      const int inner = std::max(1, 20000 / (nv * nv + 10));
      std::vector<double> t = interleavedMedians(fs, inner);
      // Our full tensors (nv contracted Hessians) on their own: slower by a factor nv, timed with fewer rounds' worth.
      double tensors = -1;
      if (nv <= 64) {
        TorqueTensors T;
        tensors = interleavedMedians({[&] {
                                        torqueSecondDerivatives(model, s, hessian, T);
                                        return T.dqdq(0, 0);
                                      }},
                                     1)[0];
      }
      const auto us = [&](size_t i) { return i < t.size() ? t[i] * 1e6 : -1.0; };
      std::printf("%s,%d,%.3f,%.3f,%.3f,%.3f,%.2f,%.3f,%.3f,%.3f,%.2f,%.2f,%.2f,%.3f,%.2g,%.1f,%.1f\n", argv[a], nv, us(0),
                  us(1), us(2), us(3), us(4), us(5), us(6), us(7), us(8), t[2] / t[0], t[4] / t[5],
                  t.size() > 8 ? t[8] / t[4] : -1.0, agreement, tensors > 0 ? tensors * 1e6 : -1.0,
                  tensors > 0 && t.size() > 8 ? tensors / t[8] : -1.0);
      std::fflush(stdout);
    } catch (const Error& e) {
      std::fprintf(stderr, "cmtm-hessian-bench: %s: %s\n", argv[a], e.what());
      return 2;
    }
  }
  return 0;
}
