#include "cmtm/io/state_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "cmtm/core/error.hpp"
#include "io/json_read.hpp"

namespace cmtm {

nlohmann::json stateToJson(const State& s) {
  const auto arr = [](const VectorXd& x) { return std::vector<double>(x.data(), x.data() + x.size()); };
  return nlohmann::json{{"q", arr(s.q)}, {"dq", arr(s.dq)}, {"ddq", arr(s.ddq)}};
}

State stateFromJson(const Model& model, const nlohmann::json& j, const std::string& source) {
  try {
    if (!j.is_object()) throw Error("expected a JSON object with fields q, dq, ddq");
    const auto read = [&](const char* field) {
      if (!j.contains(field)) throw Error(std::string("missing field '") + field + "'");
      const nlohmann::json& a = j.at(field);
      if (!a.is_array()) throw Error(std::string("field '") + field + "' must be an array of numbers");
      VectorXd x(static_cast<long>(a.size()));
      for (size_t k = 0; k < a.size(); ++k) {
        if (!a[k].is_number())
          throw Error(std::string("field '") + field + "[" + std::to_string(k) + "]' is not a number");
        x[static_cast<long>(k)] = a[k].get<double>();
      }
      return x;
    };
    for (const auto& item : j.items())
      if (item.key() != "q" && item.key() != "dq" && item.key() != "ddq")
        throw Error("unknown field '" + item.key() + "' (expected q, dq, ddq)");
    State s{read("q"), read("dq"), read("ddq")};
    validateState(model, s);
    return s;
  } catch (const Error& e) {
    rethrowWithContext(source, e);
  } catch (const nlohmann::json::exception& e) {
    json_read::rethrowJsonError(source, e);
  }
}

State loadState(const Model& model, const std::string& path) {
  return stateFromJson(model, json_read::parseFile(path, "state"), path);
}

}  // namespace cmtm
