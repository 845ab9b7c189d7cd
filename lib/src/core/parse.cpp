#include "cmtm/core/parse.hpp"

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

}  // namespace cmtm
