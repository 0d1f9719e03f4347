// The direct recursive Newton-Euler path, in the base frame: the reference the regressor is
// tested against, and what analysis reports use.
#include "kinematics.hpp"

#include <cfw/newton_euler.hpp>
#include <cfw/error.hpp>

#include <fmt/format.h>

#include <cmath>

namespace cfw {

namespace detail {
void check_state_sizes(const Robot& robot, Index q, Index qd, Index qdd) {
  const Index n = robot.joint_count();
  if (q != n || qd != n || qdd != n)
    throw Error(fmt::format("joint state sizes {}, {}, {} do not match the robot's {} joints", q, qd, qdd, n));
}
}  // namespace detail

std::vector<Wrench> reaction_wrenches(const Robot& robot, const VectorRef& q, const VectorRef& qd,
                                      const VectorRef& qdd) {
  detail::check_state_sizes(robot, q.size(), qd.size(), qdd.size());
  const Index n = robot.joint_count();
  struct LinkState {
    Matrix3 joint_frame;          // orientation of J_i
    Vector3 joint_origin;         // origin of J_i
    Vector3 com;                  // mass centre, base frame
    Vector3 force, moment_com;    // m (a_c - g) and the Euler moment about the COM
  };
  std::vector<LinkState> links(n);

  // Pose, angular velocity and acceleration of L_{i-1}, and the acceleration of its origin.
  Matrix3 rotation = Matrix3::Identity();
  Vector3 origin = Vector3::Zero(), omega = Vector3::Zero(), omega_dot = Vector3::Zero();
  Vector3 origin_acceleration = Vector3::Zero();
  const auto rigid_offset = [&](const Vector3& d) -> Vector3 { return omega_dot.cross(d) + omega.cross(omega.cross(d)); };
  for (Index i = 0; i < n; ++i) {
    const Link& link = robot.links[i];
    const Placement t = detail::link_transform(link, q[i]);
    LinkState& s = links[i];
    // The joint origin is fixed to the parent; the link origin moves with the child.
    const Vector3 to_joint = rotation * link.joint_placement.translation;
    s.joint_frame = rotation * link.joint_placement.rotation;
    s.joint_origin = origin + to_joint;
    const Vector3 joint_acceleration = origin_acceleration + rigid_offset(to_joint);
    const Vector3 axis = s.joint_frame.col(2);
    const Vector3 d = rotation * t.translation - to_joint;  // joint origin -> link origin
    if (link.joint == JointType::revolute) {
      omega_dot += qdd[i] * axis + omega.cross(qd[i] * axis);
      omega += qd[i] * axis;
      origin_acceleration = joint_acceleration + rigid_offset(d);
    } else {
      origin_acceleration = joint_acceleration + rigid_offset(d) + 2 * omega.cross(qd[i] * axis) + qdd[i] * axis;
    }
    origin += rotation * t.translation;
    rotation = rotation * t.rotation;
    const Vector3 com_offset = rotation * link.com;
    s.com = origin + com_offset;
    const Matrix3 inertia = rotation * link.inertia_com * rotation.transpose();
    s.force = link.mass * (origin_acceleration + rigid_offset(com_offset) - robot.gravity);
    s.moment_com = inertia * omega_dot + omega.cross(inertia * omega);
  }

  std::vector<Wrench> wrenches(n);
  Vector3 force = Vector3::Zero(), moment = Vector3::Zero();  // on link i+1 at J_{i+1}'s origin
  for (Index i = n - 1; i >= 0; --i) {
    const LinkState& s = links[i];
    const Vector3 child_joint = i + 1 < n ? links[i + 1].joint_origin : s.joint_origin;
    moment = s.moment_com + (s.com - s.joint_origin).cross(s.force) + moment +
             (child_joint - s.joint_origin).cross(force);
    force = s.force + force;
    wrenches[i] << s.joint_frame.transpose() * force, s.joint_frame.transpose() * moment;
  }
  return wrenches;
}

double drive_effort(JointType joint, const Wrench& wrench) {
  return joint == JointType::revolute ? wrench[moment_z] : wrench[force_z];
}

std::vector<Index> wrench_rows(JointType joint, Quantity quantity, MomentMode mode) {
  const bool drop_axis = mode == MomentMode::constraint;
  if (quantity == Quantity::force) {
    if (drop_axis && joint == JointType::prismatic) return {force_x, force_y};
    return {force_x, force_y, force_z};
  }
  if (drop_axis && joint == JointType::revolute) return {moment_x, moment_y};
  return {moment_x, moment_y, moment_z};
}

}  // namespace cfw
