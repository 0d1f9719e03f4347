// URDF import (urdfdom for the model, TinyXML for line numbers and for writing designs back).
#include "urdf_text.hpp"

#include <cfw/error.hpp>
#include <cfw/urdf.hpp>

#include "urdf_geometry.hpp"

#include <Eigen/Geometry>
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>

namespace cfw {

namespace {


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
  std::string where_link(const std::string& link) const {
    const auto it = link_line.find(link);
    return printable(it == link_line.end() ? fmt::format("{}: link '{}'", source, link)
                                           : fmt::format("{}:{}: link '{}'", source, it->second, link));
  }
  [[noreturn]] void fail_joint(const std::string& joint, const std::string& what) const { fail(joint_line, joint, what); }
};

// Deeper element nesting is refused before parsing (docs/formats.md, "Robot (URDF)"): URDFs need a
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
LinkParameters inertial_parameters(const urdf::Inertial& inertial, const Placement& link_frame) {
  const Placement com_frame = link_frame * placement_of(inertial.origin);
  Matrix3 inertia;
  inertia << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz, inertial.ixz,
      inertial.iyz, inertial.izz;
  return link_parameters(inertial.mass, com_frame.translation,
                         com_frame.rotation * inertia * com_frame.rotation.transpose());
}

// urdfdom would report an empty file obscurely.
void refuse_empty_text(const std::string& text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(fmt::format("{}: empty file: expected a URDF <robot> element", source));
}

// An unexpanded xacro file is known by its namespace (any prefix bound to a URI naming xacro, e.g.
// xmlns:xacro="http://www.ros.org/wiki/xacro"): an element in it, or with the namespace declared a
// ${...} or $(...) expression in an attribute. Text is not searched: a "${" or "<xacro:" in a
// comment means nothing, and xacro's own output keeps the declaration (kinova.urdf does).
// The element tree is at most kMaxXmlDepth deep (check_xml_structure), so recursion is safe.
void refuse_xacro_elements(const TiXmlElement& element, std::set<std::string> prefixes, const std::string& source) {
  const std::string xmlns = "xmlns:";
  for (const TiXmlAttribute* a = element.FirstAttribute(); a; a = a->Next()) {
    const std::string name = a->Name();
    if (name.rfind(xmlns, 0) == 0 && std::string(a->Value()).find("xacro") != std::string::npos)
      prefixes.insert(name.substr(xmlns.size()));
  }
  const std::string& tag = element.ValueStr();
  const std::string prefix = tag.substr(0, tag.find(':'));
  // An undeclared xacro: prefix has no other meaning either.
  if (prefix != tag && (prefixes.count(prefix) || prefix == "xacro"))
    throw InputError(fmt::format("{}:{}: a xacro file (<{}>, a xacro element): expand it with xacro first (xacro FILE > "
                                 "robot.urdf)", source, element.Row(), printable(tag)));
  for (const TiXmlAttribute* a = element.FirstAttribute(); a && !prefixes.empty(); a = a->Next()) {
    const std::string value = a->Value();
    if (value.find("${") != std::string::npos || value.find("$(") != std::string::npos)
      throw InputError(fmt::format("{}:{}: a xacro file ({}=\"{}\", a xacro expression): expand it with xacro first "
                                   "(xacro FILE > robot.urdf)", source, element.Row(), printable(a->Name()),
                                   printable(value)));
  }
  for (const TiXmlElement* child = element.FirstChildElement(); child; child = child->NextSiblingElement())
    refuse_xacro_elements(*child, prefixes, source);
}

void refuse_xacro(const std::string& text, const std::string& source) {
  TiXmlDocument document;
  document.Parse(text.c_str());
  if (const TiXmlElement* robot = document.RootElement()) refuse_xacro_elements(*robot, {}, source);
}

// urdfdom says only "No name given for the robot".
void require_robot_name(const std::string& text, const std::string& source) {
  TiXmlDocument document;
  document.Parse(text.c_str());
  const TiXmlElement* robot = document.RootElement();
  if (robot != nullptr && (robot->Attribute("name") == nullptr || std::string(robot->Attribute("name")).empty()))
    throw InputError(fmt::format("{}:{}: the <robot> element has no name attribute: URDF requires one, e.g. <robot "
                                 "name=\"arm\">", source, robot->Row()));
}

bool is_moving(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}
bool is_free(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::FLOATING || joint.type == urdf::Joint::PLANAR;
}
const char* type_name(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FIXED: return "fixed";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    default: return "of unknown type";
  }
}

Vector3 axis_of(const urdf::Joint& joint) { return Vector3(joint.axis.x, joint.axis.y, joint.axis.z); }

// A joint's position limits and velocity bound as the file gives them (continuous joints have no
// position limits; a velocity of 0, common in files, means none given).
JointLimits limits_of(const urdf::Joint& joint) {
  JointLimits limits;
  if (!joint.limits) return limits;
  if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::PRISMATIC) {
    limits.lower = joint.limits->lower;
    limits.upper = joint.limits->upper;
  }
  if (joint.limits->velocity > 0) limits.velocity = joint.limits->velocity;
  return limits;
}

// The frame of a joint's child link in its parent link's frame with the joint held at `value`.
Placement child_frame(const urdf::Joint& joint, double value) {
  Placement motion;
  const Vector3 axis = axis_of(joint);
  if (axis.norm() > 0 && axis.allFinite()) {
    if (joint.type == urdf::Joint::PRISMATIC) motion.translation = value * axis.normalized();
    else if (is_moving(joint)) motion.rotation = Eigen::AngleAxisd(value, axis.normalized()).toRotationMatrix();
  }
  return placement_of(joint.parent_to_joint_origin_transform) * motion;
}

// The chain chosen in the tree of joints, and the value every other joint is held at.
struct ChainPlan {
  const urdf::Link* base = nullptr;
  std::vector<const urdf::Joint*> chain;  // base to tip
  std::vector<const urdf::Joint*> path;   // every joint from the base to the tip link, the chain's and others
  std::map<std::string, double> held;     // every joint off the chain that is not fixed
  std::vector<LockedJoint> locked;        // the same, for the report
  bool on_chain(const urdf::Joint& joint) const { return std::find(chain.begin(), chain.end(), &joint) != chain.end(); }
  double value(const urdf::Joint& joint) const {
    const auto it = held.find(joint.name);
    return it == held.end() ? 0 : it->second;
  }
};

std::string names_list(const std::vector<std::string>& names) {
  constexpr std::size_t kShown = 12;
  if (names.size() <= kShown) return fmt::format("{}", fmt::join(names, ", "));
  return fmt::format("{}, ... ({} in all)", fmt::join(names.begin(), names.begin() + kShown, ", "), names.size());
}

std::vector<std::string> link_names(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& entry : model.links_) names.push_back(entry.first);
  return names;
}

const urdf::Link& named_link(const urdf::ModelInterface& model, const XmlIndex& xml, const std::string& name,
                             const char* option) {
  const urdf::LinkConstSharedPtr link = model.getLink(name);
  if (!link)
    throw InputError(fmt::format("{}: {} '{}': no link of that name; links: {}", xml.source, option, name,
                                 names_list(link_names(model))));
  return *link;
}

// The links that move with `link` when every joint below it except `crossing` ones is a boundary:
// used to find where a tree's branches leave and which links end it.
struct Branching {
  std::vector<const urdf::Joint*> moving;  // the joints that leave the body
};
template <class Crosses>
void moving_joints_of_body(const urdf::ModelInterface& model, const urdf::Link& link, const Crosses& crosses,
                           std::vector<const urdf::Joint*>& moving) {
  for (const auto& joint : link.child_joints) {
    if (crosses(*joint)) moving_joints_of_body(model, *model.getLink(joint->child_link_name), crosses, moving);
    else moving.push_back(joint.get());
  }
}

// The links where the tree below `joint` ends: the candidates for --tip.
template <class Crosses>
void leaf_links(const urdf::ModelInterface& model, const urdf::Joint& joint, const Crosses& crosses,
                std::vector<std::string>& leaves) {
  std::vector<const urdf::Joint*> below;
  moving_joints_of_body(model, *model.getLink(joint.child_link_name), crosses, below);
  if (below.empty()) leaves.push_back(joint.child_link_name);
  for (const urdf::Joint* next : below) leaf_links(model, *next, crosses, leaves);
}

[[noreturn]] void refuse_tree(const urdf::ModelInterface& model, const XmlIndex& xml, const urdf::Link& body_link,
                              const std::vector<const urdf::Joint*>& moving, bool body_is_ground,
                              const std::function<bool(const urdf::Joint&)>& crosses) {
  std::vector<std::string> candidates;
  if (!body_is_ground) candidates.push_back(body_link.name);
  for (const urdf::Joint* joint : moving) leaf_links(model, *joint, crosses, candidates);
  const std::string example = candidates.front();
  if (!body_is_ground) candidates.front() += " (the chain up to where the branches leave)";
  std::vector<std::string> joints, from;
  for (const urdf::Joint* joint : moving) {
    joints.push_back(fmt::format("'{}'", joint->name));
    const std::string parent = fmt::format("'{}'", joint->parent_link_name);
    if (std::find(from.begin(), from.end(), parent) == from.end()) from.push_back(parent);
  }
  const std::string& branch_link = moving.front()->parent_link_name;
  const std::string where =
      from.size() == 1 ? fmt::format("link {}", from.front()) : fmt::format("links {}", fmt::join(from, ", "));
  const std::string fixed_to = branch_link == body_link.name ? "" : fmt::format(" (fixed to '{}')", body_link.name);
  xml.fail_link(branch_link,
                fmt::format("the moving joints form a tree: {} leave {}{}; cfw analyses one serial chain: add --tip "
                            "LINK with LINK one of {}, e.g. --tip {}; the joints off the chain are then locked at 0 or "
                            "at --lock JOINT=VALUE",
                            fmt::join(joints, ", "), where, fixed_to, names_list(candidates), example));
}

// The joints from `base` down to `tip` (which must lie below it), base first.
std::vector<const urdf::Joint*> joints_between(const urdf::ModelInterface& model, const XmlIndex& xml,
                                               const urdf::Link& base, const urdf::Link& tip) {
  std::vector<const urdf::Joint*> path;
  for (const urdf::Link* at = &tip; at != &base; at = model.getLink(at->parent_joint->parent_link_name).get()) {
    if (!at->parent_joint)
      throw InputError(fmt::format("{}: --tip '{}' is not below --base '{}'", xml.source, tip.name, base.name));
    path.push_back(at->parent_joint.get());
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// A floating or planar joint between the base and the tip would make the arm's base move: refused
// unless --fixed-base welds it. Off that path such a joint is locked like any other (at its origin).
void refuse_free_joints_on_chain(const XmlIndex& xml, const std::vector<const urdf::Joint*>& path,
                                 const ChainSelection& selection) {
  if (selection.fixed_base) return;
  for (const urdf::Joint* joint : path)
    if (is_free(*joint))
      xml.fail_joint(joint->name, fmt::format("joint '{}' is {} and on the chain: cfw analyses fixed-base arms; "
                                              "--fixed-base welds it at its <origin>", joint->name, type_name(*joint)));
}

ChainPlan plan_chain(const urdf::ModelInterface& model, const XmlIndex& xml, const ChainSelection& selection) {
  ChainPlan plan;
  plan.base = selection.base.empty() ? model.getRoot().get() : &named_link(model, xml, selection.base, "--base");
  std::map<std::string, double> locks;
  for (const auto& [name, value] : selection.locks) {
    const urdf::JointConstSharedPtr joint = model.getJoint(name);
    if (!joint) {
      std::vector<std::string> moving;
      for (const auto& entry : model.joints_)
        if (is_moving(*entry.second)) moving.push_back(entry.first);
      throw InputError(fmt::format("{}: --lock {}={}: no joint of that name; moving joints: {}", xml.source, name,
                                   value, names_list(moving)));
    }
    if (!is_moving(*joint))
      xml.fail_joint(name, fmt::format("--lock {}={}: joint '{}' is {}: only revolute, continuous and prismatic joints "
                                       "are locked", name, value, name, type_name(*joint)));
    if (!locks.emplace(name, value).second)
      throw InputError(fmt::format("{}: --lock {}: given more than once", xml.source, name));
    const JointLimits limits = limits_of(*joint);
    if (!std::isfinite(value) || value < limits.lower || value > limits.upper)
      xml.fail_joint(name, fmt::format("--lock {}={}: outside the joint's limits [{}, {}]", name, value, limits.lower,
                                       limits.upper));
  }
  const auto locked = [&](const urdf::Joint& joint) { return locks.count(joint.name) > 0; };
  // Fixed, locked, floating and planar joints join two links into one body (a floating or planar
  // one on the chain is refused below, unless --fixed-base).
  const std::function<bool(const urdf::Joint&)> crosses = [&](const urdf::Joint& joint) {
    return joint.type == urdf::Joint::FIXED || locked(joint) || is_free(joint);
  };

  if (!selection.tip.empty()) {
    plan.path = joints_between(model, xml, *plan.base, named_link(model, xml, selection.tip, "--tip"));
    refuse_free_joints_on_chain(xml, plan.path, selection);
    for (const urdf::Joint* joint : plan.path) {
      if (locked(*joint))
        xml.fail_joint(joint->name, fmt::format("--lock {}: joint '{}' is on the chain from '{}' to '{}'; only joints "
                                                "off the chain are locked", joint->name, joint->name, plan.base->name,
                                                selection.tip));
      if (is_moving(*joint)) plan.chain.push_back(joint);
    }
  } else {
    const urdf::Link* body = plan.base;
    for (bool ground = true;; ground = false) {
      std::vector<const urdf::Joint*> moving;
      moving_joints_of_body(model, *body, crosses, moving);
      if (moving.empty()) break;
      if (moving.size() > 1) refuse_tree(model, xml, *body, moving, ground, crosses);
      plan.chain.push_back(moving.front());
      body = model.getLink(moving.front()->child_link_name).get();
    }
    if (!plan.chain.empty()) {
      plan.path = joints_between(model, xml, *plan.base, *model.getLink(plan.chain.back()->child_link_name));
      refuse_free_joints_on_chain(xml, plan.path, selection);
    }
  }

  // Every other joint is held: at its --lock value, following its leader, or at 0 clamped into its limits.
  std::vector<const urdf::Joint*> mimics;
  for (const auto& [name, joint] : model.joints_) {
    if (plan.on_chain(*joint) || joint->type == urdf::Joint::FIXED) continue;
    if (is_free(*joint)) {
      plan.held[name] = 0;
      const bool on_path = std::count(plan.path.begin(), plan.path.end(), joint.get()) > 0;
      plan.locked.push_back({name, 0, on_path ? "--fixed-base: welded at its origin" : "off the chain: held at its origin"});
    } else if (locked(*joint)) {
      plan.held[name] = locks.at(name);
      plan.locked.push_back({name, locks.at(name), "--lock"});
    } else if (joint->mimic) {
      mimics.push_back(joint.get());
    } else {
      const JointLimits limits = limits_of(*joint);
      plan.held[name] = std::clamp(0.0, limits.lower, std::max(limits.lower, limits.upper));
      plan.locked.push_back({name, plan.held[name], "default: 0 clamped into its limits"});
    }
  }
  for (const urdf::Joint* joint : mimics) {
    const urdf::JointMimic& mimic = *joint->mimic;
    const urdf::JointConstSharedPtr leader = model.getJoint(mimic.joint_name);
    if (!leader || !plan.held.count(leader->name) || leader->mimic)
      xml.fail_joint(joint->name, fmt::format("joint '{}' (off the chain) mimics '{}', which is {}: lock it with --lock "
                                              "{}=VALUE", joint->name, mimic.joint_name,
                                              !leader ? "not in the file" : leader->mimic ? "a mimic joint itself"
                                                                                          : "on the chain",
                                              joint->name));
    const double value = mimic.multiplier * plan.held.at(leader->name) + mimic.offset;
    plan.held[joint->name] = value;
    plan.locked.push_back({joint->name, value, fmt::format("mimics '{}'", leader->name)});
  }
  std::sort(plan.locked.begin(), plan.locked.end(), [&](const LockedJoint& a, const LockedJoint& b) {
    const auto line = [&](const std::string& joint) { return xml.joint_line.count(joint) ? xml.joint_line.at(joint) : 0; };
    return line(a.name) < line(b.name);
  });
  return plan;
}

// A link and everything that moves with it once the joints off the chain are held: the links (with
// their frames in its frame) and the chain joint that leaves them, if any.
struct RigidBody {
  std::vector<std::pair<const urdf::Link*, Placement>> links;
  std::vector<std::pair<const urdf::Joint*, Placement>> moving_joints;
};

void collect_rigid_body(const urdf::ModelInterface& model, const ChainPlan& plan, const urdf::Link& link,
                        const Placement& frame, RigidBody& body) {
  body.links.emplace_back(&link, frame);
  for (const auto& joint : link.child_joints) {
    if (plan.on_chain(*joint))
      body.moving_joints.emplace_back(joint.get(), frame);
    else
      collect_rigid_body(model, plan, *model.getLink(joint->child_link_name), frame * child_frame(*joint, plan.value(*joint)),
                         body);
  }
}

// The base link's frame in the root's, through the joints above it as held.
Placement base_in_root(const urdf::ModelInterface& model, const ChainPlan& plan) {
  Placement frame;
  for (const urdf::Link* at = plan.base; at->parent_joint; at = model.getLink(at->parent_joint->parent_link_name).get())
    frame = child_frame(*at->parent_joint, plan.value(*at->parent_joint)) * frame;
  return frame;
}

JointType joint_type(const urdf::Joint& joint, const XmlIndex& xml) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return JointType::revolute;
    case urdf::Joint::PRISMATIC: return JointType::prismatic;
    default:
      xml.fail_joint(joint.name, fmt::format("joint '{}' is {}: the joints of the chain must be revolute, continuous or "
                                             "prismatic", joint.name, type_name(joint)));
  }
}

// The mass of a body: every link's <inertial> in the body's frame, each one checked on its own.
LinkParameters body_parameters(const RigidBody& body, const XmlIndex& xml, std::vector<std::string>& merged) {
  LinkParameters parameters = LinkParameters::Zero();
  for (const auto& [part, frame] : body.links) {
    if (part != body.links.front().first) merged.push_back(part->name);
    if (!part->inertial) continue;
    if (!(part->inertial->mass >= 0))
      xml.fail_link(part->name, fmt::format("link '{}': mass must be non-negative, got {}", part->name, part->inertial->mass));
    if (part->inertial->mass == 0) continue;
    const LinkParameters own = inertial_parameters(*part->inertial, frame);
    if (body.links.size() > 1)
      if (const Realizability check = check_realizability(own); !check.realizable())
        xml.fail_link(part->name, fmt::format("link '{}' (merged into '{}') is {}", part->name,
                                              body.links.front().first->name, check.describe()));
    parameters += own;
  }
  return parameters;
}


// The link frames of the chain carry the tool, the fingers and anything else held: used for the
// "placeholder inertials" warning, which looks at each moving link's own <inertial>.
void warn_placeholder_inertials(const std::vector<const urdf::Link*>& moved, Robot& robot) {
  std::vector<const urdf::Inertial*> inertials;
  for (const urdf::Link* link : moved)
    if (link->inertial) inertials.push_back(link->inertial.get());
  if (inertials.size() < 2 || inertials.size() < moved.size()) return;
  const urdf::Inertial& first = *inertials.front();
  const auto same = [&](const urdf::Inertial* i) {
    return i->ixx == first.ixx && i->iyy == first.iyy && i->izz == first.izz && i->ixy == first.ixy &&
           i->iyz == first.iyz && i->ixz == first.ixz;
  };
  if (!std::all_of(inertials.begin(), inertials.end(), same)) return;
  robot.warnings.push_back(fmt::format(
      "{}: every moving link has the same inertia (ixx {} iyy {} izz {}{}): placeholder values, not the robot's; the "
      "reactions are only as good as the mass data", robot.source, first.ixx, first.iyy, first.izz,
      std::all_of(inertials.begin(), inertials.end(), [&](const urdf::Inertial* i) { return i->mass == first.mass; })
          ? fmt::format(", mass {} kg", first.mass)
          : ""));
}

// A mimic joint of the chain follows its leader, which must be on the chain and lead itself.
void follow_leaders(const ChainPlan& plan, const XmlIndex& xml, Robot& robot) {
  for (std::size_t i = 0; i < plan.chain.size(); ++i) {
    const urdf::Joint& joint = *plan.chain[i];
    if (!joint.mimic) continue;
    const auto leader = std::find_if(plan.chain.begin(), plan.chain.end(),
                                     [&](const urdf::Joint* j) { return j->name == joint.mimic->joint_name; });
    if (leader == plan.chain.end() || (*leader)->mimic || *leader == &joint)
      xml.fail_joint(joint.name, fmt::format("joint '{}' on the chain mimics '{}', which is {}: a mimic joint of the "
                                             "chain follows a leading joint of the same chain", joint.name,
                                             joint.mimic->joint_name,
                                             leader == plan.chain.end() ? "not on the chain" : "not a leading joint"));
    robot.links[i].mimic = Mimic{static_cast<Index>(leader - plan.chain.begin()), joint.mimic->multiplier, joint.mimic->offset};
  }
}

// The robot along the planned chain: one cfw link per chain joint, carrying the mass of its body.
Robot build_chain(const urdf::ModelInterface& model, const XmlIndex& xml, const ChainSelection& selection,
                  const std::string& text, const Vector3& root_gravity, const GeometryOptions& geometry) {
  const std::string mesh_directory = std::filesystem::path(xml.source).parent_path().string();
  const ChainPlan plan = plan_chain(model, xml, selection);
  Robot robot;
  robot.name = model.getName();
  robot.source = xml.source;
  robot.locked = plan.locked;
  // Gravity is given in the root frame; the chain's base frame may be turned by held joints.
  robot.gravity = base_in_root(model, plan).rotation.transpose() * root_gravity;
  auto origin = std::make_shared<UrdfOrigin>();
  origin->text = text;

  // The base and what moves with it are the ground: their inertia carries no reaction.
  RigidBody body;
  collect_rigid_body(model, plan, *plan.base, Placement{}, body);
  std::vector<std::string> massless;  // all of them are listed at once
  std::string first_massless_note;
  std::vector<const urdf::Link*> moved;
  for (const urdf::Joint* joint : plan.chain) {
    const Placement parent_frame = body.moving_joints.front().second;
    Link link;
    link.name = joint->child_link_name;
    link.joint = joint_type(*joint, xml);
    const Vector3 axis = axis_of(*joint);
    if (!(axis.norm() > 0) || !axis.allFinite())
      xml.fail_joint(joint->name, fmt::format("joint '{}' has a zero or non-finite axis", joint->name));
    // J_i's z is the joint axis; L_i is the URDF child link's frame.
    const Matrix3 z_to_axis = Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis.normalized()).toRotationMatrix();
    link.joint_placement = parent_frame * placement_of(joint->parent_to_joint_origin_transform) * Placement{z_to_axis, Vector3::Zero()};
    link.link_placement = Placement{z_to_axis.transpose(), Vector3::Zero()};
    link.file_joint = {joint->name, type_name(*joint), axis, limits_of(*joint), {}};

    body = RigidBody{};
    collect_rigid_body(model, plan, *model.getLink(joint->child_link_name), Placement{}, body);
    moved.push_back(body.links.front().first);
    const LinkParameters parameters = body_parameters(body, xml, link.file_joint.merged);
    for (const auto& [part, frame] : body.links)  // the links fixed to it bring their geometry along
      append_urdf_geometry(*part, frame, geometry, mesh_directory, xml.where_link(part->name), link.geometry,
                           robot.warnings);
    const std::string merged_note = link.file_joint.merged.empty() ? "" : fmt::format(" (with the links fixed to it: {})", fmt::join(link.file_joint.merged, ", "));
    if (!(parameters[inertial::mass] > 0)) {
      if (massless.empty()) first_massless_note = merged_note;
      massless.push_back(link.name);
    } else {
      const Realizability check = check_realizability(parameters);
      if (!check.realizable()) xml.fail_link(link.name, fmt::format("link '{}'{} is {}", link.name, merged_note, check.describe()));
      const MassProperties props = mass_properties(parameters);
      link.mass = props.mass;
      link.com = props.com;
      link.inertia_com = props.inertia_com;
    }
    robot.links.push_back(link);
    origin->link_names.push_back(link.name);
    origin->merged.push_back(link.file_joint.merged);
  }
  if (massless.size() == 1)
    xml.fail_link(massless[0], fmt::format("link '{}'{} has no mass: every moving link needs an <inertial>", massless[0],
                                           first_massless_note));
  if (massless.size() > 1)
    xml.fail_link(massless[0], fmt::format("{} of the {} moving links have no mass ({}): every moving link needs an "
                                           "<inertial>", massless.size(), robot.links.size(), fmt::join(massless, ", ")));
  if (robot.links.empty())
    throw InputError(fmt::format("{}: robot '{}' has no revolute, continuous or prismatic joint", xml.source, robot.name));
  follow_leaders(plan, xml, robot);
  warn_placeholder_inertials(moved, robot);
  robot.urdf = origin;
  return robot;
}

}  // namespace

Robot parse_urdf(const std::string& text, const std::string& source_name, const ChainSelection& selection,
                 const Vector3& root_gravity, const GeometryOptions& geometry) {
  refuse_empty_text(text, source_name);
  const XmlIndex xml = index_xml(text, source_name);
  refuse_xacro(text, source_name);
  require_robot_name(text, source_name);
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
  return build_chain(*model, xml, selection, text, root_gravity, geometry);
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
  std::string out = fmt::format("<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n", xml_escaped(robot.name));
  out += fmt::format("  <!-- written by cfw from {}; URDF gravity is (0 0 -9.81) in the base frame, this robot's "
                     "is ({}) -->\n  <link name=\"{}\"/>\n", detail::xml_comment_text(robot.source), numbers(robot.gravity), base);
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

namespace detail {
std::string urdf_origin(const Placement& placement) {
  return origin_element(placement.translation, roll_pitch_yaw(placement.rotation));
}
std::string urdf_escaped(const std::string& text) { return xml_escaped(text); }
std::string xml_comment_text(const std::string& text) {
  std::string out = xml_escaped(text);  // "--" may not appear in an XML comment
  for (std::size_t at; (at = out.find("--")) != std::string::npos;) out.replace(at, 2, "- -");
  return out;
}
}  // namespace detail

}  // namespace cfw
