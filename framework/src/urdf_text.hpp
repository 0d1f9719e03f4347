// Pieces of URDF text shared by the URDF writer and the MJCF reader (which converts to URDF).
#pragma once

#include <cfw/robot.hpp>

#include <string>

namespace cfw::detail {

std::string urdf_origin(const Placement& placement);  // <origin xyz=".." rpy=".."/>
std::string urdf_escaped(const std::string& text);    // for attribute values

}  // namespace cfw::detail
