// cfw bench's plan: the cases of a case file (docs/bench.md), the solvers, and the jobs (case x
// solver) with their merged solver options, every plugin and option checked before any job runs.
#pragma once

#include "bench/bench.hpp"

#include <cfw/io.hpp>
#include <cfw/optimization.hpp>
#include <cfw/registry.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cfw::bench {

// --- documented constants (docs/bench.md) ---
constexpr int kDefaultRepetitions = 3;
constexpr double kDefaultTolerance = 1e-6;  // relative objective gap above which a result is a failure
constexpr double kFeasibility = 1e-6;       // constraint violation up to which a point counts as feasible
inline const std::vector<std::string> kDefaultSolvers = {"ipopt", "nlopt:slsqp", "nlopt:mma", "nlopt:ccsaq",
                                                         "nlopt:cobyla"};

// One option as given, and where (for messages): "file:line: field" or "--solver-opt ...".
struct Setting {
  std::string key, value, where;
};
using OptionList = std::vector<Setting>;

// A later setting of a key replaces the earlier one (and moves to the end, so that a search for
// the setting that makes a plugin refuse its options blames the one in effect).
void merge(OptionList& into, const Setting& setting);
OptionAssignments assignments(const OptionList& settings);

// Solver options by solver: SOLVER (all its algorithms) or SOLVER:ALGORITHM, in the order given.
using SolverSettings = std::vector<std::pair<std::string, OptionList>>;
// Where each SOLVER or SOLVER:ALGORITHM key of any solver options was given, to check it names a solver.
using SpecPlaces = std::map<std::string, std::string>;

struct SolverSpec {
  std::string spec, plugin, algorithm;  // "nlopt:mma": plugin nlopt, algorithm mma
};

struct Case {
  std::string name, where;                  // where: "file:line: cases[i]"
  std::string robot_file, trajectory_file;  // "" for the built-in ones
  std::string model, objective;
  OptionList model_options, objective_options;
  SolverSettings solver_options;
  OptimizationRequest request;  // robot and trajectory loaded; solver fields set per job
};

struct Job {
  std::size_t case_index = 0, solver_index = 0;
  OptionAssignments solver_options;  // merged, algorithm first
};

struct Plan {
  std::string file;
  std::vector<Case> cases;
  std::vector<SolverSpec> solvers;
  int repetitions = kDefaultRepetitions;
  double tolerance = kDefaultTolerance;
  std::vector<Job> jobs;                              // case-major: job = case * solvers + solver
  std::map<std::string, std::shared_ptr<void>> keep;  // an instance per plugin: its library stays loaded
};

// --- the case file (case_file.cpp) ---

// The case file (settings.case_file, else the default set) read and checked into a plan: every
// plugin created with its options, every robot and trajectory loaded. Throws InputError naming
// the file, line and field, or PluginError.
Plan read_plan(const Settings& settings, const PluginRegistry& registry);

// The default case set: installed beside the executable (<prefix>/share/cfw/bench/cases), else
// the source tree this cfw was built from.
std::string default_case_file();

// --- the solvers and the jobs (plan.cpp) ---

using PluginFactory = std::function<std::shared_ptr<void>(const OptionAssignments&)>;
// Creates a plugin with `settings`; when it refuses them, finds the first setting that makes it
// refuse (adding them one by one) and names where it was given (else `where`).
std::shared_ptr<void> validated(const OptionList& settings, const std::string& where, const PluginFactory& create);

// Case and solver names go into CSV fields and file-system-like contexts unquoted: letters,
// digits and _ - . + (and ':' when `colon`).
bool plain_name(const std::string& name, bool colon);

// --solvers "a, b:c": the entries, trimmed; InputError for an empty one.
std::vector<std::string> split_solver_list(const std::string& text);

// "nlopt:mma" -> solver nlopt with algorithm=mma; checked against the plugin's options (`where`
// starts each message).
SolverSpec parse_spec(const PluginRegistry& registry, const std::string& spec, const std::string& where);

// The listed solvers (spec, where), each parsed; a spec listed twice is an InputError.
std::vector<SolverSpec> checked_solvers(const PluginRegistry& registry,
                                        const std::vector<std::pair<std::string, std::string>>& specs);

// --solver-opt SOLVER:key=value (SOLVER a name or NAME:ALGORITHM), each with its place in `places`.
SolverSettings command_line_solver_options(const std::vector<std::string>& texts, SpecPlaces& places);

// Every solver options key must name a solver (the listed ones need not include it).
void check_solver_option_keys(const PluginRegistry& registry, const SpecPlaces& places,
                              const std::vector<SolverSpec>& solvers);

// A solver's options for one case: its algorithm, then from each layer (the file's, the case's,
// the command line's) the bare name's settings and then its spec's, later ones replacing earlier.
OptionList merged_solver_options(const SolverSpec& solver, const std::vector<const SolverSettings*>& layers);

// The jobs, case-major, each solver created with its merged options (checked now rather than when
// the job runs; the instance kept in plan.keep).
void plan_jobs(Plan& plan, const SolverSettings& file_options, const SolverSettings& command_line_options,
               const PluginRegistry& registry);

}  // namespace cfw::bench
