// Link geometry: the space a link's material may occupy (issue 13). Read from URDF <collision> or
// <visual> elements or the native YAML `geometry:` list; used by `cfw analyze` (does the stated
// inertia fit inside it?) and by models that place mass inside it (voxels).
#pragma once

#include <cfw/placement.hpp>
#include <cfw/types.hpp>

#include <Eigen/Geometry>
#include <string>
#include <utility>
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

  // In L_i. Meshes: exact for closed meshes (signed crossings of a ray, ties broken so that every
  // ray meets a closed surface consistently); open ones: generalized winding number >= 1/2
  // (Jacobson et al. 2013), the documented fallback.
  bool contains(const Vector3& point) const;
  Eigen::AlignedBox3d bounds() const;  // axis-aligned in L_i (cylinder: its box's corners)
  // m^3: exact for primitives and closed meshes; NaN for open meshes (no inside is defined).
  double volume() const;
  // "box 0.1 x 0.2 x 0.3 m", "mesh arm.stl (1200 triangles, closed)": for reports.
  std::string describe() const;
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

// Where a robot file's geometry comes from and how its mesh URIs are found (--geometry,
// --package-path; the environment variable CFW_PACKAGE_PATH, in the style of ROS_PACKAGE_PATH).
// The kernel's default reads none (a caller that needs geometry asks for it); the CLI's is collision.
struct GeometryOptions {
  enum class Elements { collision, visual, none };
  Elements elements = Elements::none;  // which URDF elements describe a link's geometry
  std::vector<std::pair<std::string, std::string>> package_paths;  // NAME, DIR: package://NAME/... is DIR/...
};
GeometryOptions::Elements geometry_elements(const std::string& name);  // "collision", "visual", "none"

// The file a mesh URI names: package://NAME/REST, file:///ABS, or a plain path (relative to
// `base_directory`, the robot file's). Throws InputError naming `what`, the URI and every place tried.
std::string resolve_mesh_uri(const std::string& uri, const std::string& base_directory, const GeometryOptions& options,
                             const std::string& what);

// A mesh file (STL, OBJ, DAE and whatever else assimp reads) as one mesh shape: vertices welded,
// `scale` applied, `closed` set. Throws InputError naming `what` and the file when it is
// unreadable, has no triangles, or is closed with zero volume.
Shape read_mesh(const std::string& file, const Vector3& scale, const std::string& what);

// The cells of a regular grid (edge `size`, axis-aligned in L_i) whose centres lie inside a geometry.
struct VoxelGrid {
  double size = 0;                 // m
  std::vector<Vector3> centres;    // in L_i
  double volume() const { return static_cast<double>(centres.size()) * size * size * size; }
};
// Throws InputError (naming `what`) when the grid would exceed the memory limit (estimated first).
VoxelGrid voxelize(const LinkGeometry& geometry, double resolution, const std::string& what);

// Can a link's stated inertia come from non-negative mass inside its geometry?
//  fits: non-negative point masses at voxel centres inside the geometry reproduce the ten inertial
//    parameters (a sufficient test: the masses are an explicit distribution);
//  cannot_fit: the parameters violate the exact conditions for the geometry's bounding ellipsoid
//    (pseudo-inertia J >= 0 and tr(Q J) >= 0, Wensing, Kim & Slotine 2017), so no distribution
//    inside the ellipsoid, let alone the geometry, has them;
//  undecided: neither (the grid is an inner approximation, the ellipsoid an outer one).
struct InertiaFit {
  enum class Verdict { fits, cannot_fit, undecided };
  Verdict verdict = Verdict::undecided;
  double residual = 0;           // of the grid fit, relative to mass * size^2
  double ellipsoid_margin = 0;   // min(eig J, tr(Q J)) / (mass * size^2): < 0 outside
  std::size_t grid_points = 0;   // voxel centres tried
  double grid_size = 0;          // m
  Vector3 ellipsoid_centre = Vector3::Zero();
  Matrix3 ellipsoid_shape = Matrix3::Zero();  // S: (x-c)^T S (x-c) <= 1
  std::string describe() const;  // "fits", "cannot fit (outside the bounding ellipsoid)", "undecided"
};
// `parameters`: the link's ten inertial parameters about L_i's origin (cfw::link_parameters).
// The grid has about `grid_points` cells in the geometry's bounding box.
InertiaFit check_inertia_fit(const LinkGeometry& geometry, const Eigen::Matrix<double, 10, 1>& parameters,
                             std::size_t grid_points = 4000);

}  // namespace cfw
