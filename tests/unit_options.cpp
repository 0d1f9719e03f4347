#include <cfw/error.hpp>
#include <cfw/options.hpp>

#include <doctest/doctest.h>

using namespace cfw;

namespace {
const std::vector<OptionSpec> kSpecs{
    {"tol", OptionType::real, "1e-8", "tolerance", {}},
    {"max_iter", OptionType::integer, "100", "iterations", {}},
    {"algorithm", OptionType::choice, "slsqp", "algorithm", {"slsqp", "mma"}},
    {"weights", OptionType::real_list, "0.5", "weights", {}},
    {"verbose", OptionType::boolean, "false", "talk", {}},
};
}

TEST_CASE("options: defaults, given values and typed access") {
  const Options o = Options::parse("solver x", kSpecs, {{"tol", "1e-10"}, {"weights", "1,2,3"}});
  CHECK(o.real("tol") == 1e-10);
  CHECK(o.integer("max_iter") == 100);
  CHECK(o.text("algorithm") == "slsqp");
  CHECK(o.real_list("weights") == std::vector<double>{1, 2, 3});
  CHECK_FALSE(o.boolean("verbose"));
  CHECK(o.is_given("tol"));
  CHECK_FALSE(o.is_given("max_iter"));
}

TEST_CASE("options: unknown keys and bad values are errors that help") {
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"tool", "1"}}),
                       "solver x: unknown option 'tool' (did you mean 'tol'?); valid options: tol, max_iter, algorithm, "
                       "weights, verbose",
                       OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"tol", "nan"}}),
                       "solver x: option tol=nan is invalid: expected a finite number", OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"max_iter", "1.5"}}),
                       "solver x: option max_iter=1.5 is invalid: expected an integer", OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"algorithm", "bfgs"}}),
                       "solver x: option algorithm=bfgs is invalid: expected one of slsqp, mma", OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"weights", "1,,2"}}),
                       doctest::Contains("expected finite numbers separated by commas"), OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"tol", "1"}, {"tol", "2"}}),
                       "solver x: option tol is given more than once", OptionError);
  CHECK_THROWS_WITH_AS(parse_assignment("tol", "--solver-opt"), "--solver-opt: 'tol' is not of the form key=value",
                       OptionError);
}

TEST_CASE("options: a per-item list is one value for every item or one per item, refused otherwise") {
  CHECK(Options::parse("objective x", kSpecs, {}).real_list("weights", 3, "joint") == std::vector<double>{0.5, 0.5, 0.5});
  const Options three = Options::parse("objective x", kSpecs, {{"weights", "1,2,3"}});
  CHECK(three.real_list("weights", 3, "joint") == std::vector<double>{1, 2, 3});
  CHECK_THROWS_WITH_AS(three.real_list("weights", 6, "joint"),
                       "objective x: option weights=1,2,3 is invalid: expected one value or one per joint (6), got 3",
                       OptionError);
  CHECK_THROWS_WITH_AS(three.real_list("weights", 2, "harmonic"),
                       "objective x: option weights=1,2,3 is invalid: expected one value or one per harmonic (2), got 3",
                       OptionError);
}

TEST_CASE("options: a plugin's own default that does not parse is the plugin's fault, not the user's") {
  std::vector<OptionSpec> specs = kSpecs;
  specs[0].default_value = "1e-8x";
  specs[4].default_value = "maybe";
  const Options defaults = Options::parse("solver x", specs, {});
  CHECK_THROWS_WITH_AS(defaults.real("tol"),
                       "solver x: the plugin's declared default of option tol ('1e-8x') is not a finite number (a bug in "
                       "the plugin, not in the options given)",
                       PluginError);
  CHECK_THROWS_AS(defaults.boolean("verbose"), PluginError);
  // The user's value replaces the bad default, and is checked as usual.
  CHECK(Options::parse("solver x", specs, {{"tol", "1e-6"}}).real("tol") == 1e-6);
}

TEST_CASE("options: back-end keys pass through under the plugin's prefix") {
  const Options o = Options::parse("solver ipopt", kSpecs, {{"ipopt.mu_init", "0.1"}, {"tol", "1"}}, "ipopt");
  REQUIRE(o.native().size() == 1);
  CHECK(o.native()[0] == std::pair<std::string, std::string>{"mu_init", "0.1"});
  CHECK_THROWS_WITH_AS(Options::parse("solver x", kSpecs, {{"ipopt.mu_init", "0.1"}}),
                       doctest::Contains("unknown option 'ipopt.mu_init'"), OptionError);
}

TEST_CASE("options: declared ranges are checked for integers, reals and each entry of a list") {
  const std::vector<OptionSpec> specs{
      {"tol", OptionType::real, "1e-8", "tolerance", {}, above(0)},
      {"max_iter", OptionType::integer, "100", "iterations", {}, at_least(0, 1000)},
      {"weights", OptionType::real_list, "0.5", "weights", {}, at_least(0, 1e6)},
  };
  CHECK(Options::parse("solver x", specs, {{"tol", "1e-300"}, {"max_iter", "1000"}, {"weights", "0,1e6"}})
            .real_list("weights") == std::vector<double>{0, 1e6});
  CHECK_THROWS_WITH_AS(Options::parse("solver x", specs, {{"tol", "0"}}),
                       "solver x: option tol=0 is invalid: out of range: expected a value in (0, inf)", OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", specs, {{"max_iter", "1001"}}),
                       "solver x: option max_iter=1001 is invalid: out of range: expected a value in [0, 1000]",
                       OptionError);
  CHECK_THROWS_WITH_AS(Options::parse("solver x", specs, {{"weights", "1,1e308"}}),
                       "solver x: option weights=1,1e308 is invalid: out of range: 1e+308 is not in [0, 1e+06]",
                       OptionError);
  CHECK(to_string(OptionRange{}).empty());
}
