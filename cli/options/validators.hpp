// CLI11 validators shared by the commands, so that every option refuses what it cannot mean with a message that
// names it: empty values (they used to fall back to the defaults silently), negative seeds (CLI11 wrapped -1 to
// 2^64 - 1), finite-difference steps, and durations that are not a positive finite number of seconds (`--min-time inf` never ended).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace cmtm::cli {

// A non-empty value.
inline CLI::Validator nonEmpty() {
  return CLI::Validator([](std::string& s) { return s.empty() ? std::string("must not be empty") : std::string(); },
                        "NONEMPTY");
}

// A seed: decimal digits only (no sign), at most 19 of them so that it fits in 64 bits.
inline CLI::Validator seedValue() {
  return CLI::Validator(
      [](std::string& s) {
        if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
          return std::string("must be a non-negative integer below 10^19, got '" + s + "'");
        return std::string();
      },
      "SEED");
}

// A finite number in (0, max]; `what` names its unit in the message ("a number of seconds").
inline CLI::Validator positiveNumber(double max, const std::string& what, const std::string& name) {
  return CLI::Validator(
      [max, what](std::string& s) {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0.0) || v > max)
          return "must be " + what + " in (0, " + CLI::detail::to_string(max) + "], got '" + s + "'";
        return std::string();
      },
      name);
}

// Seconds in (0, max].
inline CLI::Validator seconds(double max) { return positiveNumber(max, "a number of seconds", "SECONDS"); }

// A finite-difference step in (0, 1]: `--fd-step inf` or 0 gave JSON nulls with exit 0.
inline CLI::Validator fdStep() { return positiveNumber(1.0, "a finite-difference step", "STEP"); }

}  // namespace cmtm::cli
