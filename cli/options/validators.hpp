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

// A finite number in (min, max] (min = 0) or [min, max]; `what` names its unit in the message ("a number of seconds").
inline CLI::Validator positiveNumber(double max, const std::string& what, const std::string& name, double min = 0.0) {
  return CLI::Validator(
      [max, what, min](std::string& s) {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool below = min > 0.0 ? !(v >= min) : !(v > 0.0);
        if (s.empty() || *end != '\0' || !std::isfinite(v) || below || v > max)
          return "must be " + what + " in " + (min > 0.0 ? "[" + CLI::detail::to_string(min) : std::string("(0")) + ", " +
                 CLI::detail::to_string(max) + "], got '" + s + "'";
        return std::string();
      },
      name);
}

// Every floating-point option of every command is a finite number: NaN and infinities are refused before any command
// runs (`simulate --timestep nan` crashed, `--kp nan` wrote nulls with exit 0). Applied to the whole command tree
// once, after registration, so that options added later are covered too; an option's own range check adds to it.
inline CLI::Validator finiteNumber() {
  return CLI::Validator(
      [](std::string& s) {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v)) return "must be a finite number, got '" + s + "'";
        return std::string();
      },
      "FINITE");
}
inline void requireFiniteNumbers(CLI::App& app) {
  for (CLI::Option* option : app.get_options())
    if (option->get_type_name().rfind("FLOAT", 0) == 0) option->check(finiteNumber());
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) requireFiniteNumbers(*sub);
}

// Seconds in (0, max].
inline CLI::Validator seconds(double max) { return positiveNumber(max, "a number of seconds", "SECONDS"); }

// A finite-difference step in [1e-10, 1]: `--fd-step inf` or 0 gave JSON nulls with exit 0, and a step below double
// resolution (1e-300) an all-zero Jacobian: q + h rounds to q. Below 1e-10 the central difference is rounding noise
// for any state of order one (its error is about eps / h = 2e-6 there).
inline CLI::Validator fdStep() { return positiveNumber(1.0, "a finite-difference step", "STEP", 1e-10); }

}  // namespace cmtm::cli
