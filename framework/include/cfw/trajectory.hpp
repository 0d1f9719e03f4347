// Joint trajectories sampled at the instants where reactions are evaluated.
#pragma once

#include <cfw/types.hpp>

#include <string>
#include <vector>

namespace cfw {

struct Trajectory {
  std::string source;  // file it was read from, or a description of the built-in one
  Vector time;         // strictly increasing, seconds
  Matrix q, qd, qdd;   // samples x joints (rad or m, and their derivatives)

  Index sample_count() const { return time.size(); }
  Index joint_count() const { return q.cols(); }
};

// Throws InputError naming both sources when the trajectory has another number of joints.
void require_same_joints(const Trajectory& trajectory, const std::string& robot_source, Index robot_joints);

// Eq. (28) of the paper: theta(t) = theta0 + (thetaT - theta0)/T (t - T/(2 pi) sin(2 pi t / T)).
struct CycloidalJoint {
  double start = 0, end = 0, period = 10;  // rad (or m), rad (or m), s
};
Trajectory cycloidal_trajectory(const std::vector<CycloidalJoint>& joints, Index samples);
// The default: every joint 0 -> 180 deg in T = 10 s, 1001 samples.
Trajectory default_trajectory(Index joints);

// Velocities and accelerations of sampled positions from a not-a-knot cubic spline through them
// (the spline's first and second derivatives at the samples).
void differentiate_by_spline(const Vector& time, const Matrix& q, Matrix& qd, Matrix& qdd);

// A trajectory file: YAML (.yaml/.yml, see README.md) or CSV (time,q1..qn or
// time,q1..qn,qd1..qdn,qdd1..qddn). Angles of revolute joints are in radians in CSV files.
// Throws InputError naming the file, line and field.
Trajectory load_trajectory(const std::string& path, Index joints);

}  // namespace cfw
