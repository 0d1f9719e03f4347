// The direct recursive Newton-Euler path, in the base frame: the reference the regressor is
// tested against, and what analysis reports use.
#include "kinematics.hpp"

#include <cfw/dynamics.hpp>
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

namespace {
double rows_norm(const Wrench& w, const std::vector<Index>& rows) {
  double sum = 0;
  for (const Index r : rows) sum += w[r] * w[r];
  return std::sqrt(sum);
}
}  // namespace

ReactionHistory reaction_history(const Robot& robot, const Trajectory& trajectory) {
  const Index N = trajectory.sample_count(), n = robot.joint_count();
  require_same_joints(trajectory, robot.source, robot.joint_count());
  ReactionHistory h;
  h.weight = trajectory.sample_weights();
  h.wrench.resize(N);
  for (Matrix* m : {&h.force, &h.force_constraint, &h.moment, &h.moment_constraint, &h.effort}) m->resize(N, n);
  for (Index s = 0; s < N; ++s) {
    h.wrench[s] = reaction_wrenches(robot, trajectory.q.row(s).transpose(), trajectory.qd.row(s).transpose(),
                                    trajectory.qdd.row(s).transpose());
    for (Index j = 0; j < n; ++j) {
      const JointType type = robot.links[j].joint;
      const Wrench& w = h.wrench[s][j];
      h.force(s, j) = rows_norm(w, wrench_rows(type, Quantity::force, MomentMode::full));
      h.force_constraint(s, j) = rows_norm(w, wrench_rows(type, Quantity::force, MomentMode::constraint));
      h.moment(s, j) = rows_norm(w, wrench_rows(type, Quantity::moment, MomentMode::full));
      h.moment_constraint(s, j) = rows_norm(w, wrench_rows(type, Quantity::moment, MomentMode::constraint));
      h.effort(s, j) = drive_effort(type, w);
    }
  }
  return h;
}

RmsTable rms_table(const ReactionHistory& history) {
  const auto rms = [&](const Matrix& m) -> Vector { return (m.array().square().matrix().transpose() * history.weight).cwiseSqrt(); };
  return {rms(history.force), rms(history.force_constraint), rms(history.moment), rms(history.moment_constraint),
          rms(history.effort)};
}

namespace {

// Reactions below kLargestReaction (N, N m; docs/formats.md): the objectives sum their squares
// over up to 10^6 samples, and the certificate multiplies those sums again, so finite squares
// are not enough (gravity -1e120 on the PUMA overflowed inside the certificate).
bool finite_reactions(const Robot& robot, const VectorRef& q, const VectorRef& qd, const VectorRef& qdd) {
  for (const Wrench& w : reaction_wrenches(robot, q, qd, qdd))
    if (!(w.head<3>().norm() <= kLargestReaction) || !(w.tail<3>().norm() <= kLargestReaction)) return false;
  return true;
}

// The input that makes the reactions at one state overflow, as well as can be told by putting
// each input back to an ordinary size in turn: gravity (to 9.81 m/s^2), the link masses (to 1 kg).
std::string overflowing_input(const Robot& robot, const Trajectory& trajectory, const VectorRef& q,
                              const VectorRef& qd, const VectorRef& qdd) {
  Index heaviest = 0;
  for (Index i = 0; i < robot.joint_count(); ++i)
    if (robot.links[i].mass > robot.links[heaviest].mass) heaviest = i;
  const std::string mass = fmt::format("{}: links[{}].mass ({} kg, the heaviest link)", robot.source, heaviest,
                                       robot.links[heaviest].mass);
  Robot unit_masses = robot;
  for (Link& link : unit_masses.links) {
    link.inertia_com /= link.mass;
    link.mass = 1;
  }
  Robot no_gravity = robot;
  no_gravity.gravity.setZero();
  const Vector rest = Vector::Zero(q.size());
  if (finite_reactions(no_gravity, q, qd, qdd)) {  // the weight overflows
    Robot ordinary_gravity = robot;
    ordinary_gravity.gravity = robot.gravity.normalized() * 9.81;
    if (finite_reactions(ordinary_gravity, q, rest, rest))
      return fmt::format("{}: gravity ({} {} {}) m/s^2", robot.source, robot.gravity.x(), robot.gravity.y(),
                         robot.gravity.z());
    if (finite_reactions(unit_masses, q, rest, rest)) return mass;
    return fmt::format("{}: the link lengths or mass centres", robot.source);
  }
  unit_masses.gravity.setZero();
  if (finite_reactions(unit_masses, q, qd, qdd)) return mass;
  return fmt::format("{}: the motion (velocities up to {:.3g}, accelerations up to {:.3g} in joint units)",
                     trajectory.source, qd.cwiseAbs().maxCoeff(), qdd.cwiseAbs().maxCoeff());
}

}  // namespace

void check_finite_reactions(const Robot& robot, const Trajectory& trajectory) {
  require_same_joints(trajectory, robot.source, robot.joint_count());
  for (Index s = 0; s < trajectory.sample_count(); ++s) {
    const Vector q = trajectory.q.row(s).transpose(), qd = trajectory.qd.row(s).transpose(),
                 qdd = trajectory.qdd.row(s).transpose();
    if (finite_reactions(robot, q, qd, qdd)) continue;
    throw InputError(fmt::format("{}: the joint reactions at t = {} s (sample {}) are too large for doubles (above "
                                 "{:g} N or N m, where the objectives' sums of squares overflow)",
                                 overflowing_input(robot, trajectory, q, qd, qdd), trajectory.time[s], s + 1,
                                 kLargestReaction));
  }
}

}  // namespace cfw
