// The native robot file (YAML); the format is documented in docs/formats.md.
#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/robot.hpp>
#include <cfw/urdf.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <filesystem>

namespace cfw {

namespace {

Matrix3 read_inertia(const yaml::Context& c, const YAML::Node& node, const std::string& field) {
  yaml::check_keys(c, node, field, {"xx", "yy", "zz", "xy", "yz", "xz"});
  const double xx = yaml::real(c, yaml::required(c, node, field, "xx"), field + ".xx");
  const double yy = yaml::real(c, yaml::required(c, node, field, "yy"), field + ".yy");
  const double zz = yaml::real(c, yaml::required(c, node, field, "zz"), field + ".zz");
  const double xy = yaml::real_or(c, node, field, "xy", 0);
  const double yz = yaml::real_or(c, node, field, "yz", 0);
  const double xz = yaml::real_or(c, node, field, "xz", 0);
  Matrix3 inertia;
  inertia << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return inertia;
}

// One entry of a link's `geometry:` list: exactly one of box: [x, y, z], cylinder: {radius, length},
// sphere: RADIUS, mesh: FILE (with scale: [sx, sy, sz]), placed by xyz: and rpy: in the link frame.
Shape read_shape(const yaml::Context& c, const YAML::Node& node, const std::string& field, double angle_scale,
                 const GeometryOptions& options) {
  if (!node.IsMap()) c.fail(node, field, "expected a mapping with one of box, cylinder, sphere, mesh");
  yaml::check_keys(c, node, field, {"box", "cylinder", "sphere", "mesh", "scale", "xyz", "rpy"});
  std::vector<std::string> kinds;
  for (const char* kind : {"box", "cylinder", "sphere", "mesh"})
    if (node[kind]) kinds.push_back(kind);
  if (kinds.size() != 1)
    c.fail(node, field, fmt::format("expected exactly one of box, cylinder, sphere, mesh, got {}",
                                    kinds.empty() ? "none" : fmt::format("{}", fmt::join(kinds, ", "))));
  if (node["scale"] && kinds[0] != "mesh") c.fail(node["scale"], field + ".scale", "only a mesh has a scale");
  Shape shape;
  const std::string at = field + "." + kinds[0];
  if (kinds[0] == "box") {
    shape.kind = Shape::Kind::box;
    shape.size = yaml::vector3(c, node["box"], at);
  } else if (kinds[0] == "cylinder") {
    const YAML::Node cylinder = node["cylinder"];
    yaml::check_keys(c, cylinder, at, {"radius", "length"});
    shape.kind = Shape::Kind::cylinder;
    const double radius = yaml::real(c, yaml::required(c, cylinder, at, "radius"), at + ".radius");
    shape.size = Vector3(radius, radius, yaml::real(c, yaml::required(c, cylinder, at, "length"), at + ".length"));
  } else if (kinds[0] == "sphere") {
    shape.kind = Shape::Kind::sphere;
    shape.size = Vector3::Constant(yaml::real(c, node["sphere"], at));
  } else {
    const std::string uri = yaml::text(c, node["mesh"], at);
    const Vector3 scale = node["scale"] ? yaml::vector3(c, node["scale"], field + ".scale") : Vector3::Ones();
    if (!(scale.minCoeff() > 0)) c.fail(node["scale"], field + ".scale", "must be three positive numbers");
    const std::string where = fmt::format("{}:{}: {}", c.file, node["mesh"].Mark().line + 1, at);
    const std::string directory = std::filesystem::path(c.file).parent_path().string();
    shape = read_mesh(resolve_mesh_uri(uri, directory, options, where), scale, where);
    shape.source = uri;
  }
  if (shape.kind != Shape::Kind::mesh) {
    if (!(shape.size.minCoeff() > 0)) c.fail(node[kinds[0]], at, "sizes must be positive");
    shape.source = fmt::format("{} {} {} {}", kinds[0], shape.size.x(), shape.size.y(), shape.size.z());
  }
  if (node["xyz"]) shape.placement.translation = yaml::vector3(c, node["xyz"], field + ".xyz");
  if (node["rpy"]) {  // URDF's order: R = Rz(yaw) Ry(pitch) Rx(roll), in the file's angle unit
    const Vector3 rpy = angle_scale * yaml::vector3(c, node["rpy"], field + ".rpy");
    shape.placement.rotation = (Eigen::AngleAxisd(rpy.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3::UnitY()) *
                                Eigen::AngleAxisd(rpy.x(), Vector3::UnitX())).toRotationMatrix();
  }
  return shape;
}

LinkGeometry read_geometry(const yaml::Context& c, const YAML::Node& list, const std::string& field, double angle_scale,
                           const GeometryOptions& options, std::vector<std::string>& warnings) {
  if (!list.IsSequence() || list.size() == 0) c.fail(list, field, "expected a non-empty list of shapes");
  LinkGeometry geometry;
  geometry.origin = "geometry:";
  for (std::size_t k = 0; k < list.size(); ++k) {
    geometry.shapes.push_back(read_shape(c, list[k], fmt::format("{}[{}]", field, k), angle_scale, options));
    if (!geometry.shapes.back().closed)
      warnings.push_back(fmt::format("{}: {}[{}]: mesh '{}' is not closed: its inside is taken as where its "
                                     "generalized winding number is at least 1/2", c.file, field, k,
                                     geometry.shapes.back().source));
  }
  return geometry;
}

Link read_link(const yaml::Context& c, const YAML::Node& node, const std::string& field, double angle_scale,
               DhConvention convention, const GeometryOptions& options, std::vector<std::string>& warnings) {
  yaml::check_keys(c, node, field, {"name", "joint", "a", "b", "alpha", "theta", "mass", "com", "inertia", "geometry"});
  Link link;
  link.name = node["name"] ? yaml::text(c, node["name"], field + ".name") : field;
  if (const YAML::Node joint = node["joint"]) {
    const std::string type = yaml::text(c, joint, field + ".joint");
    if (type == "revolute") link.joint = JointType::revolute;
    else if (type == "prismatic") link.joint = JointType::prismatic;
    else c.fail(joint, field + ".joint", fmt::format("expected revolute or prismatic, got '{}'", type));
  }
  DhParameters dh;
  dh.convention = convention;
  dh.a = yaml::real(c, yaml::required(c, node, field, "a"), field + ".a");
  dh.b = yaml::real(c, yaml::required(c, node, field, "b"), field + ".b");
  dh.alpha = angle_scale * yaml::real(c, yaml::required(c, node, field, "alpha"), field + ".alpha");
  dh.theta = angle_scale * yaml::real_or(c, node, field, "theta", 0);
  set_dh_parameters(link, dh);
  link.file_joint.type = link.joint == JointType::revolute ? "revolute" : "prismatic";

  const YAML::Node mass = yaml::required(c, node, field, "mass");
  link.mass = yaml::real(c, mass, field + ".mass");
  if (link.mass <= 0) c.fail(mass, field + ".mass", fmt::format("must be positive, got {}", link.mass));
  link.com = yaml::vector3(c, yaml::required(c, node, field, "com"), field + ".com");
  const YAML::Node inertia = yaml::required(c, node, field, "inertia");
  link.inertia_com = read_inertia(c, inertia, field + ".inertia");

  const Realizability check = check_realizability(link_parameters(link.mass, link.com, link.inertia_com));
  if (!check.inertia_positive_definite || !check.triangle_inequality)
    c.fail(inertia, field + ".inertia", fmt::format("link '{}' is {}", link.name, check.describe()));
  if (const YAML::Node geometry = node["geometry"])
    link.geometry = read_geometry(c, geometry, field + ".geometry", angle_scale, options, warnings);
  return link;
}

}  // namespace

Robot parse_robot(const std::string& text, const std::string& source_name, const GeometryOptions& geometry) {
  const yaml::Context c{source_name};
  const YAML::Node root = parse_yaml(text, source_name);
  if (!root.IsMap()) c.fail(root, "(top level)", "expected a mapping with name, gravity and links");
  yaml::check_keys(c, root, "", {"name", "source", "dh", "angle_unit", "gravity", "links"});

  Robot robot;
  robot.source = source_name;
  robot.name = root["name"] ? yaml::text(c, root["name"], "name") : source_name;
  const double angle_scale = yaml::angle_scale(c, root);
  if (const YAML::Node gravity = root["gravity"]) robot.gravity = yaml::vector3(c, gravity, "gravity");
  if (const YAML::Node origin = root["source"]) yaml::text(c, origin, "source");  // provenance, for readers
  DhConvention convention = DhConvention::standard;
  if (const YAML::Node dh = root["dh"]) {
    const std::string name = yaml::text(c, dh, "dh");
    if (name == "modified") convention = DhConvention::modified;
    else if (name != "standard") c.fail(dh, "dh", fmt::format("expected standard or modified, got '{}'", name));
  }

  const YAML::Node links = yaml::required(c, root, "", "links");
  if (!links.IsSequence() || links.size() == 0) c.fail(links, "links", "expected a non-empty list of links");
  for (std::size_t i = 0; i < links.size(); ++i)
    robot.links.push_back(
        read_link(c, links[i], fmt::format("links[{}]", i), angle_scale, convention, geometry, robot.warnings));
  return robot;
}

namespace {
// A point, line or lamina mass is accepted (published files have them, e.g. a 0.187 kg point-mass
// link of the Lynxmotion AL5D) with a note, since no solid body has exactly those parameters.
void note_degenerate_links(Robot& robot) {
  for (const Link& link : robot.links)
    if (const Realizability check = check_realizability(link_parameters(link.mass, link.com, link.inertia_com), realizability_size(link));
        check.degenerate())
      robot.warnings.push_back(fmt::format("{}: link '{}' is {}", robot.source, link.name, check.describe()));
}

Robot read_robot_file(const std::string& path, const ChainSelection& selection, const GeometryOptions& geometry) {
  const std::string text = read_text_file(path, "robot");
  const bool xml = path.ends_with(".urdf") || (text.find('<') != std::string::npos && text.find_first_not_of(" \t\r\n") == text.find('<'));
  if (xml && text.find("<mujoco") != std::string::npos && text.find("<robot") == std::string::npos)
    return load_mjcf(path, selection, geometry);
  if (xml) return parse_urdf(text, path, selection, Vector3(0, 0, -9.81), geometry);
  if (!selection.empty())
    throw InputError(fmt::format("{}: --base, --tip, --lock and --fixed-base choose a chain in a URDF or MJCF tree; a "
                                 "native robot file is one chain already", path));
  return parse_robot(text, path, geometry);
}
}  // namespace

// Names are printed in reports and tables and written into URDF, MJCF and JSON: one holding a
// control character (an ANSI escape, a newline) could rewrite the terminal or fake an "error:"
// line, so it is refused here, once for every format (messages show it escaped).
void check_names(const Robot& robot) {
  const auto check = [&](const std::string& name, const std::string& what) {
    bool control = false;
    for (std::size_t k = 0; k < name.size() && !control; ++k) {
      const auto byte = static_cast<unsigned char>(name[k]);
      const auto next = k + 1 < name.size() ? static_cast<unsigned char>(name[k + 1]) : 0;
      control = byte < 0x20 || byte == 0x7f || (byte == 0xC2 && next >= 0x80 && next <= 0x9F);  // C0, DEL, C1 (UTF-8)
    }
    if (control)
      throw InputError(fmt::format("{}: {} '{}' holds a control character: names are printed and written into other "
                                   "files, so they may hold printable text only",
                                   robot.source, what, printable(name)));
  };
  check(robot.name, "the robot's name");
  for (const Link& link : robot.links) {
    check(link.name, "link name");
    check(link.file_joint.name, "joint name");
    for (const std::string& merged : link.file_joint.merged) check(merged, "link name");
  }
  for (const LockedJoint& locked : robot.locked) check(locked.name, "joint name");
}

Robot load_robot(const std::string& path, const ChainSelection& selection, const GeometryOptions& geometry) {
  Robot robot = read_robot_file(path, selection, geometry);
  check_names(robot);
  note_degenerate_links(robot);
  return robot;
}

}  // namespace cfw
