// cmtm-bench: CMTM derivatives of robot dynamics, their references, and the benchmarks that compare them.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <new>

#include "cmtm/core/error.hpp"
#include "cmtm/core/version.hpp"
#include "output/build_info.hpp"
#include "commands/commands.hpp"
#include "options/validators.hpp"
#include "output/exit_codes.hpp"

int main(int argc, char** argv) {
  using namespace cmtm::cli;
  CLI::App app{"cmtm-bench: analytical derivatives of robot kinematics and dynamics with the Comprehensive Motion "
               "Transformation Matrix (Ayusawa & Yoshida, IJRR 2018), checked against finite differences and "
               "autodiff, and benchmarked.\nExit codes: 0 success, 1 a check failed, 2 usage or input error.",
               "cmtm-bench"};
  app.set_version_flag("--version", std::string("cmtm-bench ") + cmtm::version() + " (" + cmtm::gitRevision() + ")");
  app.require_subcommand(1);
  recordCommandLine(argc, argv);
  int exit_code = kExitSuccess;
  registerInfoCommand(app, exit_code);
  registerEvalCommand(app, exit_code);
  registerValidateCommand(app, exit_code);
  registerGradCommand(app, exit_code);
  registerScaleCommand(app, exit_code);
  registerReportCommand(app, exit_code);
  registerCheckCommand(app, exit_code);
  registerRobotsCommand(app, exit_code);
  registerOptimizeCommand(app, exit_code);
  registerSimulateCommand(app, exit_code);
  registerIdentifyCommand(app, exit_code);
  registerMethodsCommand(app, exit_code);
  registerCodegenCommand(app, exit_code);
  requireFiniteNumbers(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A usage error reads like every other error: "error: ..." first (CLI11 prints the bare message).
    fmt::print(stderr, "error: {}\nRun with --help for more information.\n", e.what());
    return kExitUsage;
  } catch (const cmtm::Error& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "error: out of memory: the model or the requested output is too large for this machine\n");
    return kExitUsage;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: unexpected failure: {}\n", e.what());
    return kExitUsage;
  }
  // Output lost to a full disk or a closed pipe is an error, not a success (`> /dev/full` used to exit 0).
  std::cout.flush();
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
    fmt::print(stderr, "error: writing to standard output failed: {}\n", std::strerror(errno));
    return kExitUsage;
  }
  return exit_code;
}
