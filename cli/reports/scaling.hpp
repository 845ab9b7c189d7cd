// The scaling study of the paper's Figs. 3-5 and our Figs. 6-7: every method of the registry (methods/method_registry.hpp) that is
// part of a figure, at every N, timed side by side in one run (reports/benchmark_timing.hpp), each method's error
// against its reference at each N, and log-log slopes (reports/slope_fit.hpp).
//   Fig. 3  Jacobian of the first joint's torque w.r.t. (q, dq, ddq), against cmtm-row
//   Fig. 4  gradient of 1/2 tau_1^2, against dgc
//   Fig. 5  gradient of 1/2 |tau|^2, against dgc
//   Fig. 6  derivatives of forward dynamics at tau = RNEA(state), against cmtm-fd-row
//   Fig. 7  one simulation step's Jacobians [A | B] under the same torques, against cmtm-step
// `cmtm-bench methods` lists which methods each figure has in this build.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "output/output_file.hpp"
#include "peer.hpp"

namespace cmtm::cli {

struct ScaleConfig {
  std::vector<int> figures = {3, 4, 5, 6, 7};
  std::string model;                        // empty: serial:N for every N; otherwise this model as a single point
  bool floating_base = false;               // with `model`: add a free-floating base
  std::vector<int> sizes = {5, 10, 20, 40, 80, 160};
  std::vector<std::string> methods;         // empty: every method of each figure
  bool require_methods = false;             // a listed method that can run on no model is an error (scale's)
  int repetitions = 3;
  double min_time = 0.05;                   // seconds per repetition
  std::uint64_t model_seed = 1, state_seed = 7;
  int fit_min_n = 0, fit_max_n = 1 << 30;   // N range of the slope fits
  bool fit_on_min = false;                  // fit the fastest repetition (least disturbed by other load) not the median
};

struct ScaleRow {
  int figure = 0;
  std::string method, model;
  int n = 0;  // degrees of freedom
  double median_ns = 0, min_ns = 0, max_ns = 0, stddev_ns = 0;
  long long iterations = 0;
  int repetitions = 0;
  double max_rel_err = -1;  // against cmtm-row (Fig. 3) or dgc (Figs. 4-5); -1: not applicable
};

struct SlopeFit {
  int figure = 0;
  std::string method;
  double slope = 0, r2 = 0;
  int expected_order = 0;  // the paper's complexity order
  int points = 0;
};

// What opening a peer's session cost on one model (code generation and compilation; peer/peer.hpp), per function.
struct PeerSetup {
  std::string model, peer;
  int n = 0;
  std::vector<peer::PeerSetupCost> costs;
};

struct ScaleResult {
  std::vector<ScaleRow> rows;
  std::vector<PeerSetup> peer_setups;  // the peers that generated code, per model
  std::vector<SlopeFit> fits;
  std::string benchmark_json;  // Google Benchmark's own JSON output of the run
  std::vector<std::string> notes;
  std::uint64_t model_seed = 0, state_seed = 0;
  int repetitions = 0;
  double min_time = 0;
};

// Measures every (figure, method, N) of `config` side by side in one run (after checking each method's result
// against the figure's reference method outside the timed loop).
ScaleResult measureScaling(const ScaleConfig& config);
// The configuration of the scale command's options (validated: cmtm::Error naming the option).
ScaleConfig scaleConfig(const std::string& figure, const std::string& model, const std::string& sizes,
                        const std::vector<std::string>& method_names, int repetitions, double min_time, bool quick);
// Writes scale.json (Google Benchmark's JSON), scale.csv, summary.md, methods.json (the registry entries of the
// methods measured: labels and styles for the plots) and codegen.csv (what generating code cost) into dir.
void writeScaleOutputs(OutputBatch& files, const std::string& dir, const ScaleResult& r, const std::string& command_line);

// Parses "5,10,20" or "A:B:xK" (geometric from A to B with factor K).
std::vector<int> parseSizes(const std::string& text);

std::string scaleCsv(const ScaleResult& r);
// model,n,peer,function,generate_s,compile_s,cached,code_bytes,refusal: one line per generated function.
std::string codegenCsv(const ScaleResult& r);
std::string scaleTable(const ScaleResult& r);  // plain text for the terminal and summary.md
const ScaleRow* findRow(const ScaleResult& r, int figure, const std::string& method, int n);

}  // namespace cmtm::cli
