// The subcommands of cmtm-bench: each is an options struct, runX(const XOptions&) that does the work and returns
// the exit code, and a thin registerXCommand that declares the options on the CLI11 application.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "options/model_options.hpp"
#include "options/state_options.hpp"
#include "reports/validation.hpp"

#include "cmtm/gradient/cost.hpp"
#include "cmtm/derivatives/quantity.hpp"
#include "cmtm/multibody/state.hpp"

namespace cmtm::cli {

// cmtm-bench check: the CI gate (validation and the scaling ratios against a baseline).
struct CheckOptions {
  std::string baseline = "results/baseline.json";
  std::string write_baseline;
  bool quick = false;
};

// cmtm-bench eval: one quantity and its Jacobians at one state by one method, as JSON.
struct EvalOptions {
  ModelSelection model;
  StateSelection state;
  std::string states;  // a CSV of many states (one per line: q, dq, ddq), evaluated as one batch
  int threads = 0;     // the batch's workers (0: one per core)
  std::string quantity;
  std::string method = "cmtm";
  double fd_step = 1e-6;
  std::string out = "-";
};

// cmtm-bench grad: the gradient of a cost at one state by one method, as JSON.
struct GradOptions {
  ModelSelection model;
  StateSelection state;
  std::string cost;
  std::string method = "dgc";
  double fd_step = 1e-6;
  bool fd_step_given = false;  // --fd-step on the command line (--hessian's second differences default to 1e-4)
  bool hessian = false;        // --hessian: also the cost's Hessian
  std::string out = "-";
};

// cmtm-bench codegen: the CMTM code generated for one model, written to a directory.
struct CodegenOptions {
  ModelSelection model;
  std::string out;
  std::string functions = "rnea,row,gradient-all,gradient-one,torque-vjp,full,poses-torques,seed-vjp,jet-seed-vjp";
  std::string row_joint;
  bool compile = false;
  bool quiet = false;
};

// cmtm-bench info: the joint table of a model, as text or JSON.
struct InfoOptions {
  ModelSelection model;
  bool json = false;
  std::string out = "-";
};

// cmtm-bench simulate: an optimized motion played in MuJoCo (the simulation check).
struct SimulateOptions {
  std::string scenario, control_points, out;
  double kp = 400.0, kd = 40.0, timestep = 1e-3;  // PD in acceleration units: 20 rad/s, critically damped
  double foot_half_length = 0.1, foot_half_width = 0.05;  // box feet of an identification scenario [m]
  std::string controller = "computed-torque";               // identification scenarios: or joint-pd
};

// cmtm-bench optimize: trajectory optimization of a scenario (paper §6.3).
struct OptimizeOptions {
  std::string scenario;
  std::string gradient = "dgc";
  int max_iterations = -1;
  int threads = 0;  // 0: one per core
  std::string out;
  bool compare = false;
  bool codegen = false;  // the generated route first (--gradient's route when the code cannot be compiled)
  bool quiet = false;
};

// cmtm-bench identify: the §6.4 excitation trajectory for inertial-parameter identification.
struct IdentifyOptions {
  std::string scenario;
  std::string gradient = "dgc";
  std::string regressor;  // empty: the scenario's; "base" or "whole_body"
  int max_iterations = -1;
  int threads = 0;  // 0: one per core
  std::string out;
  bool compare = false;
  bool codegen = false;  // gradients by the model's generated jet-seed-vjp (docs/theory.md §12)
  bool quiet = false;
  int starts = 1;         // initial guesses from seeds seed, seed + 1, ...; the best result is kept
  long long seed = -1;    // the first start's initial-guess seed; -1: the scenario's
  int noise_seeds = 20;   // noise draws of the synthetic identification (median and range)
};

// cmtm-bench report: validation of every model, the scaling figures, the robots table, report.md.
struct ReportOptions {
  std::string out = "results/latest";
  std::string fixtures = "fixtures";
  bool quick = false;
};

// cmtm-bench robots: CMTM next to Pinocchio on example-robot-data robots.
struct RobotsOptions {
  std::string dir;
  std::string out = "results/robots";
  double min_time = 0.05;
  int repetitions = 5;  // interleaved at random: the median of five survives two repetitions hit by a load burst
};

// cmtm-bench scale: the paper's Figs. 3-5 measured with Google Benchmark.
struct ScaleOptions {
  std::string figure = "all";
  std::string model;
  std::string sizes;
  std::vector<std::string> methods;
  int repetitions = 3;
  double min_time = 0.05;
  bool quick = false;
  std::string out = "results/scale";
};

// cmtm-bench validate: every Jacobian and gradient against its references on random states.
struct ValidateOptions {
  ModelSelection model;
  ValidationOptions options;
  std::string json_out, csv_out;
};

// Each runX executes one command with its options and returns the exit code (exit_codes.hpp); bad input
// throws cmtm::Error, which main() turns into exit code 2.
int runCheck(const CheckOptions& options);
int runEval(const EvalOptions& options);
int runGrad(const GradOptions& options);
int runInfo(const InfoOptions& options);
int runOptimize(const OptimizeOptions& options);
int runIdentify(const IdentifyOptions& options);
int runReport(const ReportOptions& options);
int runRobots(const RobotsOptions& options);
int runScale(const ScaleOptions& options);
int runValidate(const ValidateOptions& options);


void registerInfoCommand(CLI::App& app, int& exit_code);
void registerCodegenCommand(CLI::App& app, int& exit_code);
void registerEvalCommand(CLI::App& app, int& exit_code);
void registerValidateCommand(CLI::App& app, int& exit_code);
void registerGradCommand(CLI::App& app, int& exit_code);
void registerScaleCommand(CLI::App& app, int& exit_code);
void registerReportCommand(CLI::App& app, int& exit_code);
void registerCheckCommand(CLI::App& app, int& exit_code);
void registerRobotsCommand(CLI::App& app, int& exit_code);
void registerOptimizeCommand(CLI::App& app, int& exit_code);
void registerSimulateCommand(CLI::App& app, int& exit_code);
void registerIdentifyCommand(CLI::App& app, int& exit_code);
void registerMethodsCommand(CLI::App& app, int& exit_code);


}  // namespace cmtm::cli
