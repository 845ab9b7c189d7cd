// Writes command output so that a failure never leaves a partial file behind: the text goes to a temporary file
// beside the target, which is renamed over it only once complete. "-" means standard output.
#pragma once

#include <string>

namespace cmtm::cli {

void writeOutput(const std::string& path, const std::string& content);
// Creates the directory (and its parents) if missing; throws cmtm::Error naming it otherwise.
void ensureDirectory(const std::string& dir);

}  // namespace cmtm::cli
