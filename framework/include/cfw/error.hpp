// Exceptions for set-up faults. Numerical outcomes never throw: they go into solver::Summary.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace cfw {

// Base of every cfw exception; lives in libcfw so that its type_info is unique across plugins.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  ~Error() override;
};

// A robot, trajectory or command-line input that cannot be used (file, line and field named).
class InputError : public Error {
 public:
  explicit InputError(const std::string& message);
  ~InputError() override;
};

// An option key or value that a plugin or the kernel does not accept.
class OptionError : public InputError {
 public:
  explicit OptionError(const std::string& message);
  ~OptionError() override;
};

// A plugin that cannot be found, loaded or trusted (file named).
class PluginError : public Error {
 public:
  explicit PluginError(const std::string& message);
  ~PluginError() override;
};

// Thrown by Problem's evaluations once the time limit of a solve has passed: the kernel's stop
// for solvers that do not keep to the limit themselves. Solver plugins let it through (as every
// cfw::Error); the kernel then reports the best point evaluated (docs/errors.md, "Misbehaving plugins").
class TimeLimitReached : public Error {
 public:
  explicit TimeLimitReached(const std::string& message);
  ~TimeLimitReached() override;
};

// Suggests the closest of `candidates` to `word` ("" when none is close), for "did you mean".
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

// `text` (from a plugin or an input file) safe to print on a terminal: control characters (C0,
// DEL, C1) and bytes that are not UTF-8 become \n, \t, \r or \xNN, so that garbage or a
// crafted name cannot move the cursor, colour the output or fake an "error:" line. Printable text
// is kept as it is (so escaping twice changes nothing), valid UTF-8 other than controls too.
std::string printable(std::string_view text);

}  // namespace cfw
