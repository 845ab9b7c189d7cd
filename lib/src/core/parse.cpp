#include "cmtm/core/parse.hpp"

#include "cmtm/core/error.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace cmtm {

std::optional<double> parseDouble(const std::string& text) {
  size_t used = 0;
  double x = 0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<long> parseInteger(const std::string& text) {
  size_t used = 0;
  long x = 0;
  try {
    x = std::stol(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return x;
}

std::string formatNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

std::string quoteName(const std::string& name) {
  // Whitespace anywhere too: the names also fill columns of whitespace-aligned tables (validate's worst case).
  const bool quote = name.empty() || name.find_first_of(",:*\" \t") != std::string::npos;
  if (!quote) return name;
  std::string out = "\"";
  for (const char c : name) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string unquoteName(const std::string& text) {
  if (text.empty() || text.front() != '"') return text;
  std::string out;
  for (size_t k = 1; k < text.size(); ++k) {
    if (text[k] != '"') {
      out += text[k];
    } else if (k + 1 < text.size() && text[k + 1] == '"') {
      out += '"', ++k;
    } else if (k + 1 == text.size()) {
      return out;
    } else {
      throw Error("name " + text + ": text after its closing quote (write a quote inside a name as \"\")");
    }
  }
  throw Error("name " + text + ": no closing quote");
}

size_t findUnquoted(const std::string& text, char separator, size_t from) {
  bool quoted = false;
  for (size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '"') quoted = !quoted;  // a doubled quote toggles twice
    else if (!quoted && k >= from && text[k] == separator) return k;
  }
  return std::string::npos;
}

size_t findLastUnquoted(const std::string& text, char separator) {
  size_t last = std::string::npos;
  for (size_t k = findUnquoted(text, separator); k != std::string::npos; k = findUnquoted(text, separator, k + 1)) last = k;
  return last;
}

}  // namespace cmtm
