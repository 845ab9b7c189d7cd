// Strict number parsing for names and specifications ("serial:80", "zmp:0.1,0.2", "--n 5,10"): the whole text
// must be the number, and it must be finite. Empty optional otherwise, so callers can say what was expected.
#pragma once

#include <optional>
#include <string>

namespace cmtm {

std::optional<double> parseDouble(const std::string& text);
std::optional<long> parseInteger(const std::string& text);

// Names inside quantity and cost specifications ("torque:JOINT", "position:FRAME:x,y,z*W"): a name holding one of
// the separators ',', ':', '*', a double quote or whitespace is written in double quotes
// with its quotes doubled (the CSV rule): a link "x*2" is position:"x*2":0,0,1. Any other name may be written bare.
// quoteName gives the form to write (bare when it can be); unquoteName reads either form and throws cmtm::Error for
// an unterminated quote.
std::string quoteName(const std::string& name);
std::string unquoteName(const std::string& text);
// The position of the first `separator` at or after `from` outside double quotes, or npos (find_first_of for
// specifications with quoted names).
size_t findUnquoted(const std::string& text, char separator, size_t from = 0);
size_t findLastUnquoted(const std::string& text, char separator);

// A number for a message: 6 significant digits, no trailing zeros ("0.02", "1e+12", "-1"), unlike std::to_string.
std::string formatNumber(double x);

}  // namespace cmtm
