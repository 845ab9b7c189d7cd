// cmtm-bench codegen --model M --out DIR: the CMTM code generator's C sources for one model (one file per function,
// lib/include/cmtm/codegen/cmtm_codegen.hpp), the header of their C ABI, and codegen.json (sizes, operation counts,
// the generator's version); with --compile also compiled as the cmtm-gen-* methods compile them, with the times.
#include <fmt/core.h>

#include <memory>
#include <sstream>

#include "bench_case.hpp"
#include "cmtm/codegen/cmtm_codegen.hpp"
#include "cmtm/core/error.hpp"
#include "commands/commands.hpp"
#include "generated_cmtm.hpp"
#include "options/validators.hpp"
#include "output/build_info.hpp"
#include "output/exit_codes.hpp"
#include "output/output_file.hpp"
#include "output/setup_cost_json.hpp"

namespace cmtm::cli {
namespace {

std::vector<CodegenFunction> selectedFunctions(const std::string& list) {
  std::vector<CodegenFunction> out;
  std::string valid;
  for (int k = 0; k < kCodegenFunctions; ++k) valid += std::string(k ? ", " : "") + toString(static_cast<CodegenFunction>(k));
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    bool found = false;
    for (int k = 0; k < kCodegenFunctions; ++k)
      if (name == toString(static_cast<CodegenFunction>(k))) {
        out.push_back(static_cast<CodegenFunction>(k));
        found = true;
      }
    if (!found) throw Error("--functions: unknown function '" + name + "' (valid: " + valid + ")");
  }
  if (out.empty()) throw Error("--functions: empty list (valid: " + valid + ")");
  return out;
}

// The C prototypes of the ABI, with the model's sizes.
std::string abiHeader(const Model& m, int row_link, const std::vector<CodegenFunction>& fs) {
  std::string s = fmt::format(
      "/* CMTM code generated for model '{}' by cmtm-bench codegen ({}). The C ABI of\n"
      "   lib/include/cmtm/codegen/cmtm_codegen.hpp: arrays of doubles, q in the model's q order (nq), velocities\n"
      "   and gradients in its v order (nv), Jacobians column-major with columns [d/dq | d/ddq | d/dddq]. */\n"
      "#ifndef CMTM_GEN_H\n#define CMTM_GEN_H\n#define CMTM_GEN_ABI {}\n#define CMTM_GEN_NQ {}\n#define CMTM_GEN_NV {}\n"
      "#define CMTM_GEN_ROW_NV {}  /* rows of cmtm_gen_row: joint '{}' */\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n"
      "int cmtm_gen_abi(void);\n",
      m.name(), peer::GeneratedCmtm::generatorVersion(), kCmtmCodegenAbi, m.nq(), m.nv(), m.link(row_link).nv,
      m.link(row_link).joint_name);
  for (CodegenFunction f : fs) {
    const std::string x = "const double* q, const double* dq, const double* ddq";
    switch (f) {
      case CodegenFunction::Rnea: s += "void cmtm_gen_rnea(" + x + ", double* tau);\n"; break;
      case CodegenFunction::Row: s += "void cmtm_gen_row(" + x + ", double* row);\n"; break;
      case CodegenFunction::GradientAll: s += "double cmtm_gen_gradient_all(" + x + ", double* grad);\n"; break;
      case CodegenFunction::GradientOne: s += "double cmtm_gen_gradient_one(" + x + ", double* grad);\n"; break;
      case CodegenFunction::TorqueVjp:
        s += "void cmtm_gen_torque_vjp(" + x + ", const double* lambda, double* grad);\n";
        break;
      case CodegenFunction::Full: s += "void cmtm_gen_full(" + x + ", double* jac);\n"; break;
      case CodegenFunction::PosesTorques:
        s += "void cmtm_gen_poses_torques(" + x + ", double* tau, double* poses);  /* poses: 12 per link */\n";
        break;
      case CodegenFunction::SeedVjp:
        s += "void cmtm_gen_seed_vjp(" + x + ", const double* lambda, const double* gx, double* grad);  /* gx: 6 per link */\n";
        break;
      case CodegenFunction::JetSeedVjp:
        s += "void cmtm_gen_jet_seed_vjp(" + x +
             ", const double* lambda, const double* gx, const double* gv, const double* ga, const double* gw, "
             "double* grad);  /* gx, gv, ga: 6 per link; gw: 6 */\n";
        break;
    }
  }
  s += "#ifdef __cplusplus\n}\n#endif\n#endif\n";
  return s;
}

}  // namespace

int runCodegen(const CodegenOptions& o) {
  const std::vector<CodegenFunction> fs = selectedFunctions(o.functions);
  checkOutputsBeforeWork({{}, {o.out}});
  const Model model = loadSelectedModel(o.model);
  int row_link = methods::figureLink(model);
  if (!o.row_joint.empty()) {
    row_link = model.findJoint(o.row_joint);
    if (row_link < 0 || model.link(row_link).nv == 0)
      throw Error("--row-joint: '" + o.row_joint + "' is not a moving joint of " + model.name());
  }
  if (row_link < 0) throw Error("codegen: " + model.name() + " has no moving joint");
  nlohmann::json summary = {{"model", model.name()}, {"nq", model.nq()}, {"nv", model.nv()},
                            {"row_joint", model.link(row_link).joint_name}, {"abi", kCmtmCodegenAbi},
                            {"generator", peer::GeneratedCmtm::generatorVersion()}, {"build", buildInfoJson()}};
  OutputBatch batch;
  for (CodegenFunction f : fs) {
    const GeneratedFunction g = generateCmtmFunction(model, f, row_link);
    const std::string file = codegenSymbol(f) + ".c";
    batch.add(o.out + "/" + file, g.source);
    summary["functions"].push_back({{"function", toString(f)}, {"symbol", codegenSymbol(f)}, {"file", file},
                                    {"operations", g.operations}, {"bytes", g.source.size()}});
    if (!o.quiet) fmt::print(stderr, "codegen: {:<13} {:>9} operations {:>10} bytes\n", toString(f), g.operations, g.source.size());
  }
  batch.add(o.out + "/cmtm_gen.h", abiHeader(model, row_link, fs));
  if (o.compile) {
    peer::GeneratedCmtm compiled(model, row_link, peer::compileSettings(), fs);
    for (const peer::PeerSetupCost& c : compiled.setupCosts()) {
      summary["compiled"].push_back(setupCostJson(c));
      if (!o.quiet)
        fmt::print(stderr, "codegen: compiled {:<13} generate {:.2f} s, compile {:.2f} s{}{}\n", c.function, c.generate_s,
                   c.compile_s, c.cached ? " (cache)" : "", c.refusal.empty() ? "" : ": " + c.refusal);
    }
  }
  batch.add(o.out + "/codegen.json", summary, 1);
  batch.commit();
  return kExitSuccess;
}

void registerCodegenCommand(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<CodegenOptions>();
  CLI::App* cmd = app.add_subcommand(
      "codegen", "Write the CMTM code generated for one model: C99 per function (rnea, row, gradient-all, gradient-one, "
                 "torque-vjp, full, poses-torques, seed-vjp) with the model's constants folded, the ABI header cmtm_gen.h and codegen.json");
  addModelOptions(*cmd, opts->model, false, "--seed");
  cmd->add_option("-o,--out", opts->out, "output directory")->required()->check(nonEmpty());
  cmd->add_option("--functions", opts->functions, "comma-separated functions to generate")->capture_default_str();
  cmd->add_option("--row-joint", opts->row_joint,
                  "joint of cmtm_gen_row and cmtm_gen_gradient_one (default: the figures' joint, the first 1-DOF one)");
  cmd->add_flag("--compile", opts->compile,
                "also compile the selected functions as the cmtm-gen-* methods do (cached; CMTM_CODEGEN_CC, _FLAGS, _BUDGET) "
                "and record generation and compile times in codegen.json");
  cmd->add_flag("-q,--quiet", opts->quiet, "no per-function lines on standard error");
  cmd->callback([opts, &exit_code] { exit_code = runCodegen(*opts); });
}

}  // namespace cmtm::cli
