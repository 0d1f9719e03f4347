// MJCF robots (MuJoCo's XML), read through MuJoCo's own compiler: the compiled body tree, hinge and
// slide joints with their axes and ranges, each body's mass, inertial frame and principal inertia,
// and the model's gravity. The chain is chosen as in a URDF tree (ChainSelection).
#pragma once

#include <cfw/robot.hpp>

#include <string>

namespace cfw {

// Throws InputError naming the file: MuJoCo's own message, or what cfw cannot take (a body with
// several joints, a ball or free joint on the chain). `geometry` chooses the geoms read as link
// geometry: colliding ones (collision), the others (visual), or none (docs/geometry.md).
Robot load_mjcf(const std::string& path, const ChainSelection& selection = {}, const GeometryOptions& geometry = {});

// The robot as MJCF (--mjcf-out): one body per link, at its joint frame after the motion, with a
// hinge or slide joint about or along the body's z axis, the file's position limits as range, the
// link's inertial in principal axes, the robot's gravity, and a joint equality per mimic joint.
// MuJoCo compiles it to the same reactions (data/robots/puma560.xml is this of puma560.yaml).
std::string to_mjcf(const Robot& robot);

}  // namespace cfw
