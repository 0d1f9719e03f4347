#include "yaml_fields.hpp"

#include <numbers>

namespace cfw::yaml {

YAML::Node load(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}: malformed YAML: {}", file, e.mark.line + 1, e.msg));
  }
}

void check_keys(const Context& c, const YAML::Node& map, const std::string& field,
                std::initializer_list<const char*> allowed) {
  if (!map.IsMap()) c.fail(map, field, "expected a mapping of keys to values");
  for (const auto& entry : map) {
    if (!entry.first.IsScalar())
      c.fail(entry.first, field.empty() ? "(top level)" : field, "expected field names, got a list or mapping as a key");
    const std::string key = entry.first.Scalar();
    bool known = false;
    std::vector<std::string> names;
    for (const char* name : allowed) {
      known = known || key == name;
      names.emplace_back(name);
    }
    if (!known) {
      const std::string suggestion = closest_match(key, names);
      c.fail(entry.first, field.empty() ? key : field + "." + key,
             fmt::format("unknown field{}; expected one of {}",
                         suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion),
                         fmt::join(names, ", ")));
    }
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
