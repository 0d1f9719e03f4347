// MJCF robots (MuJoCo's XML), read through MuJoCo's own compiler: the compiled body tree, hinge and
// slide joints with their axes and ranges, each body's mass, inertial frame and principal inertia,
// and the model's gravity. The chain is chosen as in a URDF tree (ChainSelection).
#pragma once

#include <cfw/robot.hpp>

#include <string>

namespace cfw {

// Throws InputError naming the file: MuJoCo's own message, or what cfw cannot take (a body with
// several joints, a ball or free joint on the chain).
Robot load_mjcf(const std::string& path, const ChainSelection& selection = {});

}  // namespace cfw
