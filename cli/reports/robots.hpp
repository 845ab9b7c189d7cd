// The real-robot table of `cmtm-bench robots` and of the report. Needs the Pinocchio peer.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "output/output_file.hpp"

namespace cmtm::cli {

struct RobotsTable {
  std::string markdown;         // the table
  std::string casadi_markdown;  // CasADi's section (empty without the peer)
  std::string generated_markdown;  // our generated code's section, next to CasADi's generated code
  std::string forward_markdown;    // forward dynamics and its derivatives, next to Pinocchio's
  std::string step_markdown;       // one simulation step's Jacobians, next to MuJoCo's mjd_transitionFD
  std::string second_order_markdown;  // the product and the contracted Hessian, next to Pinocchio's tensors
  nlohmann::json rows;          // per robot: nv and every time [ns], as in robots.json
};

// Measures every robot of example-robot-data under `dir` (ours and Pinocchio's, side by side); writes robots.md,
// robots.csv and robots.json into `out`.
RobotsTable robotsTable(const std::string& dir, const std::string& out, double min_time, int repetitions,
                        OutputBatch& files);

}  // namespace cmtm::cli
