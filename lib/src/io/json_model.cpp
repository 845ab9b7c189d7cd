#include "cmtm/io/json_model.hpp"

#include <cmath>

#include "cmtm/core/error.hpp"
#include "io/json_read.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm {
namespace {

using nlohmann::json;
using json_read::checkKeys;
using json_read::require;

json toJson(const Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json toJson(const Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}
json toJson(const Pose3d& T) { return json{{"xyz", toJson(T.p)}, {"rotation", toJson(T.R)}}; }

RigidInertia readInertial(const json& j, const std::string& path) {
  checkKeys(j, path, {"mass", "com", "inertia"});
  RigidInertia in;
  in.mass = json_read::number(require(j, "mass", path), path + ".mass");
  if (in.mass < 0) throw Error(path + ".mass: negative mass");
  if (j.contains("com")) in.com = json_read::vec3(j.at("com"), path + ".com");
  in.inertia_com = json_read::mat3(require(j, "inertia", path), path + ".inertia");
  try {
    validateInertia(in);
  } catch (const Error& e) {
    rethrowWithContext(path + ".inertia", e);
  }
  return in;
}

LinkSpec readLink(const json& j, const std::string& path) {
  checkKeys(j, path, {"name", "parent", "joint", "inertial"});
  LinkSpec s;
  s.name = json_read::string(require(j, "name", path), path + ".name");
  if (j.contains("parent") && !j.at("parent").is_null()) s.parent = json_read::string(j.at("parent"), path + ".parent");
  const json& jt = require(j, "joint", path);
  const std::string jp = path + ".joint";
  checkKeys(jt, jp, {"name", "type", "parameterization", "axis", "limits", "origin"});
  if (jt.contains("name")) s.joint_name = json_read::string(jt.at("name"), jp + ".name");
  const std::string type = json_read::string(require(jt, "type", jp), jp + ".type");
  const auto t = parseJointType(type);
  if (!t)
    throw Error(jp + ".type: unknown joint type '" + type +
                "' (expected revolute, continuous, prismatic, fixed, spherical or free)");
  s.type = *t;
  const bool multi = s.type == JointType::Spherical || s.type == JointType::Free;
  if (jt.contains("parameterization")) {
    if (!multi) throw Error(jp + ".parameterization: only spherical and free joints have one");
    const std::string p = json_read::string(jt.at("parameterization"), jp + ".parameterization");
    const auto param = parseParameterization(p);
    if (!param) throw Error(jp + ".parameterization: unknown value '" + p + "' (expected coordinates or tangent)");
    s.param = *param;
  }
  const bool axial = s.type == JointType::Revolute || s.type == JointType::Prismatic;
  if (axial) {
    s.axis = json_read::vec3(require(jt, "axis", jp), jp + ".axis");
    if (s.axis.norm() < 1e-12) throw Error(jp + ".axis: zero axis");
  } else if (jt.contains("axis")) {
    throw Error(jp + ".axis: a " + type + " joint has no axis");
  }
  if (jt.contains("limits")) {
    const json& l = jt.at("limits");
    const std::string lp = jp + ".limits";
    if (!axial) throw Error(lp + ": a " + type + " joint has no limits");
    checkKeys(l, lp, {"lower", "upper", "velocity", "effort"});
    if (l.contains("lower") != l.contains("upper")) throw Error(lp + ": give both lower and upper, or neither");
    if (l.contains("lower")) {
      s.limits.lower = json_read::number(l.at("lower"), lp + ".lower");
      s.limits.upper = json_read::number(l.at("upper"), lp + ".upper");
      if (!(s.limits.lower <= s.limits.upper)) throw Error(lp + ": lower must not exceed upper");
    }
    if (l.contains("velocity")) s.limits.velocity = json_read::numberAtLeast(l.at("velocity"), lp + ".velocity", 0.0, true);
    if (l.contains("effort")) s.limits.effort = json_read::numberAtLeast(l.at("effort"), lp + ".effort", 0.0, true);
  }
  if (jt.contains("origin")) s.offset = json_read::origin(jt.at("origin"), jp + ".origin");
  if (j.contains("inertial")) s.inertia = readInertial(j.at("inertial"), path + ".inertial");
  return s;
}

}  // namespace

json modelToJson(const Model& model) {
  json links = json::array();
  for (const Link& L : model.links()) {
    json joint{{"name", L.joint_name}, {"type", toString(L.type)}, {"origin", toJson(L.offset)}};
    if (L.type == JointType::Revolute || L.type == JointType::Prismatic) joint["axis"] = toJson(L.axis);
    if (L.type == JointType::Spherical || L.type == JointType::Free) joint["parameterization"] = toString(L.param);
    if (L.limits.any()) {  // only the finite ones
      json limits = json::object();
      if (std::isfinite(L.limits.lower) && std::isfinite(L.limits.upper)) limits["lower"] = L.limits.lower, limits["upper"] = L.limits.upper;
      if (std::isfinite(L.limits.velocity)) limits["velocity"] = L.limits.velocity;
      if (std::isfinite(L.limits.effort)) limits["effort"] = L.limits.effort;
      joint["limits"] = limits;
    }
    json link{{"name", L.name},
              {"parent", L.parent >= 0 ? json(model.link(L.parent).name) : json(nullptr)},
              {"joint", joint}};
    link["inertial"] = json{{"mass", L.inertia.mass}, {"com", toJson(L.inertia.com)}, {"inertia", toJson(L.inertia.inertia_com)}};
    links.push_back(link);
  }
  json frames = json::array();
  for (const Frame& f : model.frames())
    frames.push_back(json{{"name", f.name}, {"link", model.link(f.link).name}, {"origin", toJson(f.offset)}});
  return json{{"format", "cmtm-model"}, {"version", 1},       {"name", model.name()},
              {"gravity", toJson(model.gravity())}, {"links", links}, {"frames", frames}};
}

json jointTableJson(const Model& model) {
  json joints = json::array();
  for (const Link& L : model.links()) {
    if (L.type == JointType::Fixed) continue;
    joints.push_back(json{{"name", L.joint_name},
                          {"type", toString(L.type)},
                          {"parameterization", toString(L.param)},
                          {"q_index", L.q_index},
                          {"nq", L.nq},
                          {"v_index", L.v_index},
                          {"nv", L.nv}});
  }
  return joints;
}

json modelSummaryJson(const Model& model) {
  json j = modelToJson(model);
  j["nq"] = model.nq();
  j["nv"] = model.nv();
  j["total_mass"] = model.totalMass();
  j["joints"] = jointTableJson(model);
  return j;
}

Model modelFromJson(const json& j, const std::string& source) {
  try {
    checkKeys(j, "model", {"format", "version", "name", "gravity", "links", "frames", "nq", "nv", "total_mass", "joints"});
    if (j.contains("format") && j.at("format") != "cmtm-model")
      throw Error("format: expected \"cmtm-model\"");
    if (j.contains("version") && j.at("version") != 1) throw Error("version: only version 1 is supported");
    ModelBuilder b(j.contains("name") ? json_read::string(j.at("name"), "name") : source);
    if (j.contains("gravity")) b.setGravity(json_read::vec3(j.at("gravity"), "gravity"));
    const json& links = require(j, "links", "model");
    if (!links.is_array() || links.empty()) throw Error("links: expected a non-empty array");
    for (size_t i = 0; i < links.size(); ++i) {
      const std::string path = "links[" + std::to_string(i) + "]";
      const LinkSpec spec = readLink(links[i], path);
      try {
        b.addLink(spec);
      } catch (const Error& e) {
        rethrowWithContext(path, e);
      }
    }
    if (j.contains("frames")) {
      const json& frames = j.at("frames");
      if (!frames.is_array()) throw Error("frames: expected an array");
      for (size_t i = 0; i < frames.size(); ++i) {
        const std::string path = "frames[" + std::to_string(i) + "]";
        checkKeys(frames[i], path, {"name", "link", "origin"});
        const Pose3d T = frames[i].contains("origin") ? json_read::origin(frames[i].at("origin"), path + ".origin") : Pose3d();
        try {
          b.addFrame(json_read::string(require(frames[i], "name", path), path + ".name"),
                     json_read::string(require(frames[i], "link", path), path + ".link"), T);
        } catch (const Error& e) {
          rethrowWithContext(path, e);
        }
      }
    }
    return std::move(b).build();
  } catch (const Error& e) {
    rethrowWithContext(source, e);
  } catch (const nlohmann::json::exception& e) {
    json_read::rethrowJsonError(source, e);
  }
}

Model loadJsonModel(const std::string& path) { return modelFromJson(json_read::parseFile(path, "model"), path); }

}  // namespace cmtm
