// `cfw bench`: every case of a case file (bench/cases/*.yaml, format in docs/bench.md) solved by every
// listed solver, repeated for timing; a table, JSON and CSV of the results, and Dolan-More
// performance profiles over solve time and evaluations (drawn by plot.cpp). Jobs (case x solver)
// run on a std::thread pool and, in an MPI build started by mpirun, round-robin over the ranks;
// the results never depend on either (only the timings do).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace cfw {
class PluginRegistry;
}

namespace cfw::bench {

struct Settings {
  std::string case_file;                    // empty: the default case set (bench/cases/default.yaml)
  std::string solvers;                      // --solvers a,b:c,...; empty: the case file's list
  std::vector<std::string> solver_options;  // --solver-opt SOLVER:key=value
  int repetitions = 0;                      // 0: the case file's (default 3)
  double tolerance = -1;                    // < 0: the case file's (default 1e-6)
  int jobs = 0;                             // 0: the hardware's cores (per rank: divided among the node's ranks)
  bool quiet = false;
  std::string output, csv;                  // JSON and CSV files
  std::string plot_directory, plot_format = "both", plot_size = "1200x800";
  std::vector<std::string> plugin_path;
  bool allow_untrusted_plugins = false;  // --allow-untrusted-plugins
};

void add_options(CLI::App& command, Settings& settings);

// Returns the exit code, or throws the errors that main() maps to exit codes (InputError 2,
// PluginError 3, plot::PlotError 5, anything else 1). Under MPI only rank 0 throws; the other
// ranks return the same code without printing.
int run(const Settings& settings);

// Reads and checks the case file as run() does before it solves anything (solvers, plugins and
// their options, robots, trajectories), throwing the same errors; the case-file fuzz target's entry.
void check_case_file(const Settings& settings, const PluginRegistry& registry);

// The number of processes mpirun started (1 when not under mpirun), from the launcher's
// environment: other commands refuse to run more than once over.
int mpi_processes();

}  // namespace cfw::bench
