// Checks for the CLI's numeric options. CLI11's PositiveNumber and NonNegativeNumber let NaN
// through (every comparison with it is false), and NaN then silently meant "no limit" or the
// default; these refuse it. Infinity passes where the option documents it (a time limit).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace cfw::cli {

inline CLI::Validator number_check(bool zero_allowed) {
  return CLI::Validator(
      [zero_allowed](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "expected a number, got '" + text + "'";
        if (std::isnan(value)) return "expected a number, got '" + text + "' (not a number)";
        if (zero_allowed ? value < 0 : value <= 0)
          return std::string("must be ") + (zero_allowed ? ">= 0" : "> 0") + ", got " + text;
        return "";
      },
      zero_allowed ? "NONNEGATIVE" : "POSITIVE");
}

// > 0, up to and including inf.
inline const CLI::Validator positive_number = number_check(false);
// >= 0, up to and including inf.
inline const CLI::Validator non_negative_number = number_check(true);

}  // namespace cfw::cli
