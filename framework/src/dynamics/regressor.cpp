// The reaction regressor, built with a body-frame recursion of its own (it shares no dynamics
// code with the direct path in newton_euler.cpp, so the tests comparing them mean something).
#include "kinematics.hpp"
#include "memory.hpp"
#include "regressor.hpp"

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

// Wrench that link k needs at L_k's origin (inertial minus gravity), in L_k, per parameter:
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

// Calls visit(sample, joint, Y) for every sample in [first, last) and every joint, with Y the
// 6 x 10(n-i) regressor of joint i's wrench (links i..n, moved to J_i's origin, in J_i).
template <class Visit>
void visit_samples(const Robot& robot, const Trajectory& trajectory, Index first, Index last, Visit&& visit) {
  const Index n = robot.joint_count();
  std::vector<Matrix3> joint_rotation(n);      // orientation of J_i in the base frame
  std::vector<Vector3> joint_origin(n);        // J_i's origin in the base frame
  Matrix base_blocks(6, kLinkParameters * n);  // each link's wrench about the base origin
  Matrix wrench(6, kLinkParameters * n);
  for (Index s = first; s < last; ++s) {
    Matrix3 rotation = Matrix3::Identity();
    Vector3 origin = Vector3::Zero();
    // Body-frame velocities of the previous link, expressed in its frame L_{i-1}.
    Vector3 omega = Vector3::Zero(), omega_dot = Vector3::Zero(), accel = Vector3::Zero();
    for (Index k = 0; k < n; ++k) {
      const Link& link = robot.links[k];
      const double q = trajectory.q(s, k), qd = trajectory.qd(s, k), qdd = trajectory.qdd(s, k);
      const Placement t = detail::link_transform(link, q);
      const Matrix3 to_child = t.rotation.transpose();
      // In L_{i-1}: the joint axis, the joint origin (fixed to the parent) and joint -> link origin.
      const Vector3 z = link.joint_placement.rotation.col(2);
      const Vector3& to_joint = link.joint_placement.translation;
      const Vector3 p = t.translation - to_joint;
      joint_rotation[k] = rotation * link.joint_placement.rotation;
      joint_origin[k] = origin + rotation * to_joint;
      const Vector3 joint_accel = accel + omega_dot.cross(to_joint) + omega.cross(omega.cross(to_joint));
      if (link.joint == JointType::revolute) {
        const Vector3 omega_child = to_child * (omega + qd * z);
        const Vector3 omega_dot_child = to_child * (omega_dot + qdd * z + omega.cross(qd * z));
        const Vector3 p_child = to_child * p;
        accel = to_child * joint_accel + omega_dot_child.cross(p_child) +
                omega_child.cross(omega_child.cross(p_child));
        omega = omega_child;
        omega_dot = omega_dot_child;
      } else {
        accel = to_child * (joint_accel + omega_dot.cross(p) + omega.cross(omega.cross(p)) +
                            2 * omega.cross(qd * z) + qdd * z);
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
      // Sum of links i..n, moved to J_i's origin and expressed in J_i.
      const Matrix3 to_joint = joint_rotation[i].transpose();
      const Index columns = kLinkParameters * (n - i);
      const auto links = base_blocks.rightCols(columns);
      auto joint_wrench = wrench.leftCols(columns);
      joint_wrench.topRows<3>().noalias() = to_joint * links.topRows<3>();
      joint_wrench.bottomRows<3>().noalias() =
          to_joint * (links.bottomRows<3>() - detail::skew(joint_origin[i]) * links.topRows<3>());
      visit(s, i, joint_wrench);
    }
  }
}

// Samples per chunk when accumulating Gram matrices: large enough for blocked products, small
// enough that the buffers stay in cache.
constexpr Index kChunk = 128;

// The Gram matrices and chunk buffers of every joint: joint i's cover the 10(n-i) parameters of
// links i..n, so the whole grows with n^3.
double regressor_bytes(Index joints) {
  double doubles = 0;
  for (Index i = 0; i < joints; ++i) {
    const double columns = static_cast<double>(kLinkParameters * (joints - i));
    doubles += kWrenchRows * (columns * columns + kChunk * columns);
  }
  return doubles * sizeof(double);
}

}  // namespace

Regressor::Regressor(const Robot& robot, const Trajectory& trajectory)
    : robot_(robot), trajectory_(trajectory) {
  const Index n = robot.joint_count(), N = trajectory.sample_count();
  require_same_joints(trajectory, robot.source, robot.joint_count());
  require_memory(regressor_bytes(n), fmt::format("the reaction regressor of {} links ({} Gram matrices of up to {} x {})",
                                                 n, kWrenchRows * n, kLinkParameters * n, kLinkParameters * n));
  for (const Link& link : robot.links) joint_types_.push_back(link.joint);
  grams_.resize(n);
  std::vector<RowMatrix> chunks(n);  // row r * kChunk + s: wrench row r at the chunk's sample s
  for (Index i = 0; i < n; ++i) {
    const Index columns = kLinkParameters * (n - i);
    grams_[i].assign(kWrenchRows, Matrix::Zero(columns, columns));
    chunks[i].resize(kWrenchRows * kChunk, columns);
  }
  const Vector root_weights = trajectory.sample_weights().cwiseSqrt();
  for (Index first = 0; first < N; first += kChunk) {
    const Index count = std::min(kChunk, N - first);
    visit_samples(robot, trajectory, first, first + count, [&](Index s, Index i, const auto& y) {
      for (Index r = 0; r < kWrenchRows; ++r) chunks[i].row(r * kChunk + s - first) = root_weights[s] * y.row(r);
    });
    for (Index i = 0; i < n; ++i)
      for (Index r = 0; r < kWrenchRows; ++r)
        grams_[i][r].selfadjointView<Eigen::Lower>().rankUpdate(chunks[i].middleRows(r * kChunk, count).transpose());
  }
  for (auto& joint : grams_)
    for (auto& gram : joint) gram = gram.selfadjointView<Eigen::Lower>();
}

RowMatrix Regressor::rows(Index joint, const std::vector<Index>& wrench_rows) const {
  const Index N = sample_count();
  RowMatrix result(static_cast<Index>(wrench_rows.size()) * N, kLinkParameters * (joint_count() - joint));
  visit_samples(robot_, trajectory_, 0, N, [&](Index s, Index i, const auto& y) {
    if (i != joint) return;
    for (std::size_t k = 0; k < wrench_rows.size(); ++k) result.row(static_cast<Index>(k) * N + s) = y.row(wrench_rows[k]);
  });
  return result;
}

Wrench Regressor::wrench(Index joint, Index sample, const VectorRef& parameters) const {
  if (parameters.size() != parameter_count())
    throw Error(fmt::format("parameter vector has {} entries, expected {}", parameters.size(), parameter_count()));
  Wrench w = Wrench::Zero();
  visit_samples(robot_, trajectory_, sample, sample + 1, [&](Index, Index i, const auto& y) {
    if (i == joint) w = y * parameters.tail(y.cols());
  });
  return w;
}

}  // namespace cfw
