// The YAML reader every input file goes through, and its field readers (cfw/yaml.hpp).
#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

namespace cfw::yaml {

namespace {

// yaml-cpp's parser stops at this depth (nodes from the root to the deepest value, inclusive)
// with the message "bad file".
constexpr int kYamlDepthLimit = 500;

std::string line_of(const YAML::Mark& mark) { return mark.line >= 0 ? fmt::format(":{}", mark.line + 1) : ""; }

// Every mapping of the document, with the path to it for messages; an explicit stack, since a
// document may be nested up to the parser's limit. Each collection is visited once: an alias is
// the anchored node itself (same position in the text), and visiting it again per alias would
// take exponential time on a "billion laughs" document.
void refuse_duplicate_keys(const YAML::Node& root, const std::string& source) {
  // Nodes are only ever copy-constructed here: assigning a YAML::Node (as sorting or swapping
  // would) writes into the node it refers to, i.e. into the document.
  std::vector<std::pair<YAML::Node, std::string>> pending{{root, ""}};
  std::set<std::pair<int, bool>> visited;  // (position, is a map) of the collections seen
  while (!pending.empty()) {
    const auto [node, path] = pending.back();
    pending.pop_back();
    if (!node.IsSequence() && !node.IsMap()) continue;
    if (!visited.emplace(node.Mark().pos, node.IsMap()).second) continue;
    std::vector<std::pair<YAML::Node, std::string>> children;
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) children.emplace_back(node[i], fmt::format("{}[{}]", path, i));
    } else {
      std::map<std::string, int> first_line;  // scalar keys only: check_keys refuses the others
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) continue;
        const std::string& key = entry.first.Scalar();
        const std::string field = path.empty() ? key : path + "." + key;
        const int line = entry.first.Mark().line + 1;
        if (const auto [earlier, inserted] = first_line.emplace(key, line); !inserted)
          throw InputError(fmt::format("{}:{}: {}: duplicate key '{}' (first given at line {}); give each key once",
                                       source, line, printable(field), printable(key), earlier->second));
        children.emplace_back(entry.second, field);
      }
    }
    for (auto child = children.rbegin(); child != children.rend(); ++child) pending.emplace_back(*child);  // document order
  }
}

}  // namespace

}  // namespace cfw::yaml

namespace cfw {

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(fmt::format("{}{}: malformed YAML: nested deeper than {} levels (the YAML reader's limit)", source,
                                 yaml::line_of(e.mark), yaml::kYamlDepthLimit - 1));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}{}: malformed YAML: {}", source, yaml::line_of(e.mark), printable(e.msg)));
  }
  yaml::refuse_duplicate_keys(root, source);
  return root;
}

YAML::Node load_yaml_file(const std::string& path, const char* what) { return parse_yaml(read_text_file(path, what), path); }

}  // namespace cfw

namespace cfw::yaml {

std::string Context::at(const YAML::Node& node, const std::string& field) const {
  return fmt::format("{}{}: {}", file, line_of(node.Mark()), field);
}

void Context::fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
  // Fields and what holds text from the file: escaped (printable) like every echo of a file.
  throw InputError(fmt::format("{}{}: {}", prefix, printable(at(node, field)), printable(what)));
}

std::string key_text(const Context& c, const YAML::Node& key, const std::string& field, const char* names) {
  if (!key.IsScalar())
    c.fail(key, field.empty() ? "(top level)" : field, fmt::format("expected {}, got a list or mapping as a key", names));
  return key.Scalar();
}

void check_keys(const Context& c, const YAML::Node& map, const std::string& field, const std::vector<std::string>& allowed) {
  if (!map.IsMap()) c.fail(map, field.empty() ? "(top level)" : field, "expected a mapping of keys to values");
  for (const auto& entry : map) {
    const std::string key = key_text(c, entry.first, field, "field names");
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::string suggestion = closest_match(key, allowed);
    c.fail(entry.first, field.empty() ? key : field + "." + key,
           fmt::format("unknown field{}; expected one of {}",
                       suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion), fmt::join(allowed, ", ")));
  }
}

YAML::Node required(const Context& c, const YAML::Node& map, const std::string& parent, const char* key) {
  const YAML::Node node = map[key];
  if (!node) c.fail(map, parent.empty() ? key : parent + "." + key, "missing required field");
  return node;
}

double real(const Context& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) c.fail(node, field, "expected a number");
  double value = 0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(node, field, fmt::format("expected a number, got '{}'", node.Scalar()));
  }
  if (!std::isfinite(value)) c.fail(node, field, fmt::format("must be finite, got '{}'", node.Scalar()));
  return value;
}

long integer(const Context& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) c.fail(node, field, "expected an integer");
  try {
    return node.as<long>();
  } catch (const YAML::Exception&) {
    c.fail(node, field, fmt::format("expected an integer, got '{}'", node.Scalar()));
  }
}

std::string text(const Context& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) c.fail(node, field, "expected a string");
  return node.Scalar();
}

Vector3 vector3(const Context& c, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence() || node.size() != 3) c.fail(node, field, "expected a list of three numbers");
  return {real(c, node[0], field + "[0]"), real(c, node[1], field + "[1]"), real(c, node[2], field + "[2]")};
}

double angle_scale(const Context& c, const YAML::Node& map) {
  const YAML::Node unit = map["angle_unit"];
  if (!unit) return std::numbers::pi / 180;
  const std::string name = text(c, unit, "angle_unit");
  if (name == "deg") return std::numbers::pi / 180;
  if (name != "rad") c.fail(unit, "angle_unit", fmt::format("expected deg or rad, got '{}'", name));
  return 1;
}

double real_or(const Context& c, const YAML::Node& map, const std::string& parent, const char* key, double fallback) {
  const YAML::Node node = map[key];
  return node ? real(c, node, parent.empty() ? std::string(key) : parent + "." + key) : fallback;
}

}  // namespace cfw::yaml
