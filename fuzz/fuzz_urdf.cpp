// URDF import (framework/src/robot/urdf.cpp: TinyXML and urdfdom), and the write-back of what it accepted:
// to_urdf of an accepted robot must read back as the same chain.
#include "robot_common.hpp"

#include <cfw/urdf.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cfw::fuzz::expect_clean_errors([&] {
    const cfw::Robot robot = cfw::parse_urdf(cfw::fuzz::text(data, size), "fuzz.urdf");
    cfw::fuzz::check_robot(robot);
    cfw::Robot written;
    try {
      written = cfw::parse_urdf(cfw::to_urdf(robot), "written.urdf");
    } catch (const cfw::InputError& e) {
      cfw::fuzz::fail("the URDF written for an accepted robot is refused", typeid(e), e.what());
    }
    cfw::fuzz::require(written.joint_count() == robot.joint_count(), "the written URDF has the same joints");
  });
  return 0;
}
