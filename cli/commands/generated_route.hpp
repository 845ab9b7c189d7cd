// --codegen of the trajectory commands (optimize, identify): the model's generated sample pass
// (peer/generated_cmtm.hpp's GeneratedSamplePass) set up once, its generation and compile costs printed and recorded,
// and the routes of the two runs: the generated route first and --gradient's second, or --gradient's route and the
// other generic one when the code is refused (size cap, compile budget), with a message saying so.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cmtm/gradient/jacobian_route.hpp"
#include "generated_cmtm.hpp"
#include "output/setup_cost_json.hpp"
#include "reports/slope_fit.hpp"

namespace cmtm::cli {

struct GeneratedRoute {
  std::shared_ptr<peer::GeneratedSamplePass> pass;  // null without --codegen
  nlohmann::json json;                              // summary.json's "codegen": functions, fallback
  GradientRoute first, second;                      // the main run's route and --compare's
};

// `codegen` false: no pass, --gradient's route first and the other generic route second.
inline GeneratedRoute setUpGeneratedRoute(bool codegen, const Model& model, SpecializedPass::Scope scope,
                                          GradientRoute route) {
  GeneratedRoute g{nullptr, nlohmann::json(), route,
                   route == GradientRoute::Dgc ? GradientRoute::Jacobian : GradientRoute::Dgc};
  if (!codegen) return g;
  g.pass = std::make_shared<peer::GeneratedSamplePass>(model, scope);
  for (const peer::PeerSetupCost& c : g.pass->setupCosts()) {
    g.json["functions"].push_back(setupCostJson(c));
    fmt::print("codegen {}: generated in {:.2f} s, compiled in {:.2f} s{}, {} bytes of C\n", c.function, c.generate_s,
               c.compile_s, c.cached ? " (cached)" : "", c.code_bytes);
  }
  if (g.pass->refusal().empty()) {
    g.first = GradientRoute::Generated;
    g.second = route;
  } else {
    fmt::print("codegen: {}; the {} route runs instead\n", g.pass->refusal(), toString(route));
    g.json["fallback"] = g.pass->refusal();
  }
  return g;
}

// One gradient evaluation at x by DGC and by the generated route, side by side on one thread, interleaved, median of
// `reps` each: the whole evaluation, and its own part without the work both routes share, read from the problem's
// clock `shared_seconds` (wall time on one thread; null: nothing is taken out).
struct RouteTiming {
  double dgc_s = 0, generated_s = 0, dgc_own_s = 0, generated_own_s = 0;
};
template <class Problem, class ProblemScenario>
RouteTiming timeGeneratedAgainstDgc(const ProblemScenario& scenario, const std::shared_ptr<const SpecializedPass>& pass,
                                    const VectorXd& x, int reps,
                                    const std::function<double(const Problem&)>& shared_seconds = nullptr) {
  Problem p(scenario, 1);
  p.useSpecializedPass(pass);
  VectorXd g(p.numParameters());
  std::vector<double> total[2], own[2];
  for (int r = 0; r < reps; ++r)
    for (int k = 0; k < 2; ++k) {
      const double shared0 = shared_seconds ? shared_seconds(p) : 0.0;
      const auto t0 = std::chrono::steady_clock::now();
      p.evaluate(x.data(), g.data(), k ? GradientRoute::Generated : GradientRoute::Dgc);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      total[k].push_back(seconds);
      own[k].push_back(seconds - ((shared_seconds ? shared_seconds(p) : 0.0) - shared0));
    }
  return {median(total[0]), median(total[1]), median(own[0]), median(own[1])};
}

}  // namespace cmtm::cli
