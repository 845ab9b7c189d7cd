#include "cmtm/motion/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "io/json_read.hpp"
#include "motion/scenario_json.hpp"
#include "cmtm/io/model_source.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

// Bounds on the sizes a scenario may ask for (a typo such as a sample period of 1e-12 s must be an error, not a
// run that never ends or an integer overflow).
constexpr int kMaxSamples = 1000000;
constexpr int kMaxControlPoints = 100000;
constexpr int kMaxIterations = 10000000;

using nlohmann::json;
namespace jr = json_read;

double positive(const json& j, const std::string& key, const std::string& path) {
  return jr::numberAtLeast(jr::require(j, key, path), path + "." + key, 0.0, true);
}

Shape readShape(const json& j, const std::string& path) {
  Shape s;
  const std::string type = jr::string(jr::require(j, "type", path), path + ".type");
  const auto vec = [&](const char* key) { return jr::vec3(jr::require(j, key, path), path + "." + key); };
  if (type == "sphere") {
    jr::checkKeys(j, path, {"type", "center", "radius"});
    s.kind = ShapeKind::Sphere;
    s.center = vec("center");
    s.radius = positive(j, "radius", path);
  } else if (type == "capsule") {
    jr::checkKeys(j, path, {"type", "from", "to", "radius"});
    s.kind = ShapeKind::Capsule;
    s.a = vec("from"), s.b = vec("to");
    s.radius = positive(j, "radius", path);
  } else if (type == "box") {
    jr::checkKeys(j, path, {"type", "center", "half_extents", "rpy"});
    s.kind = ShapeKind::Box;
    s.center = vec("center");
    s.half_extents = vec("half_extents");
    if (!(s.half_extents.minCoeff() > 0)) throw Error(path + ".half_extents: every half extent must be > 0");
    if (j.contains("rpy")) s.rotation = rotationFromRpy(vec("rpy"));
  } else {
    throw Error(path + ".type: unknown shape '" + type + "' (expected sphere, capsule or box)");
  }
  return s;
}

ViaPoint readPoint(const json& j, const std::string& path, bool timed) {
  if (timed)
    jr::checkKeys(j, path, {"time", "position", "tolerance"});
  else
    jr::checkKeys(j, path, {"position", "tolerance"});
  ViaPoint v;
  if (timed) v.time = jr::number(jr::require(j, "time", path), path + ".time");
  v.position = jr::vec3(jr::require(j, "position", path), path + ".position");
  if (j.contains("tolerance")) v.tolerance = positive(j, "tolerance", path);
  return v;
}

VectorXd readConfiguration(const json& j, const std::string& path, const Model& model) {
  const VectorXd q = jr::vector(j, path);
  if (q.size() != model.nq())
    throw Error(path + ": expected " + std::to_string(model.nq()) + " joint coordinates, got " + std::to_string(q.size()));
  return q;
}

void readPenalty(const json& j, const std::string& path, PenaltySettings& p) {
  jr::checkKeys(j, path, {"effort", "smoothness", "torque_limit", "clearance", "via", "torque_margin",
                          "clearance_margin", "via_margin"});
  const auto get = [&](const char* key, double& out, bool fraction) {
    if (!j.contains(key)) return;
    out = jr::numberAtLeast(j.at(key), path + "." + key, 0.0, false);
    if (fraction && out >= 1) throw Error(path + "." + key + ": must be < 1");
  };
  get("effort", p.effort, false);
  get("smoothness", p.smoothness, false);
  get("torque_limit", p.torque_limit, false);
  get("clearance", p.clearance, false);
  get("via", p.via, false);
  get("torque_margin", p.torque_margin, true);
  get("clearance_margin", p.clearance_margin, false);
  get("via_margin", p.via_margin, true);
}

}  // namespace

void optimizerSettingsFromJson(const json& j, const std::string& path, OptimizerSettings& o) {
  jr::checkKeys(j, path, {"max_iterations", "iterations_per_round", "penalty_rounds", "geometry_first", "penalty_growth", "function_tolerance",
                          "gradient_tolerance"});
  if (j.contains("max_iterations"))
    o.max_iterations = jr::integerIn(j.at("max_iterations"), path + ".max_iterations", 1, kMaxIterations);
  if (j.contains("iterations_per_round"))
    o.iterations_per_round = jr::integerIn(j.at("iterations_per_round"), path + ".iterations_per_round", 1, kMaxIterations);
  if (j.contains("penalty_rounds")) o.penalty_rounds = jr::integerIn(j.at("penalty_rounds"), path + ".penalty_rounds", 1, 1000);
  if (j.contains("penalty_growth")) o.penalty_growth = jr::numberAtLeast(j.at("penalty_growth"), path + ".penalty_growth", 1.0, false);
  if (j.contains("geometry_first")) {
    if (!j.at("geometry_first").is_boolean()) throw Error(path + ".geometry_first: expected true or false");
    o.geometry_first = j.at("geometry_first").get<bool>();
  }
  if (j.contains("function_tolerance")) o.function_tolerance = positive(j, "function_tolerance", path);
  if (j.contains("gradient_tolerance")) o.gradient_tolerance = positive(j, "gradient_tolerance", path);
}

Model loadScenarioModel(const std::string& model_spec, const std::string& base_directory) {
  std::string spec = model_spec;
  const std::string ext = std::filesystem::path(spec).extension().string();
  const bool file = ext == ".urdf" || ext == ".xml" || ext == ".json";  // else a generator name ("humanoid")
  if (file && std::filesystem::path(spec).is_relative())
    spec = (std::filesystem::path(base_directory) / spec).string();
  try {
    return loadModel(spec);
  } catch (const Error& e) {
    rethrowWithContext("model", e);
  }
}

namespace {

// The robot, relative to the scenario file unless it is a generator name ("spherical:5"), and its end effector.
void readRobot(const json& j, const std::string& base_directory, Scenario& s) {
  s.model_spec = jr::string(jr::require(j, "model", "scenario"), "model");
  s.model = loadScenarioModel(s.model_spec, base_directory);
  if (s.model.nq() != s.model.nv())
    throw Error("model: '" + s.model.name() + "' has quaternion joints; trajectories spline rotation vectors (coordinates)");
  const std::string ee = jr::string(jr::require(j, "end_effector", "scenario"), "end_effector");
  try {
    s.end_effector = s.model.frame(ee);
  } catch (const Error& e) {
    rethrowWithContext("end_effector", e);
  }
}

// Horizon, sampling, spline size, the start configuration, via points and the target.
void readTiming(const json& j, Scenario& s) {
  const Model& m = s.model;
  if (j.contains("horizon")) s.horizon = jr::numberIn(j.at("horizon"), "horizon", kMinHorizon, kMaxHorizon, "s");
  if (j.contains("sample_period")) s.sample_period = positive(j, "sample_period", "scenario");
  if (s.sample_period > s.horizon) throw Error("sample_period: longer than the horizon");
  // The sample count is an int, and every evaluation visits every sample: bound it before anything is sized.
  if (s.horizon / s.sample_period > kMaxSamples)
    throw Error("sample_period: " + formatNumber(s.horizon / s.sample_period) + " samples over the horizon; at most " +
                std::to_string(kMaxSamples));
  if (j.contains("control_points")) {
    const json& cp = j.at("control_points");
    if (cp.is_number_integer() && !cp.is_number_unsigned() && cp.get<long>() < 6)
      throw Error("control_points: need at least 6 (3 held at the start, 3 at the end)");
    s.control_points = jr::integerIn(cp, "control_points", 6, kMaxControlPoints);
  }
  s.start = readConfiguration(jr::require(j, "start", "scenario"), "start", m);
  if (j.contains("via_points")) {
    const json& v = j.at("via_points");
    if (!v.is_array()) throw Error("via_points: expected an array");
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string path = "via_points[" + std::to_string(i) + "]";
      s.via_points.push_back(readPoint(v[i], path, true));
      const double t = s.via_points.back().time;
      if (!(t > 0 && t < s.horizon)) throw Error(path + ".time: must lie inside (0, horizon)");
    }
  }
  s.target = readPoint(jr::require(j, "target", "scenario"), "target", false);
  s.target.time = s.horizon;
}

}  // namespace

std::vector<LinkCapsule> capsulesFromModel(const Model& model, double r) {
  std::vector<LinkCapsule> out;
  for (int j = 0; j < model.numLinks(); ++j) {
    const Link& L = model.link(j);
    std::vector<Vector3d> ends;
    for (int c : L.children) ends.push_back(model.link(c).offset.p);
    if (L.children.empty())
      for (const Frame& f : model.frames())
        if (f.link == j) ends.push_back(f.offset.p);
    for (const Vector3d& e : ends)
      if (e.norm() > 1e-9) out.push_back(LinkCapsule{j, Vector3d::Zero(), e, r});
  }
  return out;
}

VectorXd torqueLimitsFromJson(const json& j, const Model& m) {
  VectorXd limit = VectorXd::Constant(m.nv(), std::numeric_limits<double>::infinity());
  if (!j.contains("torque_limits")) return limit;
  const json& tl = j.at("torque_limits");
  jr::checkKeys(tl, "torque_limits", {"default", "joints"});
  if (tl.contains("default")) {
    const json& d = tl.at("default");
    if (d.is_string() && d.get<std::string>() == "model") {  // the efforts of the model file (URDF <limit effort>)
      for (const Link& L : m.links())
        if (L.nv == 1) limit[L.v_index] = L.limits.effort;
    } else if (d.is_string()) {
      throw Error("torque_limits.default: expected a number or \"model\" (the model file's effort limits)");
    } else {
      limit.setConstant(jr::numberAtLeast(d, "torque_limits.default", 0.0, true));
    }
  }
  if (!tl.contains("joints")) return limit;
  if (!tl.at("joints").is_object()) throw Error("torque_limits.joints: expected an object {joint: limit}");
  for (const auto& item : tl.at("joints").items()) {
    const std::string path = "torque_limits.joints." + item.key();
    const int link = m.findJoint(item.key());
    if (link < 0 || m.link(link).nv == 0) throw Error(path + ": no moving joint with this name");
    limit.segment(m.link(link).v_index, m.link(link).nv).setConstant(jr::numberAtLeast(item.value(), path, 0.0, true));
  }
  return limit;
}

namespace {

// Link capsules, the clearance margin and the obstacles.
void readGeometry(const json& j, Scenario& s) {
  const double radius = j.contains("link_radius") ? positive(j, "link_radius", "scenario") : 0.03;
  s.capsules = capsulesFromModel(s.model, radius);
  if (j.contains("clearance")) s.clearance = jr::numberAtLeast(j.at("clearance"), "clearance", 0.0, false);
  if (!j.contains("obstacles")) return;
  const json& obs = j.at("obstacles");
  if (!obs.is_array()) throw Error("obstacles: expected an array");
  for (size_t i = 0; i < obs.size(); ++i) {
    const std::string path = "obstacles[" + std::to_string(i) + "]";
    jr::checkKeys(obs[i], path, {"name", "shapes"});
    Obstacle o;
    o.name = obs[i].contains("name") ? jr::string(obs[i].at("name"), path + ".name") : "obstacle" + std::to_string(i);
    const json& shapes = jr::require(obs[i], "shapes", path);
    if (!shapes.is_array() || shapes.empty()) throw Error(path + ".shapes: expected a non-empty array");
    for (size_t k = 0; k < shapes.size(); ++k)
      o.shapes.push_back(readShape(shapes[k], path + ".shapes[" + std::to_string(k) + "]"));
    s.obstacles.push_back(std::move(o));
  }
}

// "ik", "rest" or keyframes [{time, q}] with increasing times inside (0, horizon].
void readInitialGuess(const json& g, Scenario& s) {
  if (g == "rest" || g == "ik")
    s.initial_guess_kind = g == "rest" ? Scenario::InitialGuess::Rest : Scenario::InitialGuess::Ik;
  else if (!g.is_array())
    throw Error("initial_guess: expected \"ik\", \"rest\" or an array of {time, q}");
  else
    s.initial_guess_kind = Scenario::InitialGuess::Keyframes;
  double last = 0.0;
  for (size_t i = 0; g.is_array() && i < g.size(); ++i) {
    const std::string path = "initial_guess[" + std::to_string(i) + "]";
    jr::checkKeys(g[i], path, {"time", "q"});
    const double t = jr::number(jr::require(g[i], "time", path), path + ".time");
    if (!(t > last && t <= s.horizon)) throw Error(path + ".time: keyframe times must increase inside (0, horizon]");
    last = t;
    s.initial_guess.emplace_back(t, readConfiguration(jr::require(g[i], "q", path), path + ".q", s.model));
  }
}

}  // namespace

Scenario scenarioFromJson(const json& j, const std::string& source, const std::string& base_directory) {
  try {
    if (j.is_object() && j.contains("format") && j.at("format") != "cmtm-scenario")
      throw Error("format: expected \"cmtm-scenario\"" +
                  std::string(j.at("format") == "cmtm-identification" ? " (an identification scenario: cmtm-bench identify)" : ""));
    jr::checkKeys(j, "scenario", {"format", "version", "name", "description", "model", "end_effector", "horizon",
                                  "sample_period", "control_points", "start", "via_points", "target",
                                  "torque_limits", "link_radius", "clearance", "obstacles", "initial_guess",
                                  "penalty", "optimizer"});
    if (j.contains("format") && j.at("format") != "cmtm-scenario") throw Error("format: expected \"cmtm-scenario\"");
    if (j.contains("version") && j.at("version") != 1) throw Error("version: only version 1 is supported");
    Scenario s;
    s.source = source;
    s.name = j.contains("name") ? jr::string(j.at("name"), "name") : std::filesystem::path(source).stem().string();
    if (j.contains("description")) s.description = jr::string(j.at("description"), "description");
    readRobot(j, base_directory, s);
    readTiming(j, s);
    s.torque_limit = torqueLimitsFromJson(j, s.model);
    readGeometry(j, s);
    if (j.contains("initial_guess")) readInitialGuess(j.at("initial_guess"), s);
    if (j.contains("penalty")) readPenalty(j.at("penalty"), "penalty", s.penalty);
    if (j.contains("optimizer")) optimizerSettingsFromJson(j.at("optimizer"), "optimizer", s.optimizer);
    return s;
  } catch (const Error& e) {
    rethrowWithContext(source, e);
  } catch (const nlohmann::json::exception& e) {
    jr::rethrowJsonError(source, e);
  }
}

Scenario scenarioFromText(const std::string& json_text, const std::string& source, const std::string& base_directory) {
  return scenarioFromJson(json_read::parseText(json_text, source), source, base_directory);
}

Scenario loadScenario(const std::string& file) {
  return scenarioFromJson(json_read::parseFile(file, "scenario"), file,
                          std::filesystem::path(file).parent_path().string());
}

std::string scenarioGeometryJson(const Scenario& s) {
  const auto v3 = [](const Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json obstacles = json::array();
  for (const Obstacle& o : s.obstacles) {
    json shapes = json::array();
    for (const Shape& sh : o.shapes) {
      if (sh.kind == ShapeKind::Sphere)
        shapes.push_back({{"type", "sphere"}, {"center", v3(sh.center)}, {"radius", sh.radius}});
      else if (sh.kind == ShapeKind::Capsule)
        shapes.push_back({{"type", "capsule"}, {"from", v3(sh.a)}, {"to", v3(sh.b)}, {"radius", sh.radius}});
      else
        shapes.push_back({{"type", "box"},
                          {"center", v3(sh.center)},
                          {"half_extents", v3(sh.half_extents)},
                          {"rotation", {v3(sh.rotation.row(0).transpose()), v3(sh.rotation.row(1).transpose()), v3(sh.rotation.row(2).transpose())}}});
    }
    obstacles.push_back({{"name", o.name}, {"shapes", shapes}});
  }
  json via = json::array();
  for (const ViaPoint& v : s.via_points)
    via.push_back({{"time", v.time}, {"position", v3(v.position)}, {"tolerance", v.tolerance}});
  json limits = json::array();
  for (int i = 0; i < s.torque_limit.size(); ++i)
    limits.push_back(std::isfinite(s.torque_limit[i]) ? json(s.torque_limit[i]) : json(nullptr));
  return json{{"obstacles", obstacles},
              {"via_points", via},
              {"target", {{"time", s.target.time}, {"position", v3(s.target.position)}, {"tolerance", s.target.tolerance}}},
              {"torque_limits", limits},
              {"link_radius", s.capsules.empty() ? 0.0 : s.capsules.front().radius},
              {"clearance", s.clearance}}
      .dump();
}

}  // namespace cmtm
