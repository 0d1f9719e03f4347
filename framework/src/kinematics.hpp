// One joint's DH transform (private to libcfw): F_i -> F_{i+1} for joint value q.
#pragma once

#include <cfw/robot.hpp>

#include <Eigen/Geometry>

namespace cfw::detail {

struct JointTransform {
  Matrix3 rotation;    // columns: F_{i+1}'s axes in F_i
  Vector3 translation; // O_i -> O_{i+1} in F_i
};

// T_i = Rz(theta) Tz(b) Tx(a) Rx(alpha), with q added to theta (revolute) or b (prismatic).
inline JointTransform joint_transform(const Link& link, double q) {
  const double theta = link.theta + (link.joint == JointType::revolute ? q : 0);
  const double b = link.b + (link.joint == JointType::prismatic ? q : 0);
  const double ct = std::cos(theta), st = std::sin(theta);
  JointTransform t;
  t.rotation = Eigen::AngleAxisd(theta, Vector3::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(link.alpha, Vector3::UnitX()).toRotationMatrix();
  t.translation = Vector3(link.a * ct, link.a * st, b);
  return t;
}

inline Matrix3 skew(const Vector3& v) {
  Matrix3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

void check_state_sizes(const Robot& robot, Index q, Index qd, Index qdd);

}  // namespace cfw::detail
