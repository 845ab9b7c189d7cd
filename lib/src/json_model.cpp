#include "cmtm/json_model.hpp"

#include <cmath>
#include <fstream>
#include <set>

#include "cmtm/error.hpp"
#include "cmtm/so3.hpp"

namespace cmtm {
namespace {

using nlohmann::json;

json toJson(const Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json toJson(const Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}
json toJson(const Pose3d& T) { return json{{"xyz", toJson(T.p)}, {"rotation", toJson(T.R)}}; }

// Readers: each takes the JSON value and its path for messages ("links[2].joint.axis").
double readNumber(const json& j, const std::string& path) {
  if (!j.is_number()) throw Error(path + ": expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw Error(path + ": not finite");
  return x;
}

std::string readString(const json& j, const std::string& path) {
  if (!j.is_string()) throw Error(path + ": expected a string");
  return j.get<std::string>();
}

Vector3d readVec3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw Error(path + ": expected an array of 3 numbers");
  Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = readNumber(j[static_cast<size_t>(k)], path + "[" + std::to_string(k) + "]");
  return v;
}

Matrix3d readMat3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw Error(path + ": expected a 3x3 array of arrays");
  Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = readVec3(j[static_cast<size_t>(r)], path + "[" + std::to_string(r) + "]");
  return m;
}

void checkKeys(const json& j, const std::string& path, const std::set<std::string>& allowed) {
  if (!j.is_object()) throw Error(path + ": expected an object");
  for (const auto& item : j.items())
    if (!allowed.count(item.key())) throw Error(path + "." + item.key() + ": unknown field");
}

const json& require(const json& j, const std::string& key, const std::string& path) {
  if (!j.contains(key)) throw Error(path + ": missing field '" + key + "'");
  return j.at(key);
}

Pose3d readOrigin(const json& j, const std::string& path) {
  checkKeys(j, path, {"xyz", "rpy", "rotation"});
  Pose3d T;
  if (j.contains("xyz")) T.p = readVec3(j.at("xyz"), path + ".xyz");
  if (j.contains("rpy") && j.contains("rotation")) throw Error(path + ": give either 'rpy' or 'rotation', not both");
  if (j.contains("rpy")) T.R = rotationFromRpy(readVec3(j.at("rpy"), path + ".rpy"));
  if (j.contains("rotation")) T.R = readMat3(j.at("rotation"), path + ".rotation");
  try {
    validatePose(T);
  } catch (const Error& e) {
    rethrowWithContext(path, e);
  }
  return T;
}

RigidInertia readInertial(const json& j, const std::string& path) {
  checkKeys(j, path, {"mass", "com", "inertia"});
  RigidInertia in;
  in.mass = readNumber(require(j, "mass", path), path + ".mass");
  if (in.mass < 0) throw Error(path + ".mass: negative mass");
  if (j.contains("com")) in.com = readVec3(j.at("com"), path + ".com");
  in.inertia_com = readMat3(require(j, "inertia", path), path + ".inertia");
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
  s.name = readString(require(j, "name", path), path + ".name");
  if (j.contains("parent") && !j.at("parent").is_null()) s.parent = readString(j.at("parent"), path + ".parent");
  const json& jt = require(j, "joint", path);
  const std::string jp = path + ".joint";
  checkKeys(jt, jp, {"name", "type", "parameterization", "axis", "origin"});
  if (jt.contains("name")) s.joint_name = readString(jt.at("name"), jp + ".name");
  const std::string type = readString(require(jt, "type", jp), jp + ".type");
  const auto t = parseJointType(type);
  if (!t)
    throw Error(jp + ".type: unknown joint type '" + type +
                "' (expected revolute, continuous, prismatic, fixed, spherical or free)");
  s.type = *t;
  const bool multi = s.type == JointType::Spherical || s.type == JointType::Free;
  if (jt.contains("parameterization")) {
    if (!multi) throw Error(jp + ".parameterization: only spherical and free joints have one");
    const std::string p = readString(jt.at("parameterization"), jp + ".parameterization");
    const auto param = parseParameterization(p);
    if (!param) throw Error(jp + ".parameterization: unknown value '" + p + "' (expected coordinates or tangent)");
    s.param = *param;
  }
  const bool axial = s.type == JointType::Revolute || s.type == JointType::Prismatic;
  if (axial) {
    s.axis = readVec3(require(jt, "axis", jp), jp + ".axis");
    if (s.axis.norm() < 1e-12) throw Error(jp + ".axis: zero axis");
  } else if (jt.contains("axis")) {
    throw Error(jp + ".axis: a " + type + " joint has no axis");
  }
  if (jt.contains("origin")) s.offset = readOrigin(jt.at("origin"), jp + ".origin");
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
    ModelBuilder b(j.contains("name") ? readString(j.at("name"), "name") : source);
    if (j.contains("gravity")) b.setGravity(readVec3(j.at("gravity"), "gravity"));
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
        const Pose3d T = frames[i].contains("origin") ? readOrigin(frames[i].at("origin"), path + ".origin") : Pose3d();
        try {
          b.addFrame(readString(require(frames[i], "name", path), path + ".name"),
                     readString(require(frames[i], "link", path), path + ".link"), T);
        } catch (const Error& e) {
          rethrowWithContext(path, e);
        }
      }
    }
    return std::move(b).build();
  } catch (const Error& e) {
    rethrowWithContext(source, e);
  }
}

Model loadJsonModel(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open model file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw Error(path + ": malformed JSON: " + e.what());
  }
  return modelFromJson(j, path);
}

}  // namespace cmtm
