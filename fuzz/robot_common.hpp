// What every robot that a parser accepts must satisfy (the dynamics rely on it).
#pragma once

#include "fuzz_support.hpp"

#include <cfw/robot.hpp>

namespace cfw::fuzz {

inline void check_robot(const Robot& robot) {
  require(robot.joint_count() > 0, "a robot has at least one link");
  require(robot.gravity.allFinite(), "gravity is finite");
  for (const Link& link : robot.links) {
    require(std::isfinite(link.mass) && link.mass > 0, "link masses are finite and positive");
    require(link.com.allFinite() && link.inertia_com.allFinite(), "COM and inertia are finite");
    require(link.joint_placement.rotation.allFinite() && link.joint_placement.translation.allFinite() &&
                link.link_placement.rotation.allFinite() && link.link_placement.translation.allFinite(),
            "link and joint placements are finite");
    require(check_realizability(link_parameters(link.mass, link.com, link.inertia_com)).realizable(),
            "every link is physically realizable");
  }
}

}  // namespace cfw::fuzz
