// Each subcommand registers itself on the application; its callback runs the command and stores the exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace cmtm::cli {

void registerInfoCommand(CLI::App& app, int& exit_code);
void registerEvalCommand(CLI::App& app, int& exit_code);
void registerValidateCommand(CLI::App& app, int& exit_code);

}  // namespace cmtm::cli
