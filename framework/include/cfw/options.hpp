// Declared plugin options: one table per plugin drives validation, help text and docs.
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cfw {

enum class OptionType { boolean, integer, real, text, choice, real_list };

// The values an integer, real or real-list option (each entry) accepts, checked by Options::parse
// so that plugins need not: min <= value <= max, or min < value when min_open.
struct OptionRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
};
inline OptionRange at_least(double min, double max = std::numeric_limits<double>::infinity()) {
  return {min, max, false};
}
inline OptionRange above(double min, double max = std::numeric_limits<double>::infinity()) { return {min, max, true}; }

// A text option that names a file the plugin (or its back-end) reads or writes: the kernel checks
// it against every output before any work (OutputTransaction::add_plugin_files).
enum class FileRole { none, input, output };

struct OptionSpec {
  std::string name;
  OptionType type = OptionType::text;
  std::string default_value;         // as the user would write it
  std::string help;
  std::vector<std::string> choices;  // for OptionType::choice
  OptionRange range;                 // for integer, real and real_list
  FileRole file = FileRole::none;
};

std::string to_string(OptionType type);
// "[0, 1e+09]", "(0, inf)"; empty when the range is unlimited.
std::string to_string(const OptionRange& range);

using OptionAssignments = std::vector<std::pair<std::string, std::string>>;

// Splits "key=value" (throws OptionError naming `what` when there is no '=').
std::pair<std::string, std::string> parse_assignment(const std::string& text, const std::string& what);

// Option values checked against a spec table. Keys of the form "<prefix>.<name>" where prefix is
// the plugin's native prefix (e.g. "ipopt") are kept aside for the plugin to check against its
// back-end's own registry. Opaque (every plugin is made with one): one shared pointer to values
// only libcfw sees, every member out of line; copies share them. A default Options has none.
class Options {
 public:
  Options() = default;
  // Throws OptionError naming `owner`, the key and the valid keys (with a suggestion).
  static Options parse(const std::string& owner, const std::vector<OptionSpec>& specs,
                       const OptionAssignments& given, const std::string& native_prefix = "");

  bool boolean(const std::string& name) const;
  long integer(const std::string& name) const;
  double real(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  std::vector<double> real_list(const std::string& name) const;
  // A real list of one value for every item or one per item (per-joint weights, per-link budgets),
  // `count` values either way; otherwise OptionError naming the option, `item` ("joint") and count.
  std::vector<double> real_list(const std::string& name, std::size_t count, const std::string& item) const;
  bool is_given(const std::string& name) const;  // set by the user, not defaulted
  const OptionAssignments& native() const;      // keys without the prefix
  const std::string& owner() const;

 private:
  struct State;
  const State& state() const;
  const std::string& raw(const std::string& name) const;
  std::shared_ptr<const State> state_;
};

}  // namespace cfw
