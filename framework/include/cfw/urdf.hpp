// URDF robots (read with urdfdom): a serial chain of revolute, continuous and prismatic joints,
// chosen in a tree with --tip/--base. Fixed and locked joints are merged into their parent link;
// closed loops are refused.
#pragma once

#include <cfw/robot.hpp>

#include <string>
#include <vector>

namespace cfw {

// What a robot read from URDF keeps so that a design can be written back into the same file.
struct UrdfOrigin {
  std::string text;                              // the file as read
  std::vector<std::string> link_names;           // per cfw link: the URDF link its joint moves
  std::vector<std::vector<std::string>> merged;  // per cfw link: URDF links fixed to it
};

// Throws InputError naming the file, the line and the URDF link or joint. In a tree of joints,
// `selection` picks the chain (see ChainSelection); the joints off it are held and their links
// merged into the chain link they hang from.
// URDF has no gravity: `root_gravity` is taken in the root link's frame (MJCF gives its own).
// `geometry`: which elements give each link's geometry (links merged into a chain link bring
// theirs, transformed); mesh paths are relative to `source_name`'s folder.
Robot parse_urdf(const std::string& text, const std::string& source_name, const ChainSelection& selection = {},
                 const Vector3& root_gravity = Vector3(0, 0, -9.81), const GeometryOptions& geometry = {});

// The robot as URDF. For a robot read from URDF: its own file with only <inertial> elements
// changed (each moving link gets the link's mass properties; the links merged into it lose
// theirs, since it carries their mass now). Otherwise a URDF with one link per joint frame.
std::string to_urdf(const Robot& robot);

}  // namespace cfw
