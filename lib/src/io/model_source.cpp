#include "cmtm/io/model_source.hpp"

#include <filesystem>
#include <sstream>

#include "cmtm/core/error.hpp"
#include "cmtm/multibody/generators.hpp"
#include "cmtm/io/json_model.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/io/urdf_loader.hpp"

namespace cmtm {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) parts.push_back(item);
  return parts;
}

int parseCount(const std::string& spec, const std::string& text) {
  const std::optional<long> n = parseInteger(text);
  constexpr long kMaxLinks = 1000000;
  if (!n || *n < 1) throw Error("model '" + spec + "': '" + text + "' is not a positive number of links");
  if (*n > kMaxLinks)
    throw Error("model '" + spec + "': " + text + " links; at most " + std::to_string(kMaxLinks) + " are generated");
  return static_cast<int>(*n);
}

Model generate(const std::string& spec, std::uint64_t seed) {
  std::vector<std::string> parts = split(spec, ':');
  Parameterization param = Parameterization::Coordinates;
  if (parts.size() > 1) {
    if (const auto p = parseParameterization(parts.back())) {
      param = *p;
      parts.pop_back();
    }
  }
  const std::string& kind = parts[0];
  const bool sized = kind == "serial" || kind == "spherical" || kind == "tree";
  if (sized && parts.size() != 2) throw Error("model '" + spec + "': expected " + kind + ":N");
  if (kind == "humanoid" && parts.size() != 1) throw Error("model '" + spec + "': expected humanoid[:coord|:tangent]");
  if (kind == "serial") return makeSerialArm(parseCount(spec, parts[1]), seed);
  if (kind == "spherical") return makeSphericalArm(parseCount(spec, parts[1]), seed, param);
  if (kind == "tree") return makeRandomTree(parseCount(spec, parts[1]), seed, param);
  if (kind == "humanoid") return makeHumanoid(seed, param);
  std::error_code ec;
  if (std::filesystem::is_directory(spec, ec))
    throw Error(spec + ": is a directory, expected " + std::string(modelSpecHelp()));
  throw Error("unknown model '" + spec + "': " + modelSpecHelp());
}

}  // namespace

const char* modelSpecHelp() {
  return "a URDF file (*.urdf), a JSON model (*.json), or a generator: serial:N, spherical:N, humanoid, tree:N "
         "(append :tangent for quaternion spherical/free joints; default :coord)";
}

namespace {

Model loadBySpec(const std::string& spec, const ModelOptions& options, std::vector<std::string>* warnings) {
  if (endsWith(spec, ".urdf") || endsWith(spec, ".xml")) {
    UrdfOptions u;
    u.floating_base = options.floating_base;
    return loadUrdf(spec, u, warnings);
  }
  Model model = endsWith(spec, ".json") ? loadJsonModel(spec) : generate(spec, options.seed);
  return options.floating_base ? withFloatingBase(model) : model;
}

}  // namespace

Model loadModel(const std::string& spec, const ModelOptions& options, std::vector<std::string>* warnings) {
  if (spec.empty()) throw Error("empty model name: expected " + std::string(modelSpecHelp()));
  Model model = loadBySpec(spec, options, warnings);
  if (warnings)
    for (int i = 0; i < model.numLinks(); ++i)
      if (const std::string w = inertiaConsistencyWarning(model.link(i).inertia); !w.empty())
        warnings->push_back("link '" + model.link(i).name + "': " + w);
  return model;
}

}  // namespace cmtm
