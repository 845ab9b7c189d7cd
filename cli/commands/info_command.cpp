// cmtm-bench info MODEL: links, joints, sizes and mass of a model; --json writes the JSON model with a summary.
#include <fmt/core.h>
#include <memory>

#include "cmtm/io/json_model.hpp"
#include "commands/commands.hpp"
#include "output/exit_codes.hpp"
#include "options/model_options.hpp"
#include "output/output_file.hpp"
#include "options/validators.hpp"

namespace cmtm::cli {
namespace {


std::string infoText(const Model& m) {
  std::string s = fmt::format("model {}: {} links, {} frames, nq = {}, nv = {}, total mass {:.4g} kg, gravity [{} {} {}]\n",
                              m.name(), m.numLinks(), m.frames().size(), m.nq(), m.nv(), m.totalMass(),
                              m.gravity().x(), m.gravity().y(), m.gravity().z());
  s += fmt::format("{:>4}  {:<20} {:<20} {:<22} {:<10} {:<12} {:>4} {:>3} {:>4} {:>3} {:>9}\n", "#", "link", "parent",
                   "joint", "type", "param", "q_ix", "nq", "v_ix", "nv", "mass [kg]");
  for (int i = 0; i < m.numLinks(); ++i) {
    const Link& L = m.link(i);
    const bool multi = L.type == JointType::Spherical || L.type == JointType::Free;
    s += fmt::format("{:>4}  {:<20} {:<20} {:<22} {:<10} {:<12} {:>4} {:>3} {:>4} {:>3} {:>9.4g}\n", i, L.name,
                     L.parent >= 0 ? m.link(L.parent).name : "(world)", L.joint_name, toString(L.type),
                     multi ? toString(L.param) : "-", L.q_index, L.nq, L.v_index, L.nv, L.inertia.mass);
  }
  if (!m.frames().empty()) {
    s += "frames:\n";
    for (const Frame& f : m.frames())
      s += fmt::format("      {:<20} on {:<20} at [{:.4g} {:.4g} {:.4g}]\n", f.name, m.link(f.link).name, f.offset.p.x(),
                       f.offset.p.y(), f.offset.p.z());
  }
  return s;
}

}  // namespace

int runInfo(const InfoOptions& o) {
  const Model model = loadSelectedModel(o.model);
  if (o.json) writeOutput(o.out, modelSummaryJson(model), 2);
  else writeOutput(o.out, infoText(model));
  return kExitSuccess;
}

void registerInfoCommand(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Print the links, joints (type, parameterization, q/v offsets), nq, nv "
                                             "and total mass of a model");
  addModelOptions(*cmd, opts->model, true, "--seed");
  cmd->add_flag("--json", opts->json, "write the equivalent JSON model with a summary (nq, nv, joint table)");
  cmd->add_option("-o,--out", opts->out, "output file ('-' = standard output)")->capture_default_str()->check(nonEmpty());
  cmd->callback([opts, &exit_code] { exit_code = runInfo(*opts); });
}

}  // namespace cmtm::cli
