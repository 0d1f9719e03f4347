// Joint reactions by recursive Newton-Euler at one state, and the wrench rows a magnitude takes.
#pragma once

#include <cfw/robot.hpp>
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

}  // namespace cfw
