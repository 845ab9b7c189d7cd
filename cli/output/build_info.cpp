#include "output/build_info.hpp"

#include <fmt/core.h>
#include <fstream>
#include <sys/utsname.h>
#include <thread>
#include <unistd.h>

#include <Eigen/Core>
#include <ceres/version.h>

#include "cmtm/core/version.hpp"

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

std::string& storedCommandLine() {
  static std::string line;
  return line;
}

std::string eigenVersion() {
  return fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
}

}  // namespace

void recordCommandLine(int argc, char** argv) {
  std::string& line = storedCommandLine();
  line.clear();
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const bool quote = a.empty() || a.find_first_of(" \t\"'*$") != std::string::npos;
    line += (i ? " " : "") + (quote ? "'" + a + "'" : a);
  }
}

const std::string& commandLine() { return storedCommandLine(); }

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
                        {"hardware_threads", std::thread::hardware_concurrency()},
                        {"eigen", eigenVersion()},
                        {"ceres", CERES_VERSION_STRING},
                        {"google_benchmark", CMTM_BENCHMARK_VERSION},
                        {"command_line", commandLine()}};
}

std::string buildInfoLine() {
  return fmt::format("cmtm-bench {} ({}) on {} [{}, {} threads], {}, {}; Eigen {}, Ceres {}, Google Benchmark {}",
                     version(), gitRevision(), hostName(), cpuModel(), std::thread::hardware_concurrency(),
                     compilerDescription(), buildType(), eigenVersion(), CERES_VERSION_STRING, CMTM_BENCHMARK_VERSION);
}

}  // namespace cmtm::cli
