#include "io/json_read.hpp"

#include <cstdint>
#include <limits>

#include <cmath>

#include "cmtm/core/error.hpp"
#include "cmtm/io/input_file.hpp"
#include "cmtm/core/parse.hpp"
#include "cmtm/multibody/model.hpp"
#include "cmtm/spatial/so3.hpp"

namespace cmtm::json_read {

using nlohmann::json;

double number(const json& j, const std::string& path) {
  if (!j.is_number()) throw Error(path + ": expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw Error(path + ": not finite");
  return x;
}

double numberAtLeast(const json& j, const std::string& path, double min, bool strict) {
  const double x = number(j, path);
  if (strict ? !(x > min) : !(x >= min))
    throw Error(path + ": must be " + (strict ? "> " : ">= ") + formatNumber(min) + " (got " + formatNumber(x) + ")");
  return x;
}

long integer(const json& j, const std::string& path) {
  if (!j.is_number_integer()) throw Error(path + ": expected an integer");
  // A large unsigned number (above the range of long) would wrap on conversion.
  if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<long>::max()))
    throw Error(path + ": integer out of range");
  return j.get<long>();
}

int integerIn(const json& j, const std::string& path, int lo, int hi) {
  const long v = integer(j, path);
  if (v < lo || v > hi)
    throw Error(path + ": must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " +
                std::to_string(v));
  return static_cast<int>(v);
}

std::string string(const json& j, const std::string& path) {
  if (!j.is_string()) throw Error(path + ": expected a string");
  return j.get<std::string>();
}

Vector3d vec3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw Error(path + ": expected an array of 3 numbers");
  Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = number(j[static_cast<size_t>(k)], path + "[" + std::to_string(k) + "]");
  return v;
}

VectorXd vector(const json& j, const std::string& path) {
  if (!j.is_array()) throw Error(path + ": expected an array of numbers");
  VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (size_t k = 0; k < j.size(); ++k) v[static_cast<Eigen::Index>(k)] = number(j[k], path + "[" + std::to_string(k) + "]");
  return v;
}

Matrix3d mat3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw Error(path + ": expected a 3x3 array of arrays");
  Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = vec3(j[static_cast<size_t>(r)], path + "[" + std::to_string(r) + "]");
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

Pose3d origin(const json& j, const std::string& path) {
  checkKeys(j, path, {"xyz", "rpy", "rotation"});
  Pose3d T;
  if (j.contains("xyz")) T.p = vec3(j.at("xyz"), path + ".xyz");
  if (j.contains("rpy") && j.contains("rotation")) throw Error(path + ": give either 'rpy' or 'rotation', not both");
  if (j.contains("rpy")) T.R = rotationFromRpy(vec3(j.at("rpy"), path + ".rpy"));
  if (j.contains("rotation")) T.R = mat3(j.at("rotation"), path + ".rotation");
  try {
    validatePose(T);
  } catch (const Error& e) {
    rethrowWithContext(path, e);
  }
  return T;
}

void rethrowJsonError(const std::string& source, const json::exception& e) {
  throw Error(source + ": unexpected JSON value (" + e.what() + ")");
}

double numberIn(const json& j, const std::string& path, double lo, double hi, const std::string& unit) {
  const double x = number(j, path);
  if (!(x >= lo && x <= hi))
    throw Error(path + ": " + formatNumber(x) + " " + unit + " is outside [" + formatNumber(lo) + ", " + formatNumber(hi) + "] " + unit);
  return x;
}

json parseText(const std::string& text, const std::string& source) {
  // Duplicate keys: nlohmann keeps the last value without a word ({"mass": 1, "mass": -5}), so an edit that adds a
  // key already present is silently half-applied. RFC 8259 leaves them undefined; we refuse them, naming the key.
  // One set of keys per open object or array (arrays keep an empty one, so that push and pop pair up).
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const json::parser_callback_t callback = [&](int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: keys.emplace_back(); break;
      case json::parse_event_t::key:
        if (!keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
          duplicate = "duplicate key '" + parsed.get<std::string>() + "' (in an object at depth " + std::to_string(depth) +
                      "); each key may appear once";
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end: keys.pop_back(); break;
      case json::parse_event_t::value: break;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, callback);
  } catch (const json::exception& e) {  // syntax errors, and numbers such as 1e400 that overflow a double
    throw Error(source + ": malformed JSON: " + e.what());
  }
  if (!duplicate.empty()) throw Error(source + ": " + duplicate);
  return j;
}

json parseFile(const std::string& file, const std::string& what) { return parseText(readInputFile(file, what), file); }

}  // namespace cmtm::json_read
