// Joint trajectories sampled at the instants where reactions are evaluated.
#pragma once

#include <cfw/robot.hpp>
#include <cfw/spline.hpp>  // differentiate_by_spline, smooth_by_spline: here before the split
#include <cfw/types.hpp>

#include <string>
#include <vector>

namespace cfw {

// One task of a task set: a run of consecutive samples and its share of the duty cycle.
struct Task {
  std::string name;
  Index first = 0, count = 0;  // samples first .. first + count - 1
  double weight = 1;           // relative; shares are weight / sum of weights
};

struct Trajectory {
  std::string source;  // file it was read from, or a description of the built-in one
  Vector time;         // seconds, strictly increasing within each task
  Matrix q, qd, qdd;   // samples x joints (rad or m, and their derivatives)
  std::vector<Task> tasks;  // empty: one task of all samples

  Index sample_count() const { return time.size(); }
  Index joint_count() const { return q.cols(); }
  // Weight of each sample in a mean over the duty cycle: share_k / N_k for the samples of task k
  // (1/N each for a single task). Sums to 1; the mean square of a reaction is sum_t w_t v(t)^2.
  Vector sample_weights() const;
};

// A task set from its parts, in order (each a plain trajectory, same joints, positive weight).
struct NamedTrajectory {
  std::string name;
  Trajectory trajectory;
  double weight = 1;
};
Trajectory combine_tasks(const std::vector<NamedTrajectory>& parts, const std::string& source);

// Throws InputError naming both sources when the trajectory has another number of joints.
void require_same_joints(const Trajectory& trajectory, const std::string& robot_source, Index robot_joints);

// Eq. (28) of the paper: theta(t) = theta0 + (thetaT - theta0)/T (t - T/(2 pi) sin(2 pi t / T)).
struct CycloidalJoint {
  double start = 0, end = 0, period = 10;  // rad (or m), rad (or m), s
};
Trajectory cycloidal_trajectory(const std::vector<CycloidalJoint>& joints, Index samples);
// The default: every joint 0 -> 180 deg in T = 10 s, 1001 samples.
Trajectory default_trajectory(Index joints);
// The default for `robot`: the same, except that a joint whose position limits do not hold that
// travel starts at 0 clamped into its limits and moves pi (rad or m) toward its farther limit,
// stopping at the limit (docs/formats.md, "Trajectory"); mimic joints follow their leaders. A robot without
// limits or mimic joints gets default_trajectory(n).
Trajectory default_trajectory(const Robot& robot);

// Sets the columns of every mimic joint of the robot from its leader's: q = multiplier * q_leader +
// offset, qd and qdd = multiplier times the leader's (whatever the trajectory gave for them).
void follow_mimic_joints(const Robot& robot, Trajectory& trajectory);

// The trajectory against the robot file's joint limits: for each joint whose position leaves its
// limits, or whose |velocity| exceeds its bound, one line naming the joint, the first such sample
// and its value. Empty when the trajectory keeps every limit.
std::vector<std::string> joint_limit_violations(const Robot& robot, const Trajectory& trajectory);

// Quintic point to point: theta(t) = theta0 + (thetaT - theta0)(10 s^3 - 15 s^4 + 6 s^5), s = t/T,
// the lowest-degree polynomial with zero velocity and acceleration at both ends.
struct QuinticJoint {
  double start = 0, end = 0, duration = 10;  // rad (or m), rad (or m), s
};
Trajectory quintic_trajectory(const std::vector<QuinticJoint>& joints, Index samples);

// A path through via points (times[k], positions[k]), times >= 0 and strictly increasing: the
// quintic spline with continuous derivatives up to the fourth at the inner vias and zero velocity
// and acceleration at the first and last, i.e. the path of least integral of squared jerk through
// the vias. Two vias give the quintic point-to-point motion.
struct ViaJoint {
  std::vector<double> times;      // s
  std::vector<double> positions;  // rad (or m)
};
// Each joint rests at its first position before its first time and at its last after its last
// time; the samples are uniform over [0, latest last time].
Trajectory via_trajectory(const std::vector<ViaJoint>& joints, Index samples);

// A trajectory file: YAML (.yaml/.yml: cycloidal, quintic, via points, or a CSV file to smooth;
// see docs/formats.md) or CSV (time,q1..qn or time,q1..qn,qd1..qdn,qdd1..qddn). Angles of revolute
// joints are in radians in CSV files. A CSV header (first line, starting with `time`) may name the
// columns by `joint_names` instead, in any order. Throws InputError naming the file, line and field.
Trajectory load_trajectory(const std::string& path, Index joints, const std::vector<std::string>& joint_names = {});

}  // namespace cfw
