// Strict number parsing for names and specifications ("serial:80", "zmp:0.1,0.2", "--n 5,10"): the whole text
// must be the number, and it must be finite. Empty optional otherwise, so callers can say what was expected.
#pragma once

#include <optional>
#include <string>

namespace cmtm {

std::optional<double> parseDouble(const std::string& text);
std::optional<long> parseInteger(const std::string& text);

// A number for a message: 6 significant digits, no trailing zeros ("0.02", "1e+12", "-1"), unlike std::to_string.
std::string formatNumber(double x);

}  // namespace cmtm
