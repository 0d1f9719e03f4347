// A URDF link's <collision> or <visual> elements as link geometry (issue 13).
#include "urdf_geometry.hpp"

#include <cfw/error.hpp>

#include <Eigen/Geometry>
#include <fmt/format.h>

namespace cfw {

namespace {

Placement placement_of(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  return {Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix(),
          Vector3(pose.position.x, pose.position.y, pose.position.z)};
}

Shape shape_of(const urdf::Geometry& geometry, const GeometryOptions& options, const std::string& base_directory,
               const std::string& where) {
  Shape shape;
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const urdf::Vector3& dim = static_cast<const urdf::Box&>(geometry).dim;
      shape.kind = Shape::Kind::box;
      shape.size = Vector3(dim.x, dim.y, dim.z);
      shape.source = fmt::format("box {} {} {}", dim.x, dim.y, dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      shape.kind = Shape::Kind::cylinder;
      shape.size = Vector3(cylinder.radius, cylinder.radius, cylinder.length);
      shape.source = fmt::format("cylinder radius {} length {}", cylinder.radius, cylinder.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const double radius = static_cast<const urdf::Sphere&>(geometry).radius;
      shape.kind = Shape::Kind::sphere;
      shape.size = Vector3::Constant(radius);
      shape.source = fmt::format("sphere radius {}", radius);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
      const Vector3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      if (!(scale.minCoeff() > 0) || !scale.allFinite())
        throw InputError(fmt::format("{}: mesh '{}': scale must be three positive numbers, got {} {} {}", where,
                                     mesh.filename, scale.x(), scale.y(), scale.z()));
      shape = read_mesh(resolve_mesh_uri(mesh.filename, base_directory, options, where), scale, where);
      shape.source = mesh.filename;
      return shape;
    }
  }
  if (!(shape.size.minCoeff() > 0) || !shape.size.allFinite())
    throw InputError(fmt::format("{}: {}: sizes must be positive", where, shape.source));
  return shape;
}

}  // namespace

void append_urdf_geometry(const urdf::Link& link, const Placement& frame, const GeometryOptions& options,
                          const std::string& base_directory, const std::string& where, LinkGeometry& geometry,
                          std::vector<std::string>& warnings) {
  const bool collision = options.elements == GeometryOptions::Elements::collision;
  if (options.elements == GeometryOptions::Elements::none) return;
  const auto add = [&](const urdf::GeometrySharedPtr& element_geometry, const urdf::Pose& origin) {
    if (!element_geometry) return;
    Shape shape = shape_of(*element_geometry, options, base_directory, where);
    shape.placement = frame * placement_of(origin);
    if (shape.kind == Shape::Kind::mesh && !shape.closed)
      warnings.push_back(fmt::format("{}: mesh '{}' is not closed: its inside is taken as where its generalized "
                                     "winding number is at least 1/2", where, shape.source));
    geometry.shapes.push_back(std::move(shape));
  };
  if (collision)
    for (const urdf::CollisionSharedPtr& element : link.collision_array) add(element->geometry, element->origin);
  else
    for (const urdf::VisualSharedPtr& element : link.visual_array) add(element->geometry, element->origin);
  if (!geometry.empty()) geometry.origin = collision ? "collision" : "visual";
}

}  // namespace cfw
