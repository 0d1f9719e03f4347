#include "inputs.hpp"

#include "outputs.hpp"
#include "plugin_options.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/geometry.hpp>
#include <cfw/urdf.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace cfw::cli {

namespace {

std::vector<std::string> joint_names(const Robot& robot) {
  std::vector<std::string> names;
  for (const Link& link : robot.links) names.push_back(link.file_joint.name);
  return names;
}

}  // namespace

void add_input_options(CLI::App& command, InputOptions& input) {
  command.add_option("--robot", input.robot, "robot file (native YAML, URDF or MJCF); default: the paper's PUMA 560");
  command.add_option("--trajectory", input.trajectory,
                     "trajectory file (.yaml: cycloidal, quintic, via, csv or tasks; or .csv samples); default: "
                     "eq. (28), 1001 samples");
  command.add_option("--urdf-out", input.urdf_output,
                     "write the design (run: optimized; analyze: as given) as URDF to this file")
      ->check(outputs::non_empty_path());
  command.add_option("--mjcf-out", input.mjcf_output,
                     "write the design (run: optimized; analyze: as given) as MJCF (MuJoCo XML) to this file")
      ->check(outputs::non_empty_path());
  command.add_option("--output", input.output, "write the result as JSON to this file")
      ->check(outputs::non_empty_path());
  command.add_option("--csv", input.csv_directory, "write per-sample reactions as CSV into this directory")
      ->check(outputs::non_empty_path());
  cli::add_plugin_options(command, input.plugin_path, input.allow_untrusted_plugins);
  command.add_option("--tip", input.chain.tip, "URDF/MJCF tree: the link (body) that ends the chain to analyse");
  command.add_option("--base", input.chain.base, "URDF/MJCF tree: the link (body) the chain starts from (default: the root)");
  command.add_option("--lock", input.locks,
                     "JOINT=VALUE (rad or m): hold a joint off the chain there (repeatable; default 0 clamped into its "
                     "limits)");
  command.add_flag("--fixed-base", input.chain.fixed_base, "weld floating and planar joints at their origin");
  command.add_option("--geometry", input.geometry,
                     "URDF elements giving each link's geometry: collision (default), visual or none");
  command.add_option("--package-path", input.package_paths,
                     "NAME=DIR: package://NAME/... mesh URIs are DIR/... (repeatable; also CFW_PACKAGE_PATH)");
  command.add_flag("--strict-limits", input.strict_limits,
                   "a trajectory outside a joint's position or velocity limit is an error, not a warning");
}

std::pair<std::string, double> parse_lock(const std::string& text) {
  const auto [joint, value] = parse_assignment(text, "--lock");
  double number = 0;
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), number);
  if (error != std::errc() || end != value.data() + value.size() || !std::isfinite(number))
    throw InputError(fmt::format("--lock {}: expected JOINT=VALUE with a finite number (rad or m), got '{}'", text, value));
  return {joint, number};
}

Robot load_robot(const InputOptions& input) {
  ChainSelection chain = input.chain;
  for (const std::string& lock : input.locks) chain.locks.push_back(parse_lock(lock));
  if (input.robot.empty() && !chain.empty())
    throw InputError("--base, --tip, --lock and --fixed-base choose a chain in a URDF or MJCF --robot; the "
                     "default robot is one chain already");
  GeometryOptions geometry;
  geometry.elements = geometry_elements(input.geometry);
  for (const std::string& path : input.package_paths)
    geometry.package_paths.push_back(parse_assignment(path, "--package-path"));
  Robot robot = input.robot.empty() ? default_robot() : cfw::load_robot(input.robot, chain, geometry);
  for (const std::string& warning : robot.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  return robot;
}


Trajectory load_trajectory(const InputOptions& input, const Robot& robot) {
  Trajectory trajectory =
      input.trajectory.empty() ? default_trajectory(robot)
                               : cfw::load_trajectory(input.trajectory, robot.joint_count(), joint_names(robot));
  follow_mimic_joints(robot, trajectory);
  check_finite_reactions(robot, trajectory);
  const std::vector<std::string> violations = joint_limit_violations(robot, trajectory);
  if (input.strict_limits && !violations.empty())
    throw InputError(fmt::format("trajectory {} (--strict-limits): {}", trajectory.source, fmt::join(violations, "; ")));
  for (const std::string& violation : violations)
    std::fprintf(stderr, "warning: trajectory %s: %s\n", trajectory.source.c_str(), violation.c_str());
  return trajectory;
}

OptionAssignments assignments(const std::vector<std::string>& texts, const char* flag) {
  OptionAssignments result;
  for (const auto& text : texts) result.push_back(parse_assignment(text, flag));
  return result;
}

std::string csv_path(const std::string& directory, const std::string& name) {
  return (std::filesystem::path(directory) / name).string();
}

void declare_outputs(OutputTransaction& outputs, const InputOptions& input,
                     const std::optional<cfw::plot::Options>& figures, const std::vector<std::string>& csv_names) {
  if (!input.output.empty()) outputs.add_output(input.output, "--output");
  if (!input.urdf_output.empty()) outputs.add_output(input.urdf_output, "--urdf-out");
  if (!input.mjcf_output.empty()) outputs.add_output(input.mjcf_output, "--mjcf-out");
  if (!input.csv_directory.empty())
    for (const std::string& name : csv_names) outputs.add_output(csv_path(input.csv_directory, name), "--csv", true);
  if (figures) cfw::plot::declare_figures(outputs, *figures, cfw::plot::kReactionFigures, "--plot");
}

}  // namespace cfw::cli
