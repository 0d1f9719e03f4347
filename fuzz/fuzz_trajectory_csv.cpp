// CSV trajectory samples (framework/src/motion/trajectory_csv.cpp: time,q1 or time,q1,qd1,qdd1 with velocities and
// accelerations) for a 1-joint robot, then the spline differentiation.
#include "trajectory_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cfw::fuzz::write("input.csv", cfw::fuzz::text(data, size));
  cfw::fuzz::expect_clean_errors([&] { cfw::fuzz::check_trajectory(cfw::load_trajectory(path, 1), 1); });
  return 0;
}
