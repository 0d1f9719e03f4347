#include <cfw/error.hpp>
#include <cfw/options.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace cfw {

std::string to_string(OptionType type) {
  switch (type) {
    case OptionType::boolean: return "bool";
    case OptionType::integer: return "int";
    case OptionType::real: return "real";
    case OptionType::text: return "string";
    case OptionType::choice: return "choice";
    case OptionType::real_list: return "real list";
  }
  return "?";
}

std::string to_string(const OptionRange& range) {
  if (range.min == -std::numeric_limits<double>::infinity() && range.max == std::numeric_limits<double>::infinity())
    return "";
  return fmt::format("{}{:g}, {:g}{}", range.min_open ? "(" : "[", range.min, range.max,
                     range.max == std::numeric_limits<double>::infinity() ? ")" : "]");
}

std::pair<std::string, std::string> parse_assignment(const std::string& text, const std::string& what) {
  const auto equals = text.find('=');
  if (equals == std::string::npos || equals == 0)
    throw OptionError(fmt::format("{}: '{}' is not of the form key=value", what, text));
  return {text.substr(0, equals), text.substr(equals + 1)};
}

namespace {

bool parse_bool(const std::string& text, bool& value) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return value = true, true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return value = false, true;
  return false;
}

bool parse_real(const std::string& text, double& value) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

bool parse_integer(const std::string& text, long& value) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && ptr == end;
}

bool parse_real_list(const std::string& text, std::vector<double>& values) {
  values.clear();
  std::size_t begin = 0;
  while (true) {
    const auto comma = text.find(',', begin);
    double value = 0;
    if (!parse_real(text.substr(begin, comma - begin), value)) return false;
    values.push_back(value);
    if (comma == std::string::npos) return true;
    begin = comma + 1;
  }
}

bool in_range(const OptionRange& range, double value) {
  return (range.min_open ? value > range.min : value >= range.min) && value <= range.max;
}

// The declared range, checked here for every plugin (docs/plugins.md).
std::string out_of_range_reason(const OptionRange& range, const std::vector<double>& values) {
  for (const double value : values)
    if (!in_range(range, value))
      return values.size() == 1 ? fmt::format("out of range: expected a value in {}", to_string(range))
                                : fmt::format("out of range: {:g} is not in {}", value, to_string(range));
  return "";
}

// Checks one value against its spec; returns an empty string or the reason it is invalid.
std::string invalid_reason(const OptionSpec& spec, const std::string& value) {
  bool b;
  long i;
  double r;
  std::vector<double> list;
  switch (spec.type) {
    case OptionType::boolean: return parse_bool(value, b) ? "" : "expected true or false";
    case OptionType::integer:
      if (!parse_integer(value, i)) return "expected an integer";
      return out_of_range_reason(spec.range, {static_cast<double>(i)});
    case OptionType::real:
      if (!parse_real(value, r)) return "expected a finite number";
      return out_of_range_reason(spec.range, {r});
    case OptionType::real_list:
      if (!parse_real_list(value, list)) return "expected finite numbers separated by commas";
      return out_of_range_reason(spec.range, list);
    case OptionType::choice:
      for (const auto& choice : spec.choices)
        if (choice == value) return "";
      return fmt::format("expected one of {}", fmt::join(spec.choices, ", "));
    case OptionType::text: return "";
  }
  return "unknown option type";
}

}  // namespace

struct Options::State {
  std::string owner;
  std::map<std::string, std::string> values;
  std::map<std::string, bool> given;
  OptionAssignments native;
};

// A default Options (no state yet) reads as one with no options.
const Options::State& Options::state() const {
  static const State none;
  return state_ ? *state_ : none;
}
const OptionAssignments& Options::native() const { return state().native; }
const std::string& Options::owner() const { return state().owner; }

Options Options::parse(const std::string& owner, const std::vector<OptionSpec>& specs,
                       const OptionAssignments& given, const std::string& native_prefix) {
  const auto state = std::make_shared<State>();
  State& options = *state;
  options.owner = owner;
  for (const auto& spec : specs) {
    options.values[spec.name] = spec.default_value;
    options.given[spec.name] = false;
  }
  std::vector<std::string> names;
  for (const auto& spec : specs) names.push_back(spec.name);

  for (const auto& [key, value] : given) {
    if (!native_prefix.empty() && key.rfind(native_prefix + ".", 0) == 0) {
      options.native.emplace_back(key.substr(native_prefix.size() + 1), value);
      continue;
    }
    const OptionSpec* spec = nullptr;
    for (const auto& candidate : specs)
      if (candidate.name == key) spec = &candidate;
    if (spec == nullptr) {
      const std::string suggestion = closest_match(key, names);
      throw OptionError(fmt::format(
          "{}: unknown option '{}'{}; valid options: {}{}", owner, printable(key),
          suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion),
          names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", ")),
          native_prefix.empty() ? "" : fmt::format(", and {}.<name> for the back-end's own", native_prefix)));
    }
    if (options.given[key])
      throw OptionError(fmt::format("{}: option {} is given more than once", owner, key));
    if (const std::string reason = invalid_reason(*spec, value); !reason.empty())
      throw OptionError(fmt::format("{}: option {}={} is invalid: {}", owner, key, printable(value), reason));
    options.values[key] = value;
    options.given[key] = true;
  }
  Options parsed;
  parsed.state_ = state;
  return parsed;
}

namespace {

// A value that does not parse as its type: given values were checked by parse(), so this is a
// plugin's own declared default (an empty one: a required option read without is_given) -- the
// plugin's fault (exit 3), not the user's.
[[noreturn]] void invalid_default(const std::string& owner, const std::string& name, const std::string& value,
                                  const char* expected) {
  throw PluginError(fmt::format("{}: the plugin's declared default of option {} ('{}') is not {} (a bug in the plugin, "
                                "not in the options given)",
                                owner, name, printable(value), expected));
}

}  // namespace

const std::string& Options::raw(const std::string& name) const {
  const auto found = state().values.find(name);
  if (found == state().values.end())
    throw OptionError(fmt::format("{}: option '{}' is not declared", owner(), name));
  return found->second;
}

bool Options::boolean(const std::string& name) const {
  bool value = false;
  if (!parse_bool(raw(name), value)) invalid_default(owner(), name, raw(name), "a bool");
  return value;
}

long Options::integer(const std::string& name) const {
  long value = 0;
  if (!parse_integer(raw(name), value)) invalid_default(owner(), name, raw(name), "an integer");
  return value;
}

double Options::real(const std::string& name) const {
  double value = 0;
  if (!parse_real(raw(name), value)) invalid_default(owner(), name, raw(name), "a finite number");
  return value;
}

const std::string& Options::text(const std::string& name) const { return raw(name); }

std::vector<double> Options::real_list(const std::string& name) const {
  std::vector<double> values;
  if (!parse_real_list(raw(name), values)) invalid_default(owner(), name, raw(name), "a list of finite numbers");
  return values;
}

std::vector<double> Options::real_list(const std::string& name, std::size_t count, const std::string& item) const {
  std::vector<double> values = real_list(name);
  if (values.size() == 1) return std::vector<double>(count, values.front());
  if (values.size() != count)
    throw OptionError(fmt::format("{}: option {}={} is invalid: expected one value or one per {} ({}), got {}", owner(),
                                  name, printable(raw(name)), item, count, values.size()));
  return values;
}

bool Options::is_given(const std::string& name) const {
  raw(name);
  return state().given.at(name);
}

}  // namespace cfw
