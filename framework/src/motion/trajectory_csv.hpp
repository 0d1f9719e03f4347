// CSV trajectory files, for the YAML reader (a `csv` trajectory names one) and load_trajectory.
#pragma once

#include <cfw/trajectory.hpp>

#include <string>
#include <vector>

namespace cfw::detail {

// A CSV trajectory file as given; with_derivatives tells whether it has qd and qdd columns.
Trajectory read_csv_trajectory(const std::string& path, Index joints, const std::vector<std::string>& joint_names,
                               bool& with_derivatives);
// The same, with velocities and accelerations from differentiate_by_spline when the file has none.
Trajectory load_csv_trajectory(const std::string& path, Index joints, const std::vector<std::string>& names);

}  // namespace cfw::detail
