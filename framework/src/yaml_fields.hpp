// Reading YAML fields with errors that name the file, line and field (private to libcfw).
#pragma once

#include <cfw/error.hpp>
#include <cfw/types.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <cfw/yaml.hpp>

#include <cmath>
#include <initializer_list>
#include <string>

namespace cfw::yaml {

struct Context {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
    const auto mark = node.Mark();
    const std::string line = mark.line >= 0 ? fmt::format(":{}", mark.line + 1) : "";
    // Fields and what holds text from the file: escaped (printable) like every echo of a file.
    throw InputError(fmt::format("{}{}: {}: {}", file, line, printable(field), printable(what)));
  }
};

// Rejects keys of a mapping that are not in `allowed` (catches typos).
void check_keys(const Context& c, const YAML::Node& map, const std::string& field,
                std::initializer_list<const char*> allowed);
YAML::Node required(const Context& c, const YAML::Node& map, const std::string& parent, const char* key);
double real(const Context& c, const YAML::Node& node, const std::string& field);
long integer(const Context& c, const YAML::Node& node, const std::string& field);
std::string text(const Context& c, const YAML::Node& node, const std::string& field);
Vector3 vector3(const Context& c, const YAML::Node& node, const std::string& field);
// The optional `angle_unit` field of a mapping: radians per unit (deg, the default, or rad).
double angle_scale(const Context& c, const YAML::Node& map);
// A value that may be absent: `fallback` then.
double real_or(const Context& c, const YAML::Node& map, const std::string& parent, const char* key, double fallback);

}  // namespace cfw::yaml
