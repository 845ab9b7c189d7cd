// CSV fields per RFC 4180: a field with a comma, a double quote, a line break or leading/trailing space is written
// in double quotes with its quotes doubled. Every text field of every CSV the command writes goes through csvField
// (names come from user files: a joint "a,b" or a cost "torque,zmp:0,0" split rows). Two more kinds of text are
// quoted although RFC 4180 does not need it: text that reads as a non-finite number ("inf", "nan"), so that the
// output gate (output_file.hpp), which refuses unquoted non-finite cells, lets a joint named "inf" through; and text
// starting with '=', '+', '-' or '@', which spreadsheets would otherwise read as a formula.
#pragma once

#include <cctype>
#include <string>

namespace cmtm::cli {

inline bool readsAsNonFiniteNumber(std::string t) {
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.erase(0, 1);
  return t == "inf" || t == "infinity" || t == "nan" || t.rfind("nan(", 0) == 0;
}

inline std::string csvField(const std::string& s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' ' || s.front() == '=' || s.front() == '+' ||
                                     s.front() == '-' || s.front() == '@')) ||
                     readsAsNonFiniteNumber(s);
  if (!quote) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace cmtm::cli
