// Strict number parsing for names and specifications ("serial:80", "zmp:0.1,0.2", "--n 5,10"): the whole text
// must be the number, and it must be finite. Empty optional otherwise, so callers can say what was expected.
#pragma once

#include <optional>
#include <string>

namespace cmtm {

std::optional<double> parseDouble(const std::string& text);
std::optional<long> parseInteger(const std::string& text);

}  // namespace cmtm
