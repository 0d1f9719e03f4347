// cfw bench case files (apps/cfw/bench/case_file.cpp), checked as `cfw bench` does before solving:
// with the sevenpoint, rms, ipopt and nlopt plugins of this build. Beside the input (input.yaml): robot.yaml
// (the planar 2R arm) and trajectory.yaml (cycloidal) for cases to refer to.
#include "fuzz_support.hpp"

#include "bench/bench.hpp"

#include <cfw/io.hpp>
#include <cfw/registry.hpp>

#include <dlfcn.h>

// libFuzzer reads the coverage counters of every module it has seen, so a plugin that the registry
// unloads would leave it reading unmapped memory: every plugin is loaded first with RTLD_NODELETE,
// which keeps it loaded for good.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const auto& entry : std::filesystem::directory_iterator(cfw::PluginRegistry::default_directory()))
    if (entry.path().extension() == ".so" && ::dlopen(entry.path().c_str(), RTLD_NOW | RTLD_NODELETE) == nullptr)
      cfw::fuzz::fail("cannot load", typeid(void), ::dlerror());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cfw::PluginRegistry registry;
  static const bool companions = [] {
    cfw::fuzz::write("robot.yaml", cfw::read_text_file(CFW_SOURCE_DIR "/data/robots/planar2r.yaml", "robot"));
    cfw::fuzz::write("trajectory.yaml", "type: cycloidal\nsamples: 11\n");
    return true;
  }();
  (void)companions;
  cfw::bench::Settings settings;
  settings.case_file = cfw::fuzz::write("input.yaml", cfw::fuzz::text(data, size));
  cfw::fuzz::expect_clean_errors([&] { cfw::bench::check_case_file(settings, registry); }, true);
  return 0;
}
