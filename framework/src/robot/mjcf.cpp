// MJCF robots, compiled by MuJoCo itself (mj_loadXML) and then read as the URDF of the compiled
// body tree, so that chain selection, merging, checks and --urdf-out are the URDF reader's; and
// any robot written as MJCF (--mjcf-out).
#include "urdf_text.hpp"

#include <cfw/error.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/urdf.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cfw {

namespace {

std::string name_of(const mjModel& model, int type, int id, const char* fallback) {
  const char* name = mj_id2name(&model, type, id);
  return name != nullptr && name[0] != '\0' ? name : fmt::format("{}{}", fallback, id);
}

Placement placement(const mjtNum* position, const mjtNum* quaternion) {
  return {Eigen::Quaterniond(quaternion[0], quaternion[1], quaternion[2], quaternion[3]).normalized().toRotationMatrix(),
          Vector3(position[0], position[1], position[2])};
}

// The body's geoms as URDF <collision> elements (geoms that collide: contype or conaffinity) or
// <visual> ones (the others), in the link frame (the body's moved to `anchor`): box, cylinder,
// sphere as they are, a capsule as its cylinder and two end spheres (their union is the capsule).
// Meshes, ellipsoids, planes and height fields are not read (docs/geometry.md).
std::string body_geometry(const mjModel& model, int body, const Vector3& anchor) {
  std::string out;
  for (int g = 0; g < model.ngeom; ++g) {
    if (model.geom_bodyid[g] != body) continue;
    const mjtNum* size = model.geom_size + 3 * g;
    const char* element = model.geom_contype[g] != 0 || model.geom_conaffinity[g] != 0 ? "collision" : "visual";
    const Placement frame = Placement{Matrix3::Identity(), -anchor} * placement(model.geom_pos + 3 * g, model.geom_quat + 4 * g);
    const auto add = [&](const Placement& at, const std::string& shape) {
      out += fmt::format("<{}>{}<geometry>{}</geometry></{}>", element, detail::urdf_origin(at), shape, element);
    };
    switch (model.geom_type[g]) {
      case mjGEOM_BOX:
        add(frame, fmt::format("<box size=\"{} {} {}\"/>", 2 * size[0], 2 * size[1], 2 * size[2]));
        break;
      case mjGEOM_CYLINDER:
        add(frame, fmt::format("<cylinder radius=\"{}\" length=\"{}\"/>", size[0], 2 * size[1]));
        break;
      case mjGEOM_SPHERE:
        add(frame, fmt::format("<sphere radius=\"{}\"/>", size[0]));
        break;
      case mjGEOM_CAPSULE:
        add(frame, fmt::format("<cylinder radius=\"{}\" length=\"{}\"/>", size[0], 2 * size[1]));
        for (const double end : {-size[1], size[1]})
          add(frame * Placement{Matrix3::Identity(), Vector3(0, 0, end)}, fmt::format("<sphere radius=\"{}\"/>", size[0]));
        break;
      default:
        break;
    }
  }
  return out;
}

// A warning per geom that body_geometry leaves out, among those `geometry` reads (colliding or not).
std::vector<std::string> unread_geoms(const mjModel& model, const std::string& path, const GeometryOptions& geometry) {
  std::vector<std::string> warnings;
  if (geometry.elements == GeometryOptions::Elements::none) return warnings;
  const bool want_colliding = geometry.elements == GeometryOptions::Elements::collision;
  for (int g = 0; g < model.ngeom; ++g) {
    const int type = model.geom_type[g];
    const bool colliding = model.geom_contype[g] != 0 || model.geom_conaffinity[g] != 0;
    if (colliding != want_colliding || model.geom_bodyid[g] == 0 || type == mjGEOM_BOX || type == mjGEOM_CYLINDER ||
        type == mjGEOM_SPHERE || type == mjGEOM_CAPSULE)
      continue;
    const char* kind = type == mjGEOM_MESH ? "mesh" : type == mjGEOM_ELLIPSOID ? "ellipsoid" : type == mjGEOM_PLANE ? "plane" : "height-field";
    warnings.push_back(fmt::format("{}: body '{}': its {} geom '{}' is not read as link geometry (cfw reads box, "
                                   "cylinder, sphere and capsule geoms)",
                                   path, name_of(model, mjOBJ_BODY, model.geom_bodyid[g], "body"), kind,
                                   name_of(model, mjOBJ_GEOM, g, "geom")));
  }
  return warnings;
}

// One URDF link per MuJoCo body: its frame is the body's moved to the joint's anchor, so that the
// URDF joint turns about the link origin.
std::string body_link(const mjModel& model, int body, const Vector3& anchor, const std::string& name) {
  const double mass = model.body_mass[body];
  const std::string geometry = body_geometry(model, body, anchor);
  if (!(mass > 0)) return fmt::format("  <link name=\"{}\">{}</link>\n", detail::urdf_escaped(name), geometry);
  const Placement frame = placement(model.body_ipos + 3 * body, model.body_iquat + 4 * body);
  const Matrix3 inertia = frame.rotation * Vector3(model.body_inertia[3 * body], model.body_inertia[3 * body + 1],
                                                   model.body_inertia[3 * body + 2]).asDiagonal() *
                          frame.rotation.transpose();
  return fmt::format(
      "  <link name=\"{}\"><inertial>{}<mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" "
      "iyz=\"{}\" izz=\"{}\"/></inertial>{}</link>\n",
      detail::urdf_escaped(name), detail::urdf_origin(Placement{Matrix3::Identity(), frame.translation - anchor}), mass,
      inertia(0, 0), inertia(0, 1), inertia(0, 2), inertia(1, 1), inertia(1, 2), inertia(2, 2), geometry);
}

// The compiled model as URDF text: bodies, their joints (hinge: revolute, or continuous without a
// range; slide: prismatic; none: fixed; free and ball: floating, locked at
// the compiled pose off the chain, refused on it unless --fixed-base welds them there).
std::string model_as_urdf(const mjModel& model, const std::string& path) {
  std::vector<std::string> names;
  for (int b = 0; b < model.nbody; ++b) names.push_back(name_of(model, mjOBJ_BODY, b, "body"));
  std::vector<Vector3> anchors(model.nbody, Vector3::Zero());
  const std::string model_name = model.names != nullptr && model.names[0] != '\0' ? model.names : "mjcf";
  std::string out = fmt::format("<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n", detail::urdf_escaped(model_name));
  out += "  <!-- compiled by MuJoCo " + std::string(mj_versionString()) + " from " + detail::urdf_escaped(path) + " -->\n";
  for (int b = 0; b < model.nbody; ++b) {
    if (model.body_jntnum[b] > 1)
      throw InputError(fmt::format("{}: body '{}' has {} joints: cfw needs at most one joint per body (put each in a "
                                   "body of its own)", path, names[b], model.body_jntnum[b]));
    const int joint = model.body_jntnum[b] == 1 ? model.body_jntadr[b] : -1;
    if (joint >= 0) anchors[b] = Vector3(model.jnt_pos[3 * joint], model.jnt_pos[3 * joint + 1], model.jnt_pos[3 * joint + 2]);
    out += body_link(model, b, anchors[b], names[b]);
    if (b == 0) continue;
    const int parent = model.body_parentid[b];
    // The body in its parent's URDF link frame, then the anchor, then back by the reference position
    // (qpos0), so that the URDF joint value is MuJoCo's qpos.
    Placement origin = Placement{Matrix3::Identity(), -anchors[parent]} *
                       placement(model.body_pos + 3 * b, model.body_quat + 4 * b) *
                       Placement{Matrix3::Identity(), anchors[b]};
    std::string type = "fixed", extra;
    std::string joint_name = names[b] + "_fixed";
    if (joint >= 0) {
      joint_name = name_of(model, mjOBJ_JOINT, joint, "joint");
      const Vector3 axis(model.jnt_axis[3 * joint], model.jnt_axis[3 * joint + 1], model.jnt_axis[3 * joint + 2]);
      const double reference = model.qpos0[model.jnt_qposadr[joint]];
      const int kind = model.jnt_type[joint];
      if (kind == mjJNT_HINGE || kind == mjJNT_SLIDE) {
        origin = origin * (kind == mjJNT_HINGE ? Placement{Eigen::AngleAxisd(-reference, axis).toRotationMatrix(), Vector3::Zero()}
                                               : Placement{Matrix3::Identity(), -reference * axis});
        const bool limited = model.jnt_limited[joint] != 0;
        type = kind == mjJNT_SLIDE ? "prismatic" : limited ? "revolute" : "continuous";
        extra = fmt::format("<axis xyz=\"{} {} {}\"/>", axis.x(), axis.y(), axis.z());
        if (type != "continuous")
          extra += fmt::format("<limit lower=\"{}\" upper=\"{}\" effort=\"0\" velocity=\"0\"/>",
                               limited ? model.jnt_range[2 * joint] : -1e9, limited ? model.jnt_range[2 * joint + 1] : 1e9);
      } else {
        type = "floating";  // free or ball: held at the compiled pose (qpos0), as the URDF reader holds it
      }
    }
    out += fmt::format("  <joint name=\"{}\" type=\"{}\"><parent link=\"{}\"/><child link=\"{}\"/>{}{}</joint>\n",
                       detail::urdf_escaped(joint_name), type, detail::urdf_escaped(names[parent]),
                       detail::urdf_escaped(names[b]), detail::urdf_origin(origin), extra);
  }
  return out + "</robot>\n";
}

// Shortest text that reads back to the same doubles (and no "-0").
template <class Values>
std::string numbers(const Values& values) {
  std::string out;
  for (Index i = 0; i < values.size(); ++i) out += fmt::format("{}{}", i == 0 ? "" : " ", values[i] + 0.0);
  return out;
}

// MuJoCo's pos and quat (w x y z, w >= 0) of a frame.
std::string pose_attributes(const Placement& frame) {
  Eigen::Quaterniond q(frame.rotation);
  if (q.w() < 0) q.coeffs() *= -1;
  return fmt::format("pos=\"{}\" quat=\"{}\"", numbers(frame.translation), numbers(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())));
}

// Principal axes (a rotation) and moments of an inertia tensor; a diagonal one keeps its axes.
std::pair<Matrix3, Vector3> principal_axes(const Matrix3& inertia) {
  if (inertia.isDiagonal(0)) return {Matrix3::Identity(), inertia.diagonal()};
  const Eigen::SelfAdjointEigenSolver<Matrix3> solver(inertia);
  Matrix3 axes = solver.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) *= -1;
  return {axes, solver.eigenvalues()};
}

std::string joint_name(const Link& link, Index i) {
  return link.file_joint.name.empty() ? fmt::format("joint{}", i + 1) : link.file_joint.name;
}

}  // namespace

// One body per joint frame after the motion (J_i moved by q_i), as write_urdf has one URDF link:
// the joint turns or moves its body about or along the body's z axis, and L_i sits in the body at
// link_placement, so body poses and inertial frames absorb the link placements.
std::string to_mjcf(const Robot& robot) {
  std::string out = fmt::format("<?xml version=\"1.0\"?>\n<!-- written by cfw from {} (cfw analyze --mjcf-out) -->\n"
                                "<mujoco model=\"{}\">\n  <compiler angle=\"radian\"/>\n  <option gravity=\"{}\"/>\n"
                                "  <worldbody>\n",
                                detail::xml_comment_text(robot.source), detail::urdf_escaped(robot.name), numbers(robot.gravity));
  std::string indent = "    ";
  Placement previous;  // link_placement of the previous link
  for (Index i = 0; i < robot.joint_count(); ++i) {
    const Link& link = robot.links[i];
    const std::string name = link.name.empty() ? fmt::format("link{}", i + 1) : link.name;
    out += fmt::format("{}<body name=\"{}\" {}>\n", indent, detail::urdf_escaped(name),
                       pose_attributes(previous * link.joint_placement));
    indent += "  ";
    const JointLimits& limits = link.file_joint.limits;
    out += fmt::format("{}<joint name=\"{}\" type=\"{}\" axis=\"0 0 1\"{}/>\n", indent,
                       detail::urdf_escaped(joint_name(link, i)), link.joint == JointType::revolute ? "hinge" : "slide",
                       limits.bounded() ? fmt::format(" limited=\"true\" range=\"{} {}\"", limits.lower, limits.upper) : "");
    const auto [axes, moments] = principal_axes(link.inertia_com);
    out += fmt::format("{}<inertial {} mass=\"{}\" diaginertia=\"{}\"/>\n", indent,
                       pose_attributes(Placement{link.link_placement.rotation * axes, link.link_placement * link.com}),
                       link.mass, numbers(moments));
    previous = link.link_placement;
  }
  for (Index i = robot.joint_count(); i > 0; --i) {
    indent.resize(indent.size() - 2);
    out += indent + "</body>\n";
  }
  out += "  </worldbody>\n";
  // A mimic joint: MuJoCo's joint equality, q1 = polycoef[0] + polycoef[1] q2.
  std::string equalities;
  for (Index i = 0; i < robot.joint_count(); ++i)
    if (const auto& mimic = robot.links[i].mimic)
      equalities += fmt::format("    <joint joint1=\"{}\" joint2=\"{}\" polycoef=\"{} {} 0 0 0\"/>\n",
                                detail::urdf_escaped(joint_name(robot.links[i], i)),
                                detail::urdf_escaped(joint_name(robot.links[mimic->leader], mimic->leader)),
                                mimic->offset, mimic->multiplier);
  if (!equalities.empty()) out += "  <equality>\n" + equalities + "  </equality>\n";
  return out + "</mujoco>\n";
}

Robot load_mjcf(const std::string& path, const ChainSelection& selection, const GeometryOptions& geometry) {
  std::array<char, 1000> error{};
  const std::unique_ptr<mjModel, decltype(&mj_deleteModel)> model(mj_loadXML(path.c_str(), nullptr, error.data(),
                                                                             static_cast<int>(error.size())),
                                                                  mj_deleteModel);
  if (!model) throw InputError(fmt::format("{}: MuJoCo's compiler refused it: {}", path, error.data()));
  const Vector3 gravity(model->opt.gravity[0], model->opt.gravity[1], model->opt.gravity[2]);
  Robot robot =
      parse_urdf(model_as_urdf(*model, path), path + " (as compiled by MuJoCo, in URDF)", selection, gravity, geometry);
  robot.source = path;
  for (std::string& warning : unread_geoms(*model, path, geometry)) robot.warnings.push_back(std::move(warning));
  // URDF needs limits on a prismatic joint; an unlimited MuJoCo slide joint has none.
  for (Link& link : robot.links) {
    const int joint = mj_name2id(model.get(), mjOBJ_JOINT, link.file_joint.name.c_str());
    if (joint >= 0 && model->jnt_type[joint] == mjJNT_SLIDE && !model->jnt_limited[joint]) link.file_joint.limits = JointLimits{};
    if (joint >= 0) link.file_joint.type = model->jnt_type[joint] == mjJNT_SLIDE ? "slide" : "hinge";
  }
  return robot;
}

}  // namespace cfw
