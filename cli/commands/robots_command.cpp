// cmtm-bench robots: real robots from example-robot-data, our methods next to Pinocchio in one run per robot,
// with the agreement of Pinocchio's derivatives and gradient with ours. Needs the Pinocchio peer.
#include <filesystem>
#include <fmt/core.h>
#include <memory>

#include "output/build_info.hpp"
#include "cmtm/core/error.hpp"
#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "output/progress.hpp"
#include "registration.hpp"
#include "reports/robots.hpp"
#include "options/validators.hpp"

namespace cmtm::cli {

int runRobots(const RobotsOptions& o) {
  checkOutputsBeforeWork({{}, {o.out}});
  OutputBatch files;
  const RobotsTable table = robotsTable(o.dir, o.out, o.min_time, o.repetitions, files);
  files.commit();
  fmt::print("{}", table.markdown);
  return kExitSuccess;
}

void registerRobotsCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RobotsOptions>();
  o->dir = peer::exampleRobotDataDir();
  CLI::App* cmd = app.add_subcommand("robots", "Real robots from example-robot-data: our RNEA, CMTM and DGC next to "
                                               "Pinocchio's rnea and computeRNEADerivatives (needs the peer)");
  cmd->add_option("--dir", o->dir, "example-robot-data robots directory")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "output directory (robots.md, robots.csv, robots.json)")->capture_default_str();
  cmd->add_option("--min-time", o->min_time, "minimum seconds per repetition (at most 60)")
      ->capture_default_str()
      ->check(seconds(60));
  cmd->add_option("--repetitions", o->repetitions, "repetitions per benchmark")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->callback([o, &exit_code] { exit_code = runRobots(*o); });
}

}  // namespace cmtm::cli
