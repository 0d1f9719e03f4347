// The per-link point file of the cloud (point positions) and counterweight (mounting positions)
// models. Every error names the file, the line and the field, e.g.
//   points.yaml:7: links[1].points[2][0]: expected a number, got 'x'
//
//   # positions in each link's frame L_i (F_{i+1} in standard DH), metres
//   links:                      # one entry per link of the robot, base to tip
//     - name: link1             # optional; when given, must be the robot's name for that link
//       points:                 # a list of [x, y, z]; may be empty for counterweight
//         - [0.1, 0, -0.05]
//         - [-0.1, 0, -0.05]
//     - points: []
//
// Header-only like point_set.hpp (the plugins link yaml-cpp themselves; the file is read and
// parsed by the kernel's load_yaml_file, the field helpers below are this format's own).
#pragma once

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/robot.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace cfw::point_set {

struct PointsFile {
  struct Entry {
    std::optional<std::string> name;
    int line = 0;       // of the entry (1-based)
    int name_line = 0;  // of its name
    std::vector<Vector3> points;
  };
  std::string path;
  int links_line = 0;
  std::vector<Entry> links;

  // "file:line" of link i's entry, for messages.
  std::string where(Index link) const { return fmt::format("{}:{}", path, links.at(static_cast<std::size_t>(link)).line); }

  // Checks the entry count and the names against the robot (InputError naming file, line, field).
  void check_against(const Robot& robot, const std::string& plugin) const {
    if (static_cast<Index>(links.size()) != robot.joint_count())
      throw InputError(fmt::format("model {}: {}:{}: links: {} entries, but the robot '{}' has {} links (one entry per "
                                   "link, base to tip)",
                                   plugin, path, links_line, links.size(), robot.name, robot.joint_count()));
    for (std::size_t i = 0; i < links.size(); ++i)
      if (links[i].name && *links[i].name != robot.links[i].name)
        throw InputError(fmt::format("model {}: {}:{}: links[{}].name: '{}', but the robot's link {} is '{}'", plugin, path,
                                     links[i].name_line, i, *links[i].name, i + 1, robot.links[i].name));
  }
};

namespace detail {

struct Reader {
  std::string plugin, path;
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
    const auto mark = node.Mark();
    const std::string line = mark.line >= 0 ? fmt::format(":{}", mark.line + 1) : "";
    throw InputError(fmt::format("model {}: {}{}: {}: {}", plugin, path, line, printable(field), printable(what)));
  }
  void check_keys(const YAML::Node& map, const std::string& field, const std::vector<std::string>& allowed) const {
    if (!map.IsMap()) fail(map, field.empty() ? "(top level)" : field, "expected a mapping of keys to values");
    for (const auto& entry : map) {
      if (!entry.first.IsScalar())
        fail(entry.first, field.empty() ? "(top level)" : field, "expected field names, got a list or mapping as a key");
      const std::string key = entry.first.Scalar();
      bool known = false;
      for (const auto& name : allowed) known = known || key == name;
      if (!known) {
        const std::string suggestion = closest_match(key, allowed);
        fail(entry.first, field.empty() ? key : field + "." + key,
             fmt::format("unknown field{}; expected one of {}",
                         suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion),
                         fmt::join(allowed, ", ")));
      }
    }
  }
  double real(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(node, field, "expected a number");
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, field, fmt::format("expected a number, got '{}'", node.Scalar()));
    }
    if (!std::isfinite(value)) fail(node, field, fmt::format("must be finite, got '{}'", node.Scalar()));
    return value;
  }
};

}  // namespace detail

// Reads and checks the file's syntax; the robot is checked later by check_against.
inline PointsFile read_points_file(const std::string& plugin, const std::string& path) {
  const detail::Reader r{plugin, path};
  YAML::Node root;
  try {
    root = load_yaml_file(path, "point");
  } catch (const InputError& e) {
    throw InputError(fmt::format("model {}: {}", plugin, e.what()));
  }
  if (!root || root.IsNull()) throw InputError(fmt::format("model {}: {}: empty file; expected a 'links' list", plugin, path));
  r.check_keys(root, "", {"links"});
  const YAML::Node links = root["links"];
  if (!links) r.fail(root, "links", "missing required field");
  if (!links.IsSequence()) r.fail(links, "links", "expected a list with one entry per link");
  PointsFile file;
  file.path = path;
  file.links_line = links.Mark().line + 1;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const YAML::Node entry = links[i];
    const std::string field = fmt::format("links[{}]", i);
    r.check_keys(entry, field, {"name", "points"});
    PointsFile::Entry e;
    e.line = entry.Mark().line + 1;
    if (const YAML::Node name = entry["name"]) {
      if (!name.IsScalar()) r.fail(name, field + ".name", "expected a string");
      e.name = name.Scalar();
      e.name_line = name.Mark().line + 1;
    }
    const YAML::Node points = entry["points"];
    if (!points) r.fail(entry, field + ".points", "missing required field");
    if (!points.IsSequence()) r.fail(points, field + ".points", "expected a list of [x, y, z] positions (m)");
    for (std::size_t j = 0; j < points.size(); ++j) {
      const YAML::Node point = points[j];
      const std::string point_field = fmt::format("{}.points[{}]", field, j);
      if (!point.IsSequence() || point.size() != 3) r.fail(point, point_field, "expected a list of three numbers [x, y, z] (m)");
      e.points.emplace_back(r.real(point[0], point_field + "[0]"), r.real(point[1], point_field + "[1]"),
                            r.real(point[2], point_field + "[2]"));
    }
    file.links.push_back(std::move(e));
  }
  return file;
}

}  // namespace cfw::point_set
