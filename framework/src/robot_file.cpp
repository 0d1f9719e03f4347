// The native robot file (YAML); the format is documented in docs/formats.md.
#include "yaml_fields.hpp"

#include <cfw/io.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/robot.hpp>
#include <cfw/urdf.hpp>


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

Link read_link(const yaml::Context& c, const YAML::Node& node, const std::string& field, double angle_scale,
               DhConvention convention) {
  yaml::check_keys(c, node, field, {"name", "joint", "a", "b", "alpha", "theta", "mass", "com", "inertia"});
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
  return link;
}

}  // namespace

Robot parse_robot(const std::string& text, const std::string& source_name) {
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
    robot.links.push_back(read_link(c, links[i], fmt::format("links[{}]", i), angle_scale, convention));
  return robot;
}

Robot load_robot(const std::string& path, const ChainSelection& selection) {
  const std::string text = read_text_file(path, "robot");
  const bool xml = path.ends_with(".urdf") || (text.find('<') != std::string::npos && text.find_first_not_of(" \t\r\n") == text.find('<'));
  if (xml && text.find("<mujoco") != std::string::npos && text.find("<robot") == std::string::npos)
    return load_mjcf(path, selection);
  if (xml) return parse_urdf(text, path, selection);
  if (!selection.empty())
    throw InputError(fmt::format("{}: --base, --tip, --lock and --fixed-base choose a chain in a URDF or MJCF tree; a "
                                 "native robot file is one chain already", path));
  return parse_robot(text, path);
}

}  // namespace cfw
