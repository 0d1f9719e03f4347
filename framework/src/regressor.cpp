// The reaction regressor, built with a body-frame recursion of its own (it shares no dynamics
// code with the direct path in dynamics.cpp, so the tests comparing them mean something).
#include "kinematics.hpp"

#include <cfw/dynamics.hpp>
#include <cfw/error.hpp>

#include <fmt/format.h>

namespace cfw {

namespace {

using LinkBlock = Eigen::Matrix<double, 6, 10>;

// I w as a linear function of the six inertia entries (Ixx Iyy Izz Ixy Iyz Ixz).
Eigen::Matrix<double, 3, 6> inertia_action(const Vector3& w) {
  Eigen::Matrix<double, 3, 6> m;
  m << w.x(), 0, 0, w.y(), 0, w.z(),  //
      0, w.y(), 0, w.x(), w.z(), 0,   //
      0, 0, w.z(), 0, w.y(), w.x();
  return m;
}

// Wrench that link k needs at O_{k+1} (inertial minus gravity), in F_{k+1}, per parameter:
//   f = m (a - g) + (w_dot^ + w^ w^) h,   n = (I w_dot + w x I w) + h x (a - g).
LinkBlock link_block(const Vector3& omega, const Vector3& omega_dot, const Vector3& accel_minus_gravity) {
  LinkBlock block = LinkBlock::Zero();
  const Matrix3 w = detail::skew(omega);
  block.block<3, 1>(0, 0) = accel_minus_gravity;
  block.block<3, 3>(0, 1) = detail::skew(omega_dot) + w * w;
  block.block<3, 3>(3, 1) = -detail::skew(accel_minus_gravity);
  block.block<3, 6>(3, 4) = inertia_action(omega_dot) + w * inertia_action(omega);
  return block;
}

}  // namespace

Regressor::Regressor(const Robot& robot, const Trajectory& trajectory) : samples_(trajectory.sample_count()) {
  const Index n = robot.joint_count(), N = samples_;
  if (trajectory.joint_count() != n)
    throw InputError(fmt::format("trajectory {} has {} joints but robot {} has {}", trajectory.source,
                                 trajectory.joint_count(), robot.source, n));
  for (const Link& link : robot.links) joint_types_.push_back(link.joint);
  blocks_.resize(n);
  for (Index i = 0; i < n; ++i) blocks_[i].setZero(kWrenchRows * N, kLinkParameters * (n - i));

  std::vector<Matrix3> joint_rotation(n);   // orientation of F_i in the base frame
  std::vector<Vector3> joint_origin(n);     // O_i in the base frame
  Matrix base_blocks(6, kLinkParameters * n);  // each link's wrench about the base origin
  for (Index s = 0; s < N; ++s) {
    Matrix3 rotation = Matrix3::Identity();
    Vector3 origin = Vector3::Zero();
    // Body-frame velocities of the previous link, expressed in its frame F_i.
    Vector3 omega = Vector3::Zero(), omega_dot = Vector3::Zero(), accel = Vector3::Zero();
    for (Index k = 0; k < n; ++k) {
      const Link& link = robot.links[k];
      const double q = trajectory.q(s, k), qd = trajectory.qd(s, k), qdd = trajectory.qdd(s, k);
      const detail::JointTransform t = detail::joint_transform(link, q);
      const Matrix3 to_child = t.rotation.transpose();
      const Vector3 z = Vector3::UnitZ();
      joint_rotation[k] = rotation;
      joint_origin[k] = origin;
      if (link.joint == JointType::revolute) {
        const Vector3 omega_child = to_child * (omega + qd * z);
        const Vector3 omega_dot_child = to_child * (omega_dot + qdd * z + omega.cross(qd * z));
        const Vector3 p = to_child * t.translation;
        accel = to_child * accel + omega_dot_child.cross(p) + omega_child.cross(omega_child.cross(p));
        omega = omega_child;
        omega_dot = omega_dot_child;
      } else {
        const Vector3& p = t.translation;
        accel = to_child * (accel + omega_dot.cross(p) + omega.cross(omega.cross(p)) + 2 * omega.cross(qd * z) +
                            qdd * z);
        omega = to_child * omega;
        omega_dot = to_child * omega_dot;
      }
      origin += rotation * t.translation;
      rotation = rotation * t.rotation;
      const Vector3 gravity = rotation.transpose() * robot.gravity;
      const LinkBlock local = link_block(omega, omega_dot, accel - gravity);
      // To the base frame, moments about the base origin.
      auto base = base_blocks.middleCols<kLinkParameters>(k * kLinkParameters);
      base.topRows<3>() = rotation * local.topRows<3>();
      base.bottomRows<3>() = rotation * local.bottomRows<3>() + detail::skew(origin) * base.topRows<3>();
    }
    for (Index i = 0; i < n; ++i) {
      // Sum of links i..n, moved to O_i and expressed in F_i.
      const Matrix3 to_joint = joint_rotation[i].transpose();
      const auto links = base_blocks.rightCols(kLinkParameters * (n - i));
      Eigen::Matrix<double, 6, Eigen::Dynamic> wrench(6, links.cols());
      wrench.topRows<3>() = to_joint * links.topRows<3>();
      wrench.bottomRows<3>() = to_joint * (links.bottomRows<3>() - detail::skew(joint_origin[i]) * links.topRows<3>());
      for (Index r = 0; r < kWrenchRows; ++r) blocks_[i].row(r * N + s) = wrench.row(r);
    }
  }
}

Wrench Regressor::wrench(Index joint, Index sample, const VectorRef& parameters) const {
  if (parameters.size() != parameter_count())
    throw Error(fmt::format("parameter vector has {} entries, expected {}", parameters.size(), parameter_count()));
  const Matrix& block = blocks_[joint];
  const auto phi = parameters.tail(block.cols());
  Wrench w;
  for (Index r = 0; r < kWrenchRows; ++r) w[r] = block.row(r * samples_ + sample).dot(phi);
  return w;
}

}  // namespace cfw
