// Per-sample reactions along a trajectory (analysis, CSV output), their RMS table, their finiteness.
#pragma once

#include <cfw/newton_euler.hpp>
#include <cfw/robot.hpp>
#include <cfw/trajectory.hpp>
#include <cfw/types.hpp>

#include <vector>

namespace cfw {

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
