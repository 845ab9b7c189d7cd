#include "build_info.hpp"

#include <fmt/core.h>
#include <fstream>
#include <sys/utsname.h>
#include <thread>
#include <unistd.h>

#include "cmtm/version.hpp"

namespace cmtm::cli {
namespace {

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::string hostName() {
  char buf[256] = {0};
  return gethostname(buf, sizeof buf - 1) == 0 ? buf : "unknown";
}

}  // namespace

nlohmann::json buildInfoJson() {
  utsname u{};
  uname(&u);
  return nlohmann::json{{"version", version()},
                        {"git_revision", gitRevision()},
                        {"compiler", compilerDescription()},
                        {"build_type", buildType()},
                        {"host", hostName()},
                        {"os", std::string(u.sysname) + " " + u.release + " " + u.machine},
                        {"cpu", cpuModel()},
                        {"hardware_threads", std::thread::hardware_concurrency()}};
}

std::string buildInfoLine() {
  return fmt::format("cmtm-bench {} ({}) on {} [{}], {}, {}", version(), gitRevision(), hostName(), cpuModel(),
                     compilerDescription(), buildType());
}

}  // namespace cmtm::cli
