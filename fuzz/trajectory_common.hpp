// What every trajectory that load_trajectory accepts must satisfy (the reactions rely on it).
#pragma once

#include "fuzz_support.hpp"

#include <cfw/trajectory.hpp>

namespace cfw::fuzz {

inline void check_trajectory(const Trajectory& t, Index joints) {
  const Index n = t.sample_count();
  require(n >= 2, "a trajectory has at least 2 samples");
  require(t.joint_count() == joints && t.qd.cols() == joints && t.qdd.cols() == joints, "one column per joint");
  require(t.q.rows() == n && t.qd.rows() == n && t.qdd.rows() == n, "one row per sample");
  require(t.time.allFinite() && t.q.allFinite() && t.qd.allFinite() && t.qdd.allFinite(),
          "times, positions, velocities and accelerations are finite");
  const Vector weights = t.sample_weights();
  require(weights.allFinite() && (weights.array() >= 0).all() && std::abs(weights.sum() - 1) < 1e-9,
          "sample weights are non-negative and sum to 1");
}

}  // namespace cfw::fuzz
