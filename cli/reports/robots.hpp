// The real-robot table of `cmtm-bench robots` and of the report. Needs the Pinocchio peer.
#pragma once

#include <string>

namespace cmtm::cli {

// Measures every robot of example-robot-data under `dir` (ours and Pinocchio's, side by side); writes robots.md,
// robots.csv and robots.json into `out` and returns the markdown table.
std::string robotsTable(const std::string& dir, const std::string& out, double min_time, int repetitions);
// The example-robot-data directory found at configure time ("" if none).
std::string defaultRobotDir();

}  // namespace cmtm::cli
