#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

#include <cstdlib>

using namespace cfw;

namespace {
std::string fixture(const char* dir) { return std::string(CFW_FIXTURE_DIR) + "/" + dir; }
}  // namespace

TEST_CASE("plugins: the shipped plugins are found beside libcfw, with their options") {
  const PluginRegistry registry;
  std::vector<std::string> names;
  for (const auto& entry : registry.list_all()) {
    names.push_back(to_string(entry.info.kind) + "/" + entry.info.name);
    CHECK_FALSE(entry.info.summary.empty());
    CHECK(entry.file.find("cfw_" + to_string(entry.info.kind) + "_" + entry.info.name + ".so") != std::string::npos);
  }
  // Every plugin built from plugins/, in search order (kind, then name).
  CHECK(names == std::vector<std::string>{"model/cloud", "model/counterweight", "model/eightpoint", "model/fourpoint",
                                          "model/sevenpoint", "objective/harmonic", "objective/max", "objective/rms",
                                          "objective/sum", "objective/torque", "solver/ipopt", "solver/nlopt"});
  CHECK(registry.find(PluginKind::solver, "ipopt").info.native_option_prefix == "ipopt");
}

TEST_CASE("plugins: unknown names list what is available") {
  const PluginRegistry registry;
  CHECK_THROWS_WITH_AS(registry.create_solver("snopt", {}),
                       doctest::Contains("unknown solver 'snopt'; available: ipopt, nlopt"), PluginError);
}

TEST_CASE("plugins: files that cannot be trusted are refused by name") {
  CHECK_THROWS_WITH_AS(PluginRegistry({fixture("wrong_api")}).create_model("sevenpoint", {}),
                       doctest::Contains("cfw_model_wrong_api.so: plugin API version 5, but this cfw has API version 4"),
                       PluginError);
  CHECK_THROWS_WITH_AS(PluginRegistry({fixture("no_descriptor")}).list(PluginKind::model),
                       doctest::Contains("cfw_model_no_descriptor.so: not a cfw plugin (no cfw_plugin_descriptor symbol)"),
                       PluginError);
  CHECK_THROWS_WITH_AS(PluginRegistry({fixture("duplicate")}).create_model("twin", {}),
                       doctest::Contains("cfw_model_twin_b.so: duplicate model plugin 'twin' (also declared by"),
                       PluginError);
  // Other kinds are not affected by a broken model plugin.
  CHECK(PluginRegistry({fixture("wrong_api")}).list(PluginKind::solver).size() == 2);
}

TEST_CASE("plugins: --plugin-path comes first, then CFW_PLUGIN_PATH, then the built-in directory") {
  const Robot robot = default_robot();
  {
    const PluginRegistry registry({fixture("override")});
    const PluginEntry entry = registry.find(PluginKind::model, "sevenpoint");
    CHECK(entry.file.find("override") != std::string::npos);
    CHECK(entry.shadowed.size() == 1);
    CHECK(registry.list(PluginKind::model).size() == 5);  // the override shadows; it adds no name
    CHECK_THROWS_WITH(registry.create_model("sevenpoint", {})->parametrise(robot), "fixture model 'sevenpoint' was used");
  }
  ::setenv("CFW_PLUGIN_PATH", ("/nonexistent:" + fixture("override")).c_str(), 1);
  {
    const PluginRegistry registry;
    CHECK(registry.directories().size() == 3);
    CHECK_THROWS_WITH(registry.create_model("sevenpoint", {})->parametrise(robot), "fixture model 'sevenpoint' was used");
  }
  ::unsetenv("CFW_PLUGIN_PATH");
  CHECK_NOTHROW(PluginRegistry().create_model("sevenpoint", {})->parametrise(robot));
}

TEST_CASE("plugins: options are checked against each plugin's table and its back-end") {
  const PluginRegistry registry;
  CHECK_THROWS_WITH_AS(registry.create_model("sevenpoint", {{"nonnegativ", "true"}}),
                       "model sevenpoint: unknown option 'nonnegativ' (did you mean 'nonnegative'?); valid options: "
                       "nonnegative, mass_min_factor, mass_max_factor",
                       OptionError);
  CHECK_THROWS_WITH_AS(registry.create_solver("ipopt", {{"ipopt.tool", "1e-8"}}), doctest::Contains("tool"), OptionError);
  CHECK_NOTHROW(registry.create_solver("ipopt", {{"ipopt.tol", "1e-9"}}));
  CHECK_THROWS_WITH_AS(registry.create_solver("nlopt", {{"algorithm", "bfgs"}}),
                       doctest::Contains("expected one of slsqp, mma, ccsaq, cobyla, auglag"), OptionError);
}
