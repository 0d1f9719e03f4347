// Link geometry: the space a link's material may occupy (issue 13). Read from URDF <collision> or
// <visual> elements or the native YAML `geometry:` list; used by `cfw analyze` (does the stated
// inertia fit inside it?) and by models that place mass inside it (voxels).
#pragma once

#include <cfw/placement.hpp>
#include <cfw/types.hpp>

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace cfw {

// One primitive or mesh, placed in the link frame L_i. A link's geometry is the union of its shapes.
struct Shape {
  enum class Kind { box, cylinder, sphere, mesh };
  Kind kind = Kind::box;
  Placement placement;                  // the shape's frame in L_i (URDF <origin>)
  Vector3 size = Vector3::Zero();       // box: full edge lengths; cylinder: (radius, radius, length
                                        // along the shape's z); sphere: (radius, radius, radius)
  std::vector<Vector3> vertices;        // mesh: in the shape frame, scale applied
  std::vector<Eigen::Vector3i> triangles;
  bool closed = true;                   // mesh: every edge is shared by exactly two triangles
  std::string source;                   // what the file said (URI, or "box 0.1 0.2 0.3"), for messages
};

struct LinkGeometry {
  std::vector<Shape> shapes;
  std::string origin;  // "collision", "visual", "geometry:" (YAML), "paper box"; empty: none
  bool empty() const { return shapes.empty(); }
  // In L_i. A point is inside when it is inside any shape (meshes: robust inside test for closed
  // meshes; the documented fallback for open ones).
  bool contains(const Vector3& point) const;
  Eigen::AlignedBox3d bounds() const;  // axis-aligned in L_i
};

// The cells of a regular grid (edge `size`, axis-aligned in L_i) whose centres lie inside a geometry.
struct VoxelGrid {
  double size = 0;                 // m
  std::vector<Vector3> centres;    // in L_i
  double volume() const { return static_cast<double>(centres.size()) * size * size * size; }
};
// Throws InputError (naming `what`) when the grid would exceed the memory limit (estimated first).
VoxelGrid voxelize(const LinkGeometry& geometry, double resolution, const std::string& what);

}  // namespace cfw
