// Per-sample reactions along a trajectory by the direct path (newton_euler.cpp), their RMS table,
// and the check that they stay finite.
#include <cfw/error.hpp>
#include <cfw/reaction_history.hpp>

#include <fmt/format.h>

#include <cmath>

namespace cfw {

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
