// CSV fields per RFC 4180: a field with a comma, a double quote, a line break or leading/trailing space is written
// in double quotes with its quotes doubled; any other field as it is. Every text field of every CSV the command
// writes goes through csvField (names come from user files: a joint "a,b" or a cost "torque,zmp:0,0" split rows).
#pragma once

#include <string>

namespace cmtm::cli {

inline std::string csvField(const std::string& s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace cmtm::cli
