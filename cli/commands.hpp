// Each subcommand registers itself on the application; its callback runs the command and stores the exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "cmtm/gradient/cost.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm::cli {

void registerInfoCommand(CLI::App& app, int& exit_code);
void registerEvalCommand(CLI::App& app, int& exit_code);
void registerValidateCommand(CLI::App& app, int& exit_code);
void registerGradCommand(CLI::App& app, int& exit_code);
void registerScaleCommand(CLI::App& app, int& exit_code);
void registerReportCommand(CLI::App& app, int& exit_code);
void registerCheckCommand(CLI::App& app, int& exit_code);
void registerRobotsCommand(CLI::App& app, int& exit_code);
void registerOptimizeCommand(CLI::App& app, int& exit_code);
// The real-robot table (robots.md/csv/json into `out`); returns its markdown rows. Needs the Pinocchio peer.
std::string robotsTable(const std::string& dir, const std::string& out, double min_time, int repetitions);

// Gradient of `cost` by method dgc, jacobian, fd or autodiff (shared by grad and validate).
double costGradient(const Model& model, const State& state, const Cost& cost, const std::string& method,
                    VectorXd& gradient, double fd_step = 1e-6);

// Pinocchio's computeRNEADerivatives for the torque and torque-row quantities (Error without the peer).
JacobianResult pinocchioJacobian(const Model& model, const State& state, const Quantity& q);

struct ScaleResult;
// Writes scale.json, scale.csv and summary.md into dir.
void writeScaleOutputs(const std::string& dir, const ScaleResult& r, const std::string& command_line);

}  // namespace cmtm::cli
