// Machine, compiler, flags and git revision, recorded in every report the command writes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace cmtm::cli {

nlohmann::json buildInfoJson();
// One line for text reports: "cmtm-bench 0.1.0 (rev) on host, GCC 12.2.0 -O3 -DNDEBUG, Release".
std::string buildInfoLine();

}  // namespace cmtm::cli
