// Validating readers for the JSON file formats (models, scenarios): each takes the value and its path in the
// document ("links[2].joint.axis", "obstacles[1].shapes[0].radius") and throws cmtm::Error naming that path.
#pragma once

#include <set>
#include <vector>
#include <string>

#include <nlohmann/json.hpp>

#include "cmtm/spatial/spatial_algebra.hpp"

namespace cmtm::json_read {

double number(const nlohmann::json& j, const std::string& path);
// A number >= `min` (or > `min` when `strict`).
double numberAtLeast(const nlohmann::json& j, const std::string& path, double min, bool strict);
long integer(const nlohmann::json& j, const std::string& path);
// An integer in [lo, hi]: checked before any narrowing, so that 4294967302 is an error, not 6.
int integerIn(const nlohmann::json& j, const std::string& path, int lo, int hi);
std::string string(const nlohmann::json& j, const std::string& path);
Vector3d vec3(const nlohmann::json& j, const std::string& path);
VectorXd vector(const nlohmann::json& j, const std::string& path);
Matrix3d mat3(const nlohmann::json& j, const std::string& path);
// `xyz` plus either `rpy` or a 3x3 `rotation`.
Pose3d origin(const nlohmann::json& j, const std::string& path);
// j must be an object whose keys are all in `allowed` (catches typos).
void checkKeys(const nlohmann::json& j, const std::string& path, const std::set<std::string>& allowed);
const nlohmann::json& require(const nlohmann::json& j, const std::string& key, const std::string& path);
// A reader's backstop for a JSON access its checks missed (a key() of an array, a type error): "SOURCE: unexpected
// JSON value (...)" instead of the library's bare text reaching the user as an "unexpected failure".
[[noreturn]] void rethrowJsonError(const std::string& source, const nlohmann::json::exception& e);
// A number in [lo, hi] (physical ranges: a horizon of 1e-200 s made the trajectory's ddq overflow).
double numberIn(const nlohmann::json& j, const std::string& path, double lo, double hi, const std::string& unit);
// Parses a whole file read through the input gate (readInputFile), "FILE: malformed JSON: ..." otherwise.
nlohmann::json parseFile(const std::string& file, const std::string& what);
// Parses a text read from `source`, "SOURCE: malformed JSON: ..." otherwise (parseFile after reading; the fuzzers).
nlohmann::json parseText(const std::string& text, const std::string& source);

}  // namespace cmtm::json_read
