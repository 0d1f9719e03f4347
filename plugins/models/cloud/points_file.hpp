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
// Header-only like point_set.hpp (the plugins link yaml-cpp themselves; the file is read, parsed
// and its fields checked by the kernel's cfw/yaml.hpp).
#pragma once

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/robot.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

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

// Reads and checks the file's syntax; the robot is checked later by check_against.
inline PointsFile read_points_file(const std::string& plugin, const std::string& path) {
  const yaml::Context c{path, fmt::format("model {}: ", plugin)};
  YAML::Node root;
  try {
    root = load_yaml_file(path, "point");
  } catch (const InputError& e) {
    throw InputError(fmt::format("model {}: {}", plugin, e.what()));
  }
  if (!root || root.IsNull()) throw InputError(fmt::format("model {}: {}: empty file; expected a 'links' list", plugin, path));
  yaml::check_keys(c, root, "", {"links"});
  const YAML::Node links = yaml::required(c, root, "", "links");
  if (!links.IsSequence()) c.fail(links, "links", "expected a list with one entry per link");
  PointsFile file;
  file.path = path;
  file.links_line = links.Mark().line + 1;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const YAML::Node entry = links[i];
    const std::string field = fmt::format("links[{}]", i);
    yaml::check_keys(c, entry, field, {"name", "points"});
    PointsFile::Entry e;
    e.line = entry.Mark().line + 1;
    if (const YAML::Node name = entry["name"]) {
      e.name = yaml::text(c, name, field + ".name");
      e.name_line = name.Mark().line + 1;
    }
    const YAML::Node points = yaml::required(c, entry, field, "points");
    if (!points.IsSequence()) c.fail(points, field + ".points", "expected a list of [x, y, z] positions (m)");
    for (std::size_t j = 0; j < points.size(); ++j)
      e.points.push_back(yaml::vector3(c, points[j], fmt::format("{}.points[{}]", field, j)));
    file.links.push_back(std::move(e));
  }
  return file;
}

}  // namespace cfw::point_set
