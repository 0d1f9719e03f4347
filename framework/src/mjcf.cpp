// MJCF robots, compiled by MuJoCo itself (mj_loadXML) and then read as the URDF of the compiled
// body tree, so that chain selection, merging, checks and --urdf-out are the URDF reader's.
#include "urdf_text.hpp"

#include <cfw/error.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/urdf.hpp>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>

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

// One URDF link per MuJoCo body: its frame is the body's moved to the joint's anchor, so that the
// URDF joint turns about the link origin.
std::string body_link(const mjModel& model, int body, const Vector3& anchor, const std::string& name) {
  const double mass = model.body_mass[body];
  if (!(mass > 0)) return fmt::format("  <link name=\"{}\"/>\n", detail::urdf_escaped(name));
  const Placement frame = placement(model.body_ipos + 3 * body, model.body_iquat + 4 * body);
  const Matrix3 inertia = frame.rotation * Vector3(model.body_inertia[3 * body], model.body_inertia[3 * body + 1],
                                                   model.body_inertia[3 * body + 2]).asDiagonal() *
                          frame.rotation.transpose();
  return fmt::format(
      "  <link name=\"{}\"><inertial>{}<mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" "
      "iyz=\"{}\" izz=\"{}\"/></inertial></link>\n",
      detail::urdf_escaped(name), detail::urdf_origin(Placement{Matrix3::Identity(), frame.translation - anchor}), mass,
      inertia(0, 0), inertia(0, 1), inertia(0, 2), inertia(1, 1), inertia(1, 2), inertia(2, 2));
}

// The compiled model as URDF text: bodies, their joints (hinge: revolute, or continuous without a
// range; slide: prismatic; none: fixed; free and ball: floating, welded only with --fixed-base).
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
        type = "floating";  // free or ball: refused on the chain, welded at the compiled pose with --fixed-base
      }
    }
    out += fmt::format("  <joint name=\"{}\" type=\"{}\"><parent link=\"{}\"/><child link=\"{}\"/>{}{}</joint>\n",
                       detail::urdf_escaped(joint_name), type, detail::urdf_escaped(names[parent]),
                       detail::urdf_escaped(names[b]), detail::urdf_origin(origin), extra);
  }
  return out + "</robot>\n";
}

}  // namespace

Robot load_mjcf(const std::string& path, const ChainSelection& selection) {
  std::array<char, 1000> error{};
  const std::unique_ptr<mjModel, decltype(&mj_deleteModel)> model(mj_loadXML(path.c_str(), nullptr, error.data(),
                                                                             static_cast<int>(error.size())),
                                                                  mj_deleteModel);
  if (!model) throw InputError(fmt::format("{}: MuJoCo's compiler refused it: {}", path, error.data()));
  const Vector3 gravity(model->opt.gravity[0], model->opt.gravity[1], model->opt.gravity[2]);
  Robot robot = parse_urdf(model_as_urdf(*model, path), path + " (as compiled by MuJoCo, in URDF)", selection, gravity);
  robot.source = path;
  // URDF needs limits on a prismatic joint; an unlimited MuJoCo slide joint has none.
  for (Link& link : robot.links) {
    const int joint = mj_name2id(model.get(), mjOBJ_JOINT, link.file_joint.name.c_str());
    if (joint >= 0 && model->jnt_type[joint] == mjJNT_SLIDE && !model->jnt_limited[joint]) link.file_joint.limits = JointLimits{};
    if (joint >= 0) link.file_joint.type = model->jnt_type[joint] == mjJNT_SLIDE ? "slide" : "hinge";
  }
  return robot;
}

}  // namespace cfw
