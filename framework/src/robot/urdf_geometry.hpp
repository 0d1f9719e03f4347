// A URDF link's <collision> or <visual> elements as link geometry (issue 13).
#pragma once

#include <cfw/geometry.hpp>

#include <urdf_model/link.h>

#include <string>
#include <vector>

namespace cfw {

// Appends the shapes of `link` (a URDF link whose frame sits at `frame` in the chain link's frame)
// to `geometry`. `where` names the link in messages ("arm.urdf:12: link 'forearm'"); mesh URIs are
// resolved against `base_directory` (the URDF's). Open meshes add a warning.
void append_urdf_geometry(const urdf::Link& link, const Placement& frame, const GeometryOptions& options,
                          const std::string& base_directory, const std::string& where, LinkGeometry& geometry,
                          std::vector<std::string>& warnings);

}  // namespace cfw
