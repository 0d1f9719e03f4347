// Reading YAML input files: the robot, trajectory, task, case and point files all go through
// these, so that each refuses what yaml-cpp would accept silently, and every error names the file,
// the line and the field, e.g. "robot.yaml:7: links[1].mass: must be finite, got '.nan'". Needs
// yaml-cpp: a program or plugin that includes this header links yaml-cpp itself (as cfw's CLI and
// the cloud and counterweight models do).
#pragma once

#include <cfw/types.hpp>

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace cfw {

// The parsed document of `text` (read from `source`, for messages). Throws InputError naming the
// source and line for malformed YAML, a document nested deeper than the parser allows, and a key
// given twice in one mapping (yaml-cpp would keep the first silently): both lines are named.
YAML::Node parse_yaml(const std::string& text, const std::string& source);

// parse_yaml of the file, read with read_text_file (regular files of at most 64 MiB only).
YAML::Node load_yaml_file(const std::string& path, const char* what);

// Field readers. `field` is the path of the node for messages ("links[1].com"); each throws
// InputError "[prefix]file:line: field: what" (text from the file escaped with printable()).
namespace yaml {

struct Context {
  explicit Context(std::string file_name, std::string message_prefix = "")
      : file(std::move(file_name)), prefix(std::move(message_prefix)) {}
  std::string file;
  std::string prefix;  // before the file in messages, e.g. "model cloud: " (a plugin names itself)
  // "file:line: field", for messages raised later or elsewhere.
  std::string at(const YAML::Node& node, const std::string& field) const;
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& what) const;
};

// A mapping's key as text; a list or mapping as a key is refused ("expected <names>, got a list ...").
std::string key_text(const Context& c, const YAML::Node& key, const std::string& field, const char* names);
// Rejects keys of a mapping that are not in `allowed` (catches typos, suggesting the closest).
void check_keys(const Context& c, const YAML::Node& map, const std::string& field, const std::vector<std::string>& allowed);
YAML::Node required(const Context& c, const YAML::Node& map, const std::string& parent, const char* key);
double real(const Context& c, const YAML::Node& node, const std::string& field);  // finite
long integer(const Context& c, const YAML::Node& node, const std::string& field);
std::string text(const Context& c, const YAML::Node& node, const std::string& field);
Vector3 vector3(const Context& c, const YAML::Node& node, const std::string& field);
// The optional `angle_unit` field of a mapping: radians per unit (deg, the default, or rad).
double angle_scale(const Context& c, const YAML::Node& map);
// A value that may be absent: `fallback` then.
double real_or(const Context& c, const YAML::Node& map, const std::string& parent, const char* key, double fallback);

}  // namespace yaml

}  // namespace cfw
