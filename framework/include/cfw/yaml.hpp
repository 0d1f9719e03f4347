// Reading YAML input files: the robot, trajectory, task, case and point files all go through
// these, so that each refuses what yaml-cpp would accept silently. Needs yaml-cpp: a program or
// plugin that includes this header links yaml-cpp itself (as cfw's CLI and the cloud model do).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace cfw {

// The parsed document of `text` (read from `source`, for messages). Throws InputError naming the
// source and line for malformed YAML, a document nested deeper than the parser allows, and a key
// given twice in one mapping (yaml-cpp would keep the first silently): both lines are named.
YAML::Node parse_yaml(const std::string& text, const std::string& source);

// parse_yaml of the file, read with read_text_file (regular files of at most 64 MiB only).
YAML::Node load_yaml_file(const std::string& path, const char* what);

}  // namespace cfw
