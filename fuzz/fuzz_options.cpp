// Plugin option strings (framework/src/core/options.cpp): one `key=value` per line, checked against a
// table with an option of every type, and a native prefix. A value that Options::parse accepted
// must then read back through its typed accessor without an error.
#include "fuzz_support.hpp"

#include <cfw/options.hpp>

#include <sstream>

namespace {

const std::vector<cfw::OptionSpec> kSpecs = {
    {"flag", cfw::OptionType::boolean, "false", "a bool", {}},
    {"count", cfw::OptionType::integer, "3", "an int", {}},
    {"scale", cfw::OptionType::real, "0.5", "a real", {}},
    {"label", cfw::OptionType::text, "", "a string", {}},
    {"mode", cfw::OptionType::choice, "full", "a choice", {"full", "constraint"}},
    {"weights", cfw::OptionType::real_list, "1,2", "a real list", {}},
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cfw::fuzz::expect_clean_errors([&] {
    std::istringstream lines(cfw::fuzz::text(data, size));
    cfw::OptionAssignments given;
    for (std::string line; std::getline(lines, line);) given.push_back(cfw::parse_assignment(line, "--fuzz-opt"));
    const cfw::Options options = cfw::Options::parse("fuzz", kSpecs, given, "native");
    try {
      (void)options.boolean("flag");
      (void)options.integer("count");
      (void)options.real("scale");
      (void)options.text("label");
      (void)options.text("mode");
      (void)options.real_list("weights");
      for (const cfw::OptionSpec& spec : kSpecs) (void)options.is_given(spec.name);
    } catch (const cfw::OptionError& e) {
      cfw::fuzz::fail("an accepted option does not read back", typeid(e), e.what());
    }
  });
  return 0;
}
