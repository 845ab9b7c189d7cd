#include "cmtm/motion/identification_scenario.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "cmtm/core/error.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/dynamics/reference_dynamics.hpp"
#include "cmtm/motion/geometry.hpp"
#include "io/json_read.hpp"
#include "motion/scenario_json.hpp"

namespace cmtm {
namespace {

using json = nlohmann::json;
namespace jr = json_read;

constexpr int kMaxSamples = 100000;

double positive(const json& j, const std::string& key, const std::string& path) {
  return jr::numberAtLeast(jr::require(j, key, path), path + "." + key, 0.0, true);
}
double nonNegative(const json& j, const std::string& key, const std::string& path) {
  return jr::numberAtLeast(jr::require(j, key, path), path + "." + key, 0.0, false);
}

// World centre of mass at configuration q (reference forward kinematics).
Vector3d centerOfMass(const Model& model, const VectorXd& q) {
  RneaData<double> data(model);
  const VectorXd zero = VectorXd::Zero(model.nv());
  referenceForwardKinematics<double>(model, q, zero, zero, VectorXd(), data);
  Vector3d c = Vector3d::Zero();
  double mass = 0.0;
  for (int j = 0; j < model.numLinks(); ++j) {
    const RigidInertia& in = model.link(j).inertia;
    c += in.mass * (data.oMi[j].R * in.com + data.oMi[j].p);
    mass += in.mass;
  }
  return c / mass;
}

Pose3d framePose(const Model& model, const VectorXd& q, const Frame& f) {
  RneaData<double> data(model);
  const VectorXd zero = VectorXd::Zero(model.nv());
  referenceForwardKinematics<double>(model, q, zero, zero, VectorXd(), data);
  return data.oMi[f.link] * f.offset;
}

int coordinateOf(const Model& model, const std::string& joint, const std::string& path) {
  const int link = model.findJoint(joint);
  if (link < 0 || model.link(link).nv != 1)
    throw Error(path + ": no 1-DOF joint named '" + joint + "' in model '" + model.name() + "'");
  return model.link(link).q_index;
}

// "posture": {"joints": {name: angle}, "balance": {"roll": [a, b], "pitch": [c, d]}}. The named angles, zero
// elsewhere; then, with balance, the stance leg leans (joint a at +theta, b at -theta, so the foot stays parallel
// to the pelvis) until the centre of mass is above the stance sole, by Newton steps; finally the base is moved so
// that the stance sole is at z = 0.
void readPosture(const json& j, IdentificationScenario& s) {
  const std::string path = "posture";
  jr::checkKeys(j, path, {"joints", "balance"});
  const Model& m = s.model;
  s.posture = VectorXd::Zero(m.nq());
  if (j.contains("joints")) {
    const json& joints = j.at("joints");
    if (!joints.is_object()) throw Error(path + ".joints: expected an object of joint angles");
    for (auto it = joints.begin(); it != joints.end(); ++it)
      s.posture[coordinateOf(m, it.key(), path + ".joints." + it.key())] = jr::number(it.value(), path + ".joints." + it.key());
  }
  if (j.contains("balance")) {
    const json& b = j.at("balance");
    jr::checkKeys(b, path + ".balance", {"roll", "pitch"});
    int idx[2][2];
    const char* keys[2] = {"roll", "pitch"};
    for (int a = 0; a < 2; ++a) {
      const json& pair = jr::require(b, keys[a], path + ".balance");
      if (!pair.is_array() || pair.size() != 2) throw Error(path + ".balance." + keys[a] + ": expected two joint names");
      for (int k = 0; k < 2; ++k)
        idx[a][k] = coordinateOf(m, jr::string(pair[k], path + ".balance." + keys[a]), path + ".balance." + keys[a]);
    }
    // Unknowns (roll, pitch); residual: COM minus sole, (y, x) in the world (roll moves y, pitch moves x).
    const auto residual = [&](const Eigen::Vector2d& theta) {
      VectorXd q = s.posture;
      for (int a = 0; a < 2; ++a) {
        q[idx[a][0]] += theta[a];
        q[idx[a][1]] -= theta[a];
      }
      const Vector3d d = centerOfMass(m, q) - framePose(m, q, s.stance).p;
      return Eigen::Vector2d(d.y(), d.x());
    };
    Eigen::Vector2d theta = Eigen::Vector2d::Zero();
    for (int it = 0; it < 30; ++it) {
      const Eigen::Vector2d r = residual(theta);
      if (r.norm() < 1e-10) break;
      Eigen::Matrix2d J;
      for (int c = 0; c < 2; ++c) {
        Eigen::Vector2d e = Eigen::Vector2d::Zero();
        e[c] = 1e-6;
        J.col(c) = (residual(theta + e) - residual(theta - e)) / 2e-6;
      }
      theta -= J.fullPivLu().solve(r);
    }
    if (residual(theta).norm() > 1e-6) throw Error(path + ".balance: no leaning of the stance leg puts the centre of mass above the sole");
    for (int a = 0; a < 2; ++a) {
      s.posture[idx[a][0]] += theta[a];
      s.posture[idx[a][1]] -= theta[a];
    }
  }
  // The base: its first three coordinates are the world position of the root.
  s.posture[2] -= framePose(m, s.posture, s.stance).p.z();
}

void readLimits(const json& j, IdentificationScenario& s) {
  const Model& m = s.model;
  const double inf = std::numeric_limits<double>::infinity();
  s.q_min = VectorXd::Constant(m.nv(), -inf);
  s.q_max = VectorXd::Constant(m.nv(), inf);
  s.dq_max = VectorXd::Constant(m.nv(), inf);
  const auto range = [](const json& v, const std::string& path) {
    if (!v.is_array() || v.size() != 2) throw Error(path + ": expected [lower, upper]");
    const double lo = jr::number(v[0], path + "[0]"), hi = jr::number(v[1], path + "[1]");
    if (!(lo < hi)) throw Error(path + ": lower must be below upper");
    return std::make_pair(lo, hi);
  };
  const auto forEachJoint = [&](const std::function<void(int)>& f) {
    for (const Link& L : m.links())
      if (L.type == JointType::Revolute || L.type == JointType::Prismatic) f(L.v_index);
  };
  const auto isModel = [](const json& v) { return v.is_string() && v.get<std::string>() == "model"; };
  if (j.contains("joint_limits")) {
    const json& jl = j.at("joint_limits");
    jr::checkKeys(jl, "joint_limits", {"default", "joints"});
    if (jl.contains("default") && isModel(jl.at("default"))) {  // the model file's <limit lower upper>
      for (const Link& L : m.links())
        if (L.nv == 1) s.q_min[L.v_index] = L.limits.lower, s.q_max[L.v_index] = L.limits.upper;
    } else if (jl.contains("default")) {
      if (jl.at("default").is_string()) throw Error("joint_limits.default: expected [lower, upper] or \"model\"");
      const auto [lo, hi] = range(jl.at("default"), "joint_limits.default");
      forEachJoint([&, lo = lo, hi = hi](int i) { s.q_min[i] = lo, s.q_max[i] = hi; });
    }
    if (jl.contains("joints") && !jl.at("joints").is_object())
      throw Error("joint_limits.joints: expected an object {joint: [lower, upper]}");
    if (jl.contains("joints"))
      for (auto it = jl.at("joints").begin(); it != jl.at("joints").end(); ++it) {
        const std::string p = "joint_limits.joints." + it.key();
        const int i = coordinateOf(m, it.key(), p);
        std::tie(s.q_min[i], s.q_max[i]) = range(it.value(), p);
      }
  }
  if (j.contains("velocity_limit") && isModel(j.at("velocity_limit"))) {
    for (const Link& L : m.links())
      if (L.nv == 1) s.dq_max[L.v_index] = L.limits.velocity;
  } else if (j.contains("velocity_limit")) {
    if (j.at("velocity_limit").is_string()) throw Error("velocity_limit: expected a number or \"model\"");
    const double v = jr::numberAtLeast(j.at("velocity_limit"), "velocity_limit", 0.0, true);
    forEachJoint([&](int i) { s.dq_max[i] = v; });
  }
  s.tau_max = torqueLimitsFromJson(j, m);
  for (const Link& L : m.links())
    if (L.nv != 1) s.tau_max.segment(L.v_index, L.nv).setConstant(std::numeric_limits<double>::infinity());
  for (int i = 0; i < m.nv(); ++i)
    if (s.posture[i] < s.q_min[i] || s.posture[i] > s.q_max[i])
      throw Error("joint_limits: the posture is outside the limits at coordinate " + std::to_string(i));
}

// "self_collision": {"radius": r, "groups": [[links], [links]], "clearance": c}: the capsules of each named link
// (capsulesFromModel), every one of the first group against every one of the second.
void readSelfCollision(const json& j, IdentificationScenario& s) {
  const std::string path = "self_collision";
  jr::checkKeys(j, path, {"radius", "groups", "clearance"});
  const double radius = positive(j, "radius", path);
  if (j.contains("clearance")) s.collision_clearance = nonNegative(j, "clearance", path);
  const json& groups = jr::require(j, "groups", path);
  if (!groups.is_array() || groups.size() != 2) throw Error(path + ".groups: expected two lists of link names");
  const std::vector<LinkCapsule> all = capsulesFromModel(s.model, radius);
  std::vector<int> members[2];
  for (int g = 0; g < 2; ++g) {
    const std::string gp = path + ".groups[" + std::to_string(g) + "]";
    if (!groups[g].is_array() || groups[g].empty()) throw Error(gp + ": expected a non-empty list of link names");
    for (const json& name : groups[g]) {
      const std::string link_name = jr::string(name, gp);
      const int link = s.model.findLink(link_name);
      if (link < 0) throw Error(gp + ": no link named '" + link_name + "' in model '" + s.model.name() + "'");
      bool any = false;
      for (const LinkCapsule& c : all)
        if (c.link == link) {
          members[g].push_back(static_cast<int>(s.collision_capsules.size()));
          s.collision_capsules.push_back(c);
          any = true;
        }
      if (!any) throw Error(gp + ": link '" + link_name + "' has no segment to a child link or frame");
    }
  }
  // The motion starts and ends in the posture, which the optimizer cannot move: it must be collision free.
  RneaData<double> data(s.model);
  const VectorXd zero = VectorXd::Zero(s.model.nv());
  referenceForwardKinematics<double>(s.model, s.posture, zero, zero, VectorXd(), data);
  for (int a : members[0])
    for (int b : members[1]) {
      const LinkCapsule &A = s.collision_capsules[static_cast<size_t>(a)], &B = s.collision_capsules[static_cast<size_t>(b)];
      const std::string pair = s.model.link(A.link).name + "/" + s.model.link(B.link).name;
      if (A.link == B.link) throw Error(path + ".groups: link '" + s.model.link(A.link).name + "' is in both groups");
      const Pose3d &Ta = data.oMi[A.link], &Tb = data.oMi[B.link];
      const double d = capsulePairDistance(Ta.R * A.a + Ta.p, Ta.R * A.b + Ta.p, A.radius, Tb.R * B.a + Tb.p,
                                           Tb.R * B.b + Tb.p, B.radius).distance;
      if (d < s.collision_clearance)
        throw Error(path + ": in the posture, the capsules of " + pair + " are " + formatNumber(d) +
                    " m apart, less than the clearance " + formatNumber(s.collision_clearance) +
                    " m (the motion starts and ends there: change the posture or the radius)");
      s.collision_pairs.emplace_back(a, b);
    }
}

void readWeights(const json& j, IdentificationWeights& w) {
  jr::checkKeys(j, "penalty", {"condition", "smoothness", "foot", "clearance", "zmp", "friction", "joint_limit",
                               "velocity_limit", "torque_limit", "self_collision", "zmp_margin", "friction_margin",
                               "clearance_margin", "foot_margin", "torque_margin", "collision_margin", "limit_margin",
                               "velocity_margin"});
  const std::pair<const char*, double IdentificationWeights::*> fields[] = {
      {"condition", &IdentificationWeights::condition},         {"smoothness", &IdentificationWeights::smoothness},
      {"foot", &IdentificationWeights::foot},                   {"clearance", &IdentificationWeights::clearance},
      {"zmp", &IdentificationWeights::zmp},                     {"friction", &IdentificationWeights::friction},
      {"joint_limit", &IdentificationWeights::joint_limit},     {"velocity_limit", &IdentificationWeights::velocity_limit},
      {"zmp_margin", &IdentificationWeights::zmp_margin},       {"friction_margin", &IdentificationWeights::friction_margin},
      {"clearance_margin", &IdentificationWeights::clearance_margin}, {"foot_margin", &IdentificationWeights::foot_margin},
      {"torque_limit", &IdentificationWeights::torque_limit},   {"self_collision", &IdentificationWeights::self_collision},
      {"torque_margin", &IdentificationWeights::torque_margin}, {"collision_margin", &IdentificationWeights::collision_margin},
      {"limit_margin", &IdentificationWeights::limit_margin},   {"velocity_margin", &IdentificationWeights::velocity_margin}};
  for (const auto& [key, member] : fields)
    if (j.contains(key)) w.*member = nonNegative(j, key, "penalty");
  if (w.foot_margin >= 1.0) throw Error("penalty.foot_margin: must be below 1");
  if (w.friction_margin >= 1.0) throw Error("penalty.friction_margin: must be below 1");
  if (w.torque_margin >= 1.0) throw Error("penalty.torque_margin: must be below 1");
  if (w.velocity_margin >= 1.0) throw Error("penalty.velocity_margin: must be below 1");
}

}  // namespace

int IdentificationScenario::numSamples() const { return static_cast<int>(std::lround(horizon / sample_period)) + 1; }

namespace {

IdentificationScenario identificationScenarioFromJson(const json& j, const std::string& source,
                                                      const std::string& base_directory) {
  try {
    // The format first: a motion scenario given to `identify` should say so, not list its unknown fields.
    if (!j.is_object()) throw Error("scenario: expected a JSON object");
    if (jr::require(j, "format", "scenario") != "cmtm-identification") throw Error("format: expected \"cmtm-identification\"");
    jr::checkKeys(j, "scenario",
                  {"format", "version", "name", "description", "model", "floating_base", "stance_foot", "swing_foot", "posture",
                   "horizon", "sample_period", "control_points", "zmp_box", "friction", "min_normal_force",
                   "swing_clearance", "foot_tolerance", "joint_limits", "velocity_limit", "torque_limits",
                   "self_collision", "regressor", "base_parameters",
                   "initial_guess", "penalty", "optimizer"});
    if (j.contains("version") && j.at("version") != 1) throw Error("version: only version 1 is supported");
    IdentificationScenario s;
    s.source = source;
    s.name = j.contains("name") ? jr::string(j.at("name"), "name") : std::filesystem::path(source).stem().string();
    if (j.contains("description")) s.description = jr::string(j.at("description"), "description");
    s.model_spec = jr::string(jr::require(j, "model", "scenario"), "model");
    s.model = loadScenarioModel(s.model_spec, base_directory);
    if (j.contains("floating_base")) {  // a fixed-base model file (a URDF) gets a free root in coordinates
      if (!j.at("floating_base").is_boolean()) throw Error("floating_base: expected true or false");
      if (j.at("floating_base").get<bool>()) s.model = withFloatingBase(s.model, Parameterization::Coordinates);
    }
    const Model& m = s.model;
    if (m.nq() != m.nv()) throw Error("model: '" + m.name() + "' has quaternion joints; trajectories spline rotation vectors");
    if (m.link(0).type != JointType::Free) throw Error("model: '" + m.name() + "' has no floating base (a free root joint)");
    for (const char* key : {"stance_foot", "swing_foot"}) {
      try {
        (key[1] == 't' ? s.stance : s.swing) = m.frame(jr::string(jr::require(j, key, "scenario"), key));
      } catch (const Error& e) {
        rethrowWithContext(key, e);
      }
    }
    // The same frame under two names (a link and a frame at its origin) is the same foot too.
    if (s.stance.link == s.swing.link && (s.stance.offset.p - s.swing.offset.p).norm() < 1e-9)
      throw Error("swing_foot: '" + s.swing.name + "' is the stance foot '" + s.stance.name +
                  "' (same link and point); the swing foot must be the other foot");
    if (j.contains("regressor")) {
      const std::string r = jr::string(j.at("regressor"), "regressor");
      if (r != "base" && r != "whole_body")
        throw Error("regressor: unknown '" + r + "' (expected \"base\": the base-link regressor, wrench rows only, or "
                    "\"whole_body\": wrench and joint-torque rows)");
      s.whole_body = r == "whole_body";
    }
    if (j.contains("horizon")) s.horizon = jr::numberIn(j.at("horizon"), "horizon", kMinHorizon, kMaxHorizon, "s");
    if (j.contains("sample_period")) s.sample_period = positive(j, "sample_period", "scenario");
    if (s.horizon / s.sample_period > kMaxSamples)
      throw Error("sample_period: " + formatNumber(s.horizon / s.sample_period) + " samples; at most " + std::to_string(kMaxSamples));
    if (j.contains("control_points")) s.control_points = jr::integerIn(j.at("control_points"), "control_points", 8, 10000);
    if (j.contains("zmp_box")) {
      const json& b = j.at("zmp_box");
      jr::checkKeys(b, "zmp_box", {"front", "back", "lateral"});
      if (b.contains("front")) s.zmp_front = positive(b, "front", "zmp_box");
      if (b.contains("back")) s.zmp_back = positive(b, "back", "zmp_box");
      if (b.contains("lateral")) s.zmp_lateral = positive(b, "lateral", "zmp_box");
    }
    if (j.contains("friction")) s.friction = positive(j, "friction", "scenario");
    if (j.contains("min_normal_force")) s.min_normal_force = positive(j, "min_normal_force", "scenario");
    if (j.contains("swing_clearance")) s.swing_clearance = nonNegative(j, "swing_clearance", "scenario");
    if (j.contains("foot_tolerance")) {
      const json& f = j.at("foot_tolerance");
      jr::checkKeys(f, "foot_tolerance", {"position", "rotation"});
      if (f.contains("position")) s.foot_position_tolerance = positive(f, "position", "foot_tolerance");
      if (f.contains("rotation")) s.foot_rotation_tolerance = positive(f, "rotation", "foot_tolerance");
    }
    readPosture(j.contains("posture") ? j.at("posture") : json::object(), s);
    readLimits(j, s);
    if (j.contains("self_collision")) readSelfCollision(j.at("self_collision"), s);
    s.stance_pose = framePose(m, s.posture, s.stance);
    s.floor_height = s.stance_pose.p.z();
    if (j.contains("base_parameters")) {
      const json& b = j.at("base_parameters");
      jr::checkKeys(b, "base_parameters", {"states", "seed"});
      if (b.contains("states")) s.base_states = jr::integerIn(b.at("states"), "base_parameters.states", 1, 100000);
      if (b.contains("seed")) s.base_seed = static_cast<std::uint64_t>(jr::integerIn(b.at("seed"), "base_parameters.seed", 0, 1 << 30));
    }
    if (j.contains("initial_guess")) {
      const json& g = j.at("initial_guess");
      jr::checkKeys(g, "initial_guess", {"amplitude", "seed"});
      if (g.contains("amplitude")) s.guess_amplitude = nonNegative(g, "amplitude", "initial_guess");
      if (g.contains("seed")) s.guess_seed = static_cast<std::uint64_t>(jr::integerIn(g.at("seed"), "initial_guess.seed", 0, 1 << 30));
    }
    if (j.contains("penalty")) readWeights(j.at("penalty"), s.weights);
    if (j.contains("optimizer")) optimizerSettingsFromJson(j.at("optimizer"), "optimizer", s.optimizer);
    s.base = computeBaseParameters(m, s.base_states, s.base_seed);
    return s;
  } catch (const Error& e) {
    rethrowWithContext(source, e);
  } catch (const nlohmann::json::exception& e) {
    jr::rethrowJsonError(source, e);
  }
}

}  // namespace

IdentificationScenario identificationScenarioFromText(const std::string& json_text, const std::string& source,
                                                      const std::string& base_directory) {
  return identificationScenarioFromJson(json_read::parseText(json_text, source), source, base_directory);
}

IdentificationScenario loadIdentificationScenario(const std::string& file) {
  return identificationScenarioFromJson(json_read::parseFile(file, "scenario"), file,
                                        std::filesystem::path(file).parent_path().string());
}

}  // namespace cmtm
