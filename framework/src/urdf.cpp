// URDF import (urdfdom for the model, TinyXML for line numbers and for writing designs back).
#include <cfw/error.hpp>
#include <cfw/urdf.hpp>

#include <Eigen/Geometry>
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

namespace cfw {

namespace {

using Parameters10 = Eigen::Matrix<double, 10, 1>;

// Where each <link> and <joint> starts, and which joints name each link as their child.
struct XmlIndex {
  std::string source;
  std::map<std::string, int> link_line, joint_line;
  std::map<std::string, std::vector<std::string>> child_of;  // link -> joints whose child it is
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // link -> first joint and parent link

  [[noreturn]] void fail(const std::map<std::string, int>& lines, const std::string& name, const std::string& what) const {
    const auto it = lines.find(name);
    // `what` names links and joints from the file: escaped, as every echo of a file.
    throw InputError(it == lines.end() ? fmt::format("{}: {}", source, printable(what))
                                       : fmt::format("{}:{}: {}", source, it->second, printable(what)));
  }
  [[noreturn]] void fail_link(const std::string& link, const std::string& what) const { fail(link_line, link, what); }
  [[noreturn]] void fail_joint(const std::string& joint, const std::string& what) const { fail(joint_line, joint, what); }
};

// Deeper element nesting is refused before parsing (README.md, "Robot files"): URDFs need a
// handful of levels, and TinyXML parses by recursion (100 000 levels overflow its stack, and its
// time grows with the square of the depth).
constexpr int kMaxXmlDepth = 100;

// One linear pass over the markup: the element depth (start tags minus end tags, self-closing
// ones neither), skipping comments, CDATA, processing instructions and quoted attribute values.
// A DOCTYPE is refused here: URDF has none, and its entities are not for cfw to expand.
void check_xml_structure(const std::string& text, const std::string& source) {
  int depth = 0, line = 1;
  const auto skip_to = [&](std::size_t from, const char* end) {
    const std::size_t found = text.find(end, from);
    const std::size_t stop = found == std::string::npos ? text.size() : found + std::char_traits<char>::length(end);
    line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(from),
                                        text.begin() + static_cast<std::ptrdiff_t>(stop), '\n'));
    return stop;
  };
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] == '\n') ++line;
    if (text[i] != '<') {
      ++i;
      continue;
    }
    if (text.compare(i, 4, "<!--") == 0) {
      i = skip_to(i + 4, "-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_to(i + 9, "]]>");
    } else if (text.compare(i, 2, "<?") == 0) {
      i = skip_to(i + 2, "?>");
    } else if (text.compare(i, 2, "<!") == 0) {
      throw InputError(fmt::format("{}:{}: a DOCTYPE or other <!...> declaration: URDF files have none, and cfw does "
                                   "not read them",
                                   source, line));
    } else if (text.compare(i, 2, "</") == 0) {
      --depth;
      i = skip_to(i + 2, ">");
    } else {
      // A start tag: to its '>' outside quotes; "/>" closes it at once.
      std::size_t k = i + 1;
      char quote = 0;
      for (; k < text.size() && (quote != 0 || text[k] != '>'); ++k) {
        if (text[k] == '\n') ++line;
        if (quote != 0 && text[k] == quote) quote = 0;
        else if (quote == 0 && (text[k] == '"' || text[k] == '\'')) quote = text[k];
      }
      if (k >= text.size() || text[k - 1] != '/') ++depth;
      if (depth > kMaxXmlDepth)
        throw InputError(fmt::format("{}:{}: elements nested deeper than {} levels; cfw reads URDFs nested at most {} "
                                     "deep",
                                     source, line, kMaxXmlDepth, kMaxXmlDepth));
      i = k + 1;
    }
  }
}

XmlIndex index_xml(const std::string& text, const std::string& source) {
  check_xml_structure(text, source);
  TiXmlDocument document;
  document.Parse(text.c_str());
  if (document.Error())
    throw InputError(fmt::format("{}:{}: not well-formed XML: {}", source, document.ErrorRow(), printable(document.ErrorDesc())));
  const TiXmlElement* robot = document.RootElement();
  if (robot == nullptr || robot->ValueStr() != "robot")
    throw InputError(fmt::format("{}: expected a URDF <robot> element at the top", source));
  XmlIndex index{source, {}, {}, {}};
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
    if (const char* name = e->Attribute("name")) index.link_line[name] = e->Row();
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const char* name = e->Attribute("name");
    if (name == nullptr) continue;  // urdfdom reports it
    index.joint_line[name] = e->Row();
    const TiXmlElement* child = e->FirstChildElement("child");
    const TiXmlElement* parent = e->FirstChildElement("parent");
    if (const char* link = child ? child->Attribute("link") : nullptr) {
      index.child_of[link].push_back(name);
      if (const char* parent_link = parent ? parent->Attribute("link") : nullptr)
        index.parent_of.emplace(link, std::pair{std::string(name), std::string(parent_link)});
    }
  }
  return index;
}

// urdfdom reports problems through console_bridge; collect them for the error message.
class CollectErrors : public console_bridge::OutputHandler {
 public:
  std::string errors;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors += (errors.empty() ? "" : "; ") + text;
  }
};

urdf::ModelInterfaceSharedPtr parse_model(const std::string& text, const std::string& source) {
  static std::mutex mutex;  // console_bridge's handler is process-wide
  const std::lock_guard lock(mutex);
  CollectErrors collect;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&collect);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    collect.errors += e.what();
  }
  console_bridge::useOutputHandler(previous);
  if (!model)
    throw InputError(fmt::format("{}: not a valid URDF: {}", source,
                                 collect.errors.empty() ? "urdfdom refused it" : printable(collect.errors)));
  return model;
}

Placement placement_of(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  return {Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix(),
          Vector3(pose.position.x, pose.position.y, pose.position.z)};
}

// Ten parameters of a URDF <inertial> about the origin of a frame in which the URDF link's own
// frame sits at `link_frame`.
Parameters10 inertial_parameters(const urdf::Inertial& inertial, const Placement& link_frame) {
  const Placement com_frame = link_frame * placement_of(inertial.origin);
  Matrix3 inertia;
  inertia << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz, inertial.ixz,
      inertial.iyz, inertial.izz;
  return link_parameters(inertial.mass, com_frame.translation,
                         com_frame.rotation * inertia * com_frame.rotation.transpose());
}

// A URDF link and everything fixed to it: the links (with their frames in its frame) and the
// moving joints that leave them (with the frame of the link they leave from).
struct RigidBody {
  std::vector<std::pair<const urdf::Link*, Placement>> links;
  std::vector<std::pair<const urdf::Joint*, Placement>> moving_joints;
};

void collect_rigid_body(const urdf::ModelInterface& model, const urdf::Link& link, const Placement& frame,
                        RigidBody& body) {
  body.links.emplace_back(&link, frame);
  for (const auto& joint : link.child_joints) {
    if (joint->type == urdf::Joint::FIXED)
      collect_rigid_body(model, *model.getLink(joint->child_link_name),
                         frame * placement_of(joint->parent_to_joint_origin_transform), body);
    else
      body.moving_joints.emplace_back(joint.get(), frame);
  }
}

JointType joint_type(const urdf::Joint& joint, const XmlIndex& xml) {
  if (joint.mimic) xml.fail_joint(joint.name, fmt::format("joint '{}' mimics joint '{}': cfw needs independent joints", joint.name, joint.mimic->joint_name));
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return JointType::revolute;
    case urdf::Joint::PRISMATIC: return JointType::prismatic;
    default:
      xml.fail_joint(joint.name, fmt::format("joint '{}' is {}: cfw handles revolute, continuous, prismatic and fixed joints",
                                             joint.name, joint.type == urdf::Joint::FLOATING ? "floating"
                                                         : joint.type == urdf::Joint::PLANAR ? "planar"
                                                                                             : "of unknown type"));
  }
}

}  // namespace

Robot parse_urdf(const std::string& text, const std::string& source_name) {
  const XmlIndex xml = index_xml(text, source_name);
  for (const auto& [link, joints] : xml.child_of)
    if (joints.size() > 1)
      xml.fail_link(link, fmt::format("link '{}' is the child of joints '{}' and '{}': a closed loop; cfw handles serial "
                                      "chains only", link, joints[0], joints[1]));
  // Joints leading back to where they start (a link its own parent, or a ring) are a closed loop
  // cut off from the root, which urdfdom would accept and cfw would leave out of the chain.
  for (const auto& entry : xml.parent_of) {
    const std::string& link = entry.first;
    std::string at = link;
    for (std::size_t step = 0; step < xml.parent_of.size(); ++step) {
      const auto up = xml.parent_of.find(at);
      if (up == xml.parent_of.end()) break;
      at = up->second.second;
      if (at == link)
        xml.fail_joint(up->second.first, fmt::format("joint '{}' closes a loop: link '{}' is its own ancestor; cfw "
                                                     "handles serial chains only", up->second.first, link));
    }
  }
  const urdf::ModelInterfaceSharedPtr model = parse_model(text, source_name);

  Robot robot;
  robot.name = model->getName();
  robot.source = source_name;
  auto origin = std::make_shared<UrdfOrigin>();
  origin->text = text;

  // The root and what is fixed to it are the ground: their inertia carries no reaction.
  RigidBody body;
  collect_rigid_body(*model, *model->getRoot(), Placement{}, body);
  std::string parent_name = model->getRoot()->name;
  while (!body.moving_joints.empty()) {
    if (body.moving_joints.size() > 1)
      xml.fail_link(parent_name, fmt::format("the body of link '{}' has {} moving joints ('{}', '{}'{}): a tree; cfw "
                                             "handles serial chains only", parent_name, body.moving_joints.size(),
                                             body.moving_joints[0].first->name, body.moving_joints[1].first->name,
                                             body.moving_joints.size() > 2 ? ", ..." : ""));
    const auto [joint, parent_frame] = body.moving_joints.front();
    Link link;
    link.name = joint->child_link_name;
    link.joint = joint_type(*joint, xml);
    const Vector3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!(axis.norm() > 0) || !axis.allFinite())
      xml.fail_joint(joint->name, fmt::format("joint '{}' has a zero or non-finite axis", joint->name));
    // J_i's z is the joint axis; L_i is the URDF child link's frame.
    const Matrix3 z_to_axis = Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis.normalized()).toRotationMatrix();
    link.joint_placement = parent_frame * placement_of(joint->parent_to_joint_origin_transform) * Placement{z_to_axis, Vector3::Zero()};
    link.link_placement = Placement{z_to_axis.transpose(), Vector3::Zero()};

    body = RigidBody{};
    collect_rigid_body(*model, *model->getLink(joint->child_link_name), Placement{}, body);
    Parameters10 parameters = Parameters10::Zero();
    std::vector<std::string> merged;
    for (const auto& [part, frame] : body.links) {
      if (part != body.links.front().first) merged.push_back(part->name);
      if (!part->inertial) continue;
      if (!(part->inertial->mass >= 0))
        xml.fail_link(part->name, fmt::format("link '{}': mass must be non-negative, got {}", part->name, part->inertial->mass));
      parameters += inertial_parameters(*part->inertial, frame);
    }
    const std::string merged_note = merged.empty() ? "" : fmt::format(" (with the links fixed to it: {})", fmt::join(merged, ", "));
    if (!(parameters[0] > 0)) xml.fail_link(link.name, fmt::format("link '{}'{} has no mass: every moving link needs an <inertial>", link.name, merged_note));
    const Realizability check = check_realizability(parameters);
    if (!check.realizable()) xml.fail_link(link.name, fmt::format("link '{}'{} is {}", link.name, merged_note, check.describe()));
    const MassProperties props = mass_properties(parameters);
    link.mass = props.mass;
    link.com = props.com;
    link.inertia_com = props.inertia_com;
    robot.links.push_back(link);
    origin->link_names.push_back(link.name);
    origin->merged.push_back(merged);
    parent_name = link.name;
  }
  if (robot.links.empty())
    throw InputError(fmt::format("{}: robot '{}' has no revolute, continuous or prismatic joint", source_name,
                                 printable(robot.name)));
  robot.urdf = origin;
  return robot;
}

namespace {

// Shortest text that reads back to the same doubles (and no "-0").
std::string numbers(const Vector3& v) { return fmt::format("{} {} {}", v.x() + 0.0, v.y() + 0.0, v.z() + 0.0); }

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// URDF's roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
Vector3 roll_pitch_yaw(const Matrix3& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  if (std::abs(r(2, 0)) > 1 - 1e-12) return Vector3(0, pitch, std::atan2(-r(0, 1), r(1, 1)));
  return Vector3(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}

std::string origin_element(const Vector3& xyz, const Vector3& rpy) {
  return fmt::format(R"(<origin xyz="{}" rpy="{}"/>)", numbers(xyz), numbers(rpy));
}

std::string inertia_attributes(const Matrix3& i) {
  return fmt::format(R"(ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}")", i(0, 0),
                     i(0, 1), i(0, 2), i(1, 1), i(1, 2), i(2, 2));
}

TiXmlElement* find_link(TiXmlElement* robot, const std::string& name) {
  for (TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
    if (const char* n = e->Attribute("name"); n != nullptr && name == n) return e;
  throw Error(fmt::format("URDF link '{}' is no longer in the file it was read from", name));
}

void remove_inertials(TiXmlElement* link) {
  while (TiXmlElement* inertial = link->FirstChildElement("inertial")) link->RemoveChild(inertial);
}

std::string rewrite_inertials(const Robot& robot) {
  const UrdfOrigin& origin = *robot.urdf;
  TiXmlDocument document;
  document.Parse(origin.text.c_str());
  TiXmlElement* root = document.RootElement();
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    TiXmlElement* element = find_link(root, origin.link_names[i]);
    remove_inertials(element);
    const std::string inertial =
        fmt::format(R"(<inertial>{}<mass value="{}"/><inertia {}/></inertial>)",
                    origin_element(link.com, Vector3::Zero()), link.mass, inertia_attributes(link.inertia_com));
    TiXmlDocument fragment;
    fragment.Parse(inertial.c_str());
    element->InsertEndChild(*fragment.RootElement());
    for (const std::string& merged : origin.merged[i]) remove_inertials(find_link(root, merged));
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  document.Accept(&printer);
  return printer.Str();
}

// One URDF link per joint frame after the motion (J_i moved by q_i): L_i sits in it at
// link_placement, so joint origins and inertials absorb the link placements.
std::string write_urdf(const Robot& robot) {
  std::vector<std::string> names;
  std::string base = "base";
  for (const Link& link : robot.links) {
    names.push_back(xml_escaped(link.name));
    if (link.name == base) base += "_";
  }
  std::string source = robot.source;  // "--" may not appear in an XML comment
  for (std::size_t at; (at = source.find("--")) != std::string::npos;) source.replace(at, 2, "- -");
  std::string out = fmt::format("<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n", xml_escaped(robot.name));
  out += fmt::format("  <!-- written by cfw from {}; URDF gravity is (0 0 -9.81) in the base frame, this robot's "
                     "is ({}) -->\n  <link name=\"{}\"/>\n", xml_escaped(source), numbers(robot.gravity), base);
  Placement previous;  // link_placement of the previous link
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    const Placement joint = previous * link.joint_placement;
    const bool revolute = link.joint == JointType::revolute;
    out += fmt::format("  <joint name=\"joint{}\" type=\"{}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n"
                       "    {}\n    <axis xyz=\"0 0 1\"/>\n{}  </joint>\n",
                       i + 1, revolute ? "continuous" : "prismatic", i == 0 ? base : names[i - 1], names[i],
                       origin_element(joint.translation, roll_pitch_yaw(joint.rotation)),
                       revolute ? "" : "    <limit lower=\"-1e3\" upper=\"1e3\" effort=\"1e9\" velocity=\"1e3\"/>\n");
    const Vector3 com = link.link_placement * link.com;
    out += fmt::format("  <link name=\"{}\">\n    <inertial>\n      {}\n      <mass value=\"{}\"/>\n"
                       "      <inertia {}/>\n    </inertial>\n  </link>\n",
                       names[i], origin_element(com, roll_pitch_yaw(link.link_placement.rotation)), link.mass,
                       inertia_attributes(link.inertia_com));
    previous = link.link_placement;
  }
  return out + "</robot>\n";
}

}  // namespace

std::string to_urdf(const Robot& robot) { return robot.urdf ? rewrite_inertials(robot) : write_urdf(robot); }

}  // namespace cfw
