// Joint reactions by recursive Newton-Euler, and the linear regressor that makes them cheap.
#pragma once

#include <cfw/robot.hpp>
#include <cfw/trajectory.hpp>
#include <cfw/types.hpp>

#include <vector>

namespace cfw {

// The wrench that link i-1 exerts on link i at O_i, gravity included, in F_i: rows as WrenchRow.
using Wrench = Eigen::Matrix<double, 6, 1>;

// Direct recursive Newton-Euler at one state: one wrench per joint. The reference path.
std::vector<Wrench> reaction_wrenches(const Robot& robot, const VectorRef& q, const VectorRef& qd,
                                      const VectorRef& qdd);

// The drive torque (revolute) or force (prismatic): the wrench component along the joint axis.
double drive_effort(JointType joint, const Wrench& wrench);

// Which wrench rows a magnitude is taken over. `full` is the paper's |n| (axis component
// included); `constraint` drops the actuated component (the moment about a revolute axis, the
// force along a prismatic one): what the bearings carry.
enum class MomentMode { full, constraint };
enum class Quantity { force, moment };
std::vector<Index> wrench_rows(JointType joint, Quantity quantity, MomentMode mode);

// Reactions are linear in the inertial parameters: w_i(t) = Y_i(t) phi. The regressor holds, for
// every joint i, the stacked rows of Y_i over all samples: row r*N + t is wrench row r at sample
// t; only the columns of links i..n are stored (the others are zero).
class Regressor {
 public:
  Regressor(const Robot& robot, const Trajectory& trajectory);

  Index joint_count() const { return static_cast<Index>(blocks_.size()); }
  Index sample_count() const { return samples_; }
  Index parameter_count() const { return joint_count() * kLinkParameters; }
  JointType joint_type(Index joint) const { return joint_types_[joint]; }
  // First stored parameter column of joint i's block (= 10 i).
  Index first_column(Index joint) const { return joint * kLinkParameters; }
  // (6N) x 10(n-i) block, rows ordered wrench-row-major.
  const Matrix& block(Index joint) const { return blocks_[joint]; }
  // Wrench at one joint and sample for stacked parameters phi.
  Wrench wrench(Index joint, Index sample, const VectorRef& parameters) const;

 private:
  Index samples_ = 0;
  std::vector<JointType> joint_types_;
  std::vector<Matrix> blocks_;
};

// Per-sample reactions of one robot along a trajectory (for analysis and CSV output).
struct ReactionHistory {
  std::vector<std::vector<Wrench>> wrench;  // [sample][joint]
  // samples x joints: magnitudes over wrench_rows(.., full / constraint), and the drive effort
  Matrix force, force_constraint, moment, moment_constraint, effort;
};
ReactionHistory reaction_history(const Robot& robot, const Trajectory& trajectory);

struct RmsTable {
  Vector force, force_constraint, moment, moment_constraint, effort;  // one per joint
};
RmsTable rms_table(const ReactionHistory& history);

}  // namespace cfw
