// YAML trajectory files (framework/src/motion/trajectory_yaml.cpp: cycloidal, quintic, via, csv, tasks) for a
// 6-joint robot. Beside the input, in the same directory: samples.csv (6 joints) and part.yaml
// (a cycloidal trajectory) for the csv and tasks types to refer to; the input itself is input.yaml.
#include "trajectory_common.hpp"

namespace {

void write_companions() {
  static const bool written = [] {
    std::string csv = "time,q1,q2,q3,q4,q5,q6\n";
    for (int k = 0; k < 8; ++k)
      csv += std::to_string(0.25 * k) + "," + std::to_string(0.1 * k) + ",0,0," + std::to_string(0.01 * k * k) + ",0,0\n";
    cfw::fuzz::write("samples.csv", csv);
    cfw::fuzz::write("part.yaml", "type: cycloidal\nsamples: 11\n");
    return true;
  }();
  (void)written;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  write_companions();
  const std::string path = cfw::fuzz::write("input.yaml", cfw::fuzz::text(data, size));
  cfw::fuzz::expect_clean_errors([&] { cfw::fuzz::check_trajectory(cfw::load_trajectory(path, 6), 6); });
  return 0;
}
