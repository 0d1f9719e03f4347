// The native robot file (YAML): framework/src/robot/robot_file.cpp and framework/src/yaml/yaml.cpp.
#include "robot_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cfw::fuzz::expect_clean_errors([&] { cfw::fuzz::check_robot(cfw::parse_robot(cfw::fuzz::text(data, size), "fuzz.yaml")); });
  return 0;
}
