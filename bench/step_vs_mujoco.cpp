// One simulation step's Jacobians A, B: ours (computeStepDerivatives, analytic) against MuJoCo's mjd_transitionFD
// (forward and centred differences of mj_step, integrator Euler) on the same contact-free model, side by side in
// one run: median wall time of each over interleaved repetitions, and each's largest relative difference from ours
// and from central differences of our reference step (finiteDifferenceStepJacobian). Models whose every joint MuJoCo
// steps as we do (hinges, slides, tangent ball and free joints; docs/theory.md §14). Usage:
//   cmtm-step-bench [--floating] MODEL [MODEL ...]   (paths or generator specs; h = 2 ms, MuJoCo's default
//                                                    timestep; --floating adds a free joint at each model's root)
// Output: one CSV line per model on stdout (header first).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cmtm/core/error.hpp"
#include "cmtm/derivatives/step_derivatives.hpp"
#include "cmtm/dynamics/inverse_dynamics.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/reference/finite_difference.hpp"
#include "mujoco_peer.hpp"

using namespace cmtm;

namespace {

template <class F>
double medianSeconds(F&& f, int inner) {
  std::vector<double> t;
  for (int r = 0; r < 15; ++r) {
    const auto a = std::chrono::steady_clock::now();
    for (int k = 0; k < inner; ++k) f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count() / inner);
  }
  std::nth_element(t.begin(), t.begin() + 7, t.end());
  return t[7];
}

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace

int main(int argc, char** argv) {
  int first = 1;
  ModelOptions options;
  if (argc > 1 && std::string(argv[1]) == "--floating") {
    options.floating_base = true;
    first = 2;
  }
  if (argc <= first) {
    std::fprintf(stderr, "usage: cmtm-step-bench [--floating] MODEL [MODEL ...]\n");
    return 2;
  }
  std::printf("model,nv,ours_us,mujoco_forward_us,mujoco_centred_us,forward_over_ours,ours_vs_fd,forward_vs_ours,"
              "centred_vs_ours\n");
  for (int a = first; a < argc; ++a) {
    try {
      const Model model = loadModel(argv[a], options);
      const int nv = model.nv();
      const double h = 0.002;
      const State s = randomState(model, 1);
      RneaData<double> rnea(model);
      const VectorXd tau = inverseDynamics(model, s, rnea);
      StepDerivativesData ours(model);
      peer::MujocoPeer mj(model);
      computeStepDerivatives(model, s.q, s.dq, tau, h, ours);
      Eigen::MatrixXd AB(2 * nv, 3 * nv), Af(2 * nv, 2 * nv), Bf(2 * nv, nv), Ac(2 * nv, 2 * nv), Bc(2 * nv, nv);
      AB << ours.A, ours.B;
      mj.transitionFD(s.q, s.dq, tau, h, 1e-6, false, Af, Bf);
      mj.transitionFD(s.q, s.dq, tau, h, 1e-6, true, Ac, Bc);
      Eigen::MatrixXd ABf(2 * nv, 3 * nv), ABc(2 * nv, 3 * nv);
      ABf << Af, Bf;
      ABc << Ac, Bc;
      const JacobianResult fd = finiteDifferenceStepJacobian(model, s.q, s.dq, tau, h);
      mj.prepareTransition(s, tau, h);
      const int inner = std::max(1, 20000 / (nv * nv));
      double t_ours = 0, t_fwd = 0, t_ctr = 0, sink = 0;
      for (int round = 0; round < 3; ++round) {  // interleaved: the minimum of three medians per method
        const double o = medianSeconds([&] { computeStepDerivatives(model, s.q, s.dq, tau, h, ours); sink += ours.A(0, 0); }, inner);
        const double f = medianSeconds([&] { sink += mj.timedTransitionFD(1e-6, false); }, inner);
        const double c = medianSeconds([&] { sink += mj.timedTransitionFD(1e-6, true); }, inner);
        t_ours = round ? std::min(t_ours, o) : o;
        t_fwd = round ? std::min(t_fwd, f) : f;
        t_ctr = round ? std::min(t_ctr, c) : c;
      }
      std::printf("%s,%d,%.2f,%.2f,%.2f,%.2f,%.1e,%.1e,%.1e\n", model.name().c_str(), nv, t_ours * 1e6, t_fwd * 1e6,
                  t_ctr * 1e6, t_fwd / t_ours, relative(AB, fd.jacobian), relative(ABf, AB), relative(ABc, AB));
      if (sink == 12345.678) std::printf("#\n");
    } catch (const Error& e) {
      std::fprintf(stderr, "cmtm-step-bench: %s: %s\n", argv[a], e.what());
      return 2;
    }
  }
  return 0;
}
