// Machine, compiler, flags and git revision, recorded in every report the command writes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace cmtm::cli {

nlohmann::json buildInfoJson();
// The exact command line of this process (recorded by main before parsing).
void recordCommandLine(int argc, char** argv);
const std::string& commandLine();
// One line for text reports: version, git revision, host, CPU, threads, compiler and flags, build type, library versions.
std::string buildInfoLine();

}  // namespace cmtm::cli
