// One joint's transform (private to libcfw): L_{i-1} -> L_i for joint value q (see robot.hpp).
#pragma once

#include <cfw/robot.hpp>

#include <Eigen/Geometry>

namespace cfw::detail {

// joint_placement * Motion(q) * link_placement: L_i's axes and origin in L_{i-1}.
inline Placement link_transform(const Link& link, double q) {
  Placement motion;
  if (link.joint == JointType::revolute)
    motion.rotation = Eigen::AngleAxisd(q, Vector3::UnitZ()).toRotationMatrix();
  else
    motion.translation = Vector3(0, 0, q);
  return link.joint_placement * motion * link.link_placement;
}

inline Matrix3 skew(const Vector3& v) {
  Matrix3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

void check_state_sizes(const Robot& robot, Index q, Index qd, Index qdd);

}  // namespace cfw::detail
