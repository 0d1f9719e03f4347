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

// Reactions are linear in the inertial parameters: w_i(t) = Y_i(t) phi, where Y_i(t) is 6 x 10n
// and only the columns of links i..n are non-zero. The regressor keeps, per joint and wrench row,
// the Gram matrix sum_t w_t y_r(t) y_r(t)^T (over those columns), accumulated once; per-sample rows
// are recomputed on request (memory stays O(parameters^2), not O(samples)).
class Regressor {
 public:
  Regressor(const Robot& robot, const Trajectory& trajectory);

  Index joint_count() const { return static_cast<Index>(grams_.size()); }
  Index sample_count() const { return trajectory_.sample_count(); }
  const Trajectory& trajectory() const { return trajectory_; }
  const Robot& robot() const { return robot_; }
  Index parameter_count() const { return joint_count() * kLinkParameters; }
  JointType joint_type(Index joint) const { return joint_types_[joint]; }
  // Weighted sum over samples, sum_t w_t y y^T (w = the trajectory's sample_weights(), so this is
  // the mean over the duty cycle), for one wrench row of one joint: 10(n-i) x 10(n-i), over the
  // parameters of links i..n (parameters 10 i .. 10 n - 1).
  const Matrix& row_gram(Index joint, Index wrench_row) const { return grams_[joint][wrench_row]; }
  // The given wrench rows at every sample: row k*N + t is wrench_rows[k] at sample t.
  RowMatrix rows(Index joint, const std::vector<Index>& wrench_rows) const;
  // Wrench at one joint and sample for stacked parameters phi.
  Wrench wrench(Index joint, Index sample, const VectorRef& parameters) const;

 private:
  Robot robot_;
  Trajectory trajectory_;
  std::vector<JointType> joint_types_;
  std::vector<std::vector<Matrix>> grams_;  // [joint][wrench row]
};

// Per-sample reactions of one robot along a trajectory (for analysis and CSV output).
struct ReactionHistory {
  std::vector<std::vector<Wrench>> wrench;  // [sample][joint]
  // samples x joints: magnitudes over wrench_rows(.., full / constraint), and the drive effort
  Matrix force, force_constraint, moment, moment_constraint, effort;
  Vector weight;  // the trajectory's sample_weights(): RMS values are over the duty cycle
};
ReactionHistory reaction_history(const Robot& robot, const Trajectory& trajectory);

// The largest reaction force (N) or moment (N m) accepted: far above any machine, far enough below
// the double range that sums of squares over 10^6 samples, and their products, stay finite.
inline constexpr double kLargestReaction = 1e50;

// The check of a loaded robot and trajectory together (analyze, run and bench call it once, after
// loading): finite inputs can still give reactions above kLargestReaction (gravity -1e300, a
// mass of 1e200 kg). Throws InputError naming the input to blame (gravity, a link's mass, the
// trajectory's motion) and the first sample.
void check_finite_reactions(const Robot& robot, const Trajectory& trajectory);

struct RmsTable {
  Vector force, force_constraint, moment, moment_constraint, effort;  // one per joint
};
RmsTable rms_table(const ReactionHistory& history);

}  // namespace cfw
