// What cfw run and cfw analyze share: the robot and trajectory options and their loading, and
// the declaration of their output files.
#pragma once

#include "plot.hpp"
#include "plot_options.hpp"

#include <cfw/io.hpp>
#include <cfw/robot.hpp>
#include <cfw/trajectory.hpp>

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cfw::cli {

struct InputOptions {
  std::string robot, trajectory, output, csv_directory, urdf_output, mjcf_output;
  std::vector<std::string> plugin_path;
  bool allow_untrusted_plugins = false;
  ChainSelection chain;            // --base, --tip, --fixed-base (and --lock, parsed from `locks`)
  std::vector<std::string> locks;  // --lock JOINT=VALUE
  bool strict_limits = false;
  std::string density_directory;           // cfw run --density-out DIR
  std::string geometry = "collision";      // --geometry collision|visual|none
  std::vector<std::string> package_paths;  // --package-path NAME=DIR
};

void add_input_options(CLI::App& command, InputOptions& input);

// --lock JOINT=VALUE, the value a finite number.
std::pair<std::string, double> parse_lock(const std::string& text);

// The robot (--robot or the default PUMA), its warnings printed on stderr.
Robot load_robot(const InputOptions& input);
// The trajectory, checked against the robot file's joint limits: warnings, or with --strict-limits an error.
Trajectory load_trajectory(const InputOptions& input, const Robot& robot);

// KEY=VALUE texts of `flag` as option assignments.
OptionAssignments assignments(const std::vector<std::string>& texts, const char* flag);

// DIR/NAME, for the files of --csv DIR.
std::string csv_path(const std::string& directory, const std::string& name);

// Every output of run or analyze, declared before any work (csv_names: the files of --csv DIR);
// the caller adds the inputs the kernel does not read itself, then prepares.
void declare_outputs(OutputTransaction& outputs, const InputOptions& input,
                     const std::optional<plot::Options>& figures, const std::vector<std::string>& csv_names);

}  // namespace cfw::cli
