// The linear regressor that makes joint reactions cheap: w_i(t) = Y_i(t) phi. Private to libcfw (not
// installed): plugins see it through ReactionModel (cfw/reactions.hpp), whose layout does not
// depend on this one.
#pragma once

#include <cfw/newton_euler.hpp>
#include <cfw/robot.hpp>
#include <cfw/trajectory.hpp>
#include <cfw/types.hpp>

#include <vector>

namespace cfw {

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

}  // namespace cfw
