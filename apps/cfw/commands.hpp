// cfw's commands (docs/commands.md): each one's options, bound to a field of Arguments, and a
// function that runs the command the command line chose. main.cpp parses and maps errors to
// exit codes.
#pragma once

#include "bench/bench.hpp"
#include "inputs.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace cfw::cli {

// What cfw run shows on the terminal while the solver works (--quiet, --verbose).
struct Display {
  bool quiet = false, verbose = false;
};

struct RunArguments {
  InputOptions input;
  PlotOptions plot;
  Display display;
  std::string model, objective, solver, evaluation = "regressor";
  std::vector<std::string> model_options, objective_options, solver_options;
  double time_limit = 0;
};

struct PlotArguments {
  std::string csv_directory, output, moment = "full";
  PlotOptions plot;  // its format and size (--format, --size)
};

// The plugin search options of cfw plugins and cfw describe.
struct PluginArguments {
  std::vector<std::string> path;
  bool allow_untrusted = false;
};

// Every command's options, as CLI11 fills them.
struct Arguments {
  RunArguments run;
  InputOptions analyze_input;
  PlotOptions analyze_plot;
  PlotArguments plot;
  bench::Settings bench;
  PluginArguments plugins;  // cfw plugins and cfw describe
  std::string describe_name, help_topic;
};

// The subcommands, to tell which one the command line chose.
struct Commands {
  CLI::App *run, *analyze, *plot, *bench, *plugins, *describe, *help;
};

// Adds every command to `app`, its options bound to `arguments`.
Commands add_commands(CLI::App& app, Arguments& arguments);

// Runs the command the parsed command line chose; returns its exit code or throws (exit_codes.hpp).
int run_chosen(const CLI::App& app, const Commands& commands, const Arguments& arguments);

// cfw run (run_command.cpp).
void add_run_options(CLI::App& command, RunArguments& run);
int run_command(const RunArguments& run);

}  // namespace cfw::cli
