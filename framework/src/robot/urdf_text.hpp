// Pieces of XML text shared by the URDF writer, the MJCF reader (which converts to URDF) and the
// MJCF writer.
#pragma once

#include <cfw/robot.hpp>

#include <string>

namespace cfw::detail {

std::string urdf_origin(const Placement& placement);  // <origin xyz=".." rpy=".."/>
std::string urdf_escaped(const std::string& text);    // for attribute values
std::string xml_comment_text(const std::string& text);  // escaped, and without "--"

}  // namespace cfw::detail
