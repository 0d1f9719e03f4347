#include "bench.hpp"
#include "plugin_options.hpp"

#include "outputs.hpp"
#include "number_checks.hpp"
#include "plot.hpp"
#include "progress.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/optimization.hpp>
#include <cfw/plugin.hpp>
#include <cfw/registry.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#ifdef CFW_WITH_MPI
#include <mpi.h>
#endif

#include <algorithm>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace cfw::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// --- documented constants (docs/bench.md) ---------------------------------------------

constexpr int kDefaultRepetitions = 3;
constexpr double kDefaultTolerance = 1e-6;  // relative objective gap above which a result is a failure
constexpr double kFeasibility = 1e-6;       // constraint violation up to which a point counts as feasible
const std::vector<std::string> kDefaultSolvers = {"ipopt", "nlopt:slsqp", "nlopt:mma", "nlopt:ccsaq", "nlopt:cobyla"};
const std::vector<std::string> kProfileFigures = {"profile_time", "profile_evaluations"};  // time, evaluations

// The exit codes main() gives these exceptions (README.md, "Exit codes"); the ranks of an MPI run
// that do not print need them to exit with the same code as rank 0.
enum Code : int { code_ok = 0, code_internal = 1, code_input = 2, code_plugin = 3, code_plot = 5 };

int code_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const PluginError&) {
    return code_plugin;
  } catch (const InputError&) {
    return code_input;
  } catch (const plot::PlotError&) {
    return code_plot;
  } catch (...) {
    return code_internal;
  }
}

std::string message_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return printable(e.what());  // a job's failure, printed and written: the plugin's text escaped
  } catch (...) {
    return "unknown exception";
  }
}

[[noreturn]] void throw_as(int code, const std::string& message) {
  switch (code) {
    case code_plugin: throw PluginError(message);
    case code_input: throw InputError(message);
    case code_plot: throw plot::PlotError(message);
    default: throw std::runtime_error(message);
  }
}

// --- the case file ---------------------------------------------------------------------------

// Case names and solver names go into CSV fields and file-system-like contexts unquoted.
bool plain_name(const std::string& name, bool colon) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.' && c != '+' &&
        !(colon && c == ':'))
      return false;
  return true;
}

// One option as given, and where (for messages): "file:line: field" or "--solver-opt ...".
struct Setting {
  std::string key, value, where;
};
using OptionList = std::vector<Setting>;

// A later setting of a key replaces the earlier one (and moves to the end, so that a search for
// the setting that makes a plugin refuse its options blames the one in effect).
void merge(OptionList& into, const Setting& setting) {
  into.erase(std::remove_if(into.begin(), into.end(), [&](const Setting& s) { return s.key == setting.key; }),
             into.end());
  into.push_back(setting);
}

OptionAssignments assignments(const OptionList& settings) {
  OptionAssignments out;
  for (const auto& s : settings) out.emplace_back(s.key, s.value);
  return out;
}

// A path written in the case file: relative to the case file's directory.
std::string relative_to(const std::string& case_file, const std::string& path) {
  const fs::path p(path);
  return (p.is_absolute() ? p : (fs::path(case_file).parent_path() / p)).lexically_normal().string();
}

// An option value: a scalar as written, a list of scalars joined by commas (real lists), or
// {file: PATH} for a file relative to the case file.
std::string option_value(const yaml::Context& s, const YAML::Node& node, const std::string& field) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) {
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < node.size(); ++i) parts.push_back(yaml::text(s, node[i], fmt::format("{}[{}]", field, i)));
    if (parts.empty()) s.fail(node, field, "expected a value, got an empty list");
    return fmt::format("{}", fmt::join(parts, ","));
  }
  if (node.IsMap()) {
    yaml::check_keys(s, node, field, {"file"});
    return relative_to(s.file, yaml::text(s, yaml::required(s, node, field, "file"), field + ".file"));
  }
  s.fail(node, field, "expected a value");
}

OptionList option_map(const yaml::Context& s, const YAML::Node& node, const std::string& field) {
  OptionList out;
  if (!node) return out;
  if (node.IsNull()) return out;
  if (!node.IsMap()) s.fail(node, field, "expected a mapping of option names to values");
  for (const auto& entry : node) {
    const std::string key = yaml::key_text(s, entry.first, field, "option names");
    merge(out, {key, option_value(s, entry.second, field + "." + key), s.at(entry.first, field + "." + key)});
  }
  return out;
}

// solver_options: {SOLVER or SOLVER:ALGORITHM: {key: value}}.
using SolverSettings = std::vector<std::pair<std::string, OptionList>>;
SolverSettings solver_option_map(const yaml::Context& s, const YAML::Node& node, const std::string& field,
                                 std::map<std::string, std::string>& spec_where) {
  SolverSettings out;
  if (!node || node.IsNull()) return out;
  if (!node.IsMap()) s.fail(node, field, "expected a mapping of solvers (name or name:algorithm) to their options");
  for (const auto& entry : node) {
    const std::string spec = yaml::key_text(s, entry.first, field, "solver names");
    spec_where.emplace(spec, s.at(entry.first, field + "." + spec));
    out.emplace_back(spec, option_map(s, entry.second, field + "." + spec));
  }
  return out;
}

struct SolverSpec {
  std::string spec, plugin, algorithm;
};

struct Case {
  std::string name, where;  // where: "file:line: cases[i]"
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
  std::vector<Job> jobs;                      // case-major: job = case * solvers + solver
  std::map<std::string, std::shared_ptr<void>> keep;  // an instance per plugin: its library stays loaded
};

// The default case set: installed beside the executable (<prefix>/share/cfw/bench/cases), else the
// source tree this cfw was built from.
std::string default_case_file() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "cfw" / "bench" / "cases" / "default.yaml";
    if (fs::is_regular_file(installed, error)) return installed.lexically_normal().string();
  }
#ifdef CFW_BENCH_CASES_DIR
  const fs::path source = fs::path(CFW_BENCH_CASES_DIR) / "default.yaml";
  if (fs::is_regular_file(source, error)) return source.string();
#endif
  throw InputError(
      "no default case set found (share/cfw/bench/cases/default.yaml beside this cfw, or the source tree's "
      "bench/cases/default.yaml): give a case file");
}

// "nlopt:mma" -> solver nlopt with algorithm=mma; checked against the plugin's options.
SolverSpec parse_spec(const PluginRegistry& registry, const std::string& spec, const std::string& where) {
  SolverSpec out{spec, spec, ""};
  const auto colon = spec.find(':');
  if (colon != std::string::npos) {
    out.plugin = spec.substr(0, colon);
    out.algorithm = spec.substr(colon + 1);
  }
  if (!plain_name(out.plugin, false) || (colon != std::string::npos && !plain_name(out.algorithm, false)))
    throw InputError(fmt::format("{}: '{}' is not a solver: expected NAME or NAME:ALGORITHM (e.g. ipopt, nlopt:slsqp)",
                                 where, spec));
  PluginEntry entry;
  try {
    entry = registry.find(PluginKind::solver, out.plugin);
  } catch (const PluginError& e) {
    throw PluginError(fmt::format("{}: {}", where, e.what()));
  }
  if (!out.algorithm.empty()) {
    const auto option = std::find_if(entry.info.options.begin(), entry.info.options.end(),
                                     [](const OptionSpec& o) { return o.name == "algorithm"; });
    if (option == entry.info.options.end())
      throw InputError(fmt::format("{}: solver {} has no algorithm option: write '{}' (options as solver_options)", where,
                                   out.plugin, out.plugin));
    if (!option->choices.empty() &&
        std::find(option->choices.begin(), option->choices.end(), out.algorithm) == option->choices.end()) {
      const std::string suggestion = closest_match(out.algorithm, option->choices);
      throw InputError(fmt::format("{}: solver {} has no algorithm '{}'{}; expected one of {}", where, out.plugin,
                                   out.algorithm,
                                   suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion),
                                   fmt::join(option->choices, ", ")));
    }
  }
  return out;
}

// Creates the plugin with `settings`; when it refuses them, finds the first setting that makes it
// refuse (adding them one by one) and names where it was given.
template <class Create>
std::shared_ptr<void> validated(const OptionList& settings, const std::string& where, Create create) {
  try {
    return create(assignments(settings));
  } catch (const PluginError& e) {
    throw PluginError(fmt::format("{}: {}", where, e.what()));
  } catch (const OptionError& e) {
    OptionList prefix;
    for (const Setting& setting : settings) {
      prefix.push_back(setting);
      try {
        create(assignments(prefix));
      } catch (const OptionError& inner) {
        throw OptionError(fmt::format("{}: {}", setting.where, inner.what()));
      }
    }
    throw OptionError(fmt::format("{}: {}", where, e.what()));
  }
}

Plan read_plan(const Settings& settings, const PluginRegistry& registry) {
  Plan plan;
  plan.file = settings.case_file.empty() ? default_case_file() : settings.case_file;
  const yaml::Context s{plan.file};
  const YAML::Node root = load_yaml_file(plan.file, "case");
  if (!root || root.IsNull()) throw InputError(fmt::format("{}: empty case file: expected cases: [...]", plan.file));
  yaml::check_keys(s, root, "", {"description", "repetitions", "tolerance", "solvers", "solver_options", "cases"});

  if (const YAML::Node node = root["repetitions"]) {
    long value = 0;
    bool ok = node.IsScalar();
    try {
      if (ok) value = node.as<long>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
    if (!ok || value < 1 || value > 1000000)
      s.fail(node, "repetitions", fmt::format("expected a whole number of at least 1, got '{}'",
                                              node.IsScalar() ? node.Scalar() : std::string("(not a number)")));
    plan.repetitions = static_cast<int>(value);
  }
  if (const YAML::Node node = root["tolerance"]) {
    double value = -1;
    bool ok = node.IsScalar();
    try {
      if (ok) value = node.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
    if (!ok || !std::isfinite(value) || value < 0)
      s.fail(node, "tolerance", fmt::format("expected a finite number >= 0, got '{}'",
                                            node.IsScalar() ? node.Scalar() : std::string("(not a number)")));
    plan.tolerance = value;
  }
  if (settings.repetitions > 0) plan.repetitions = settings.repetitions;
  if (settings.tolerance >= 0) plan.tolerance = settings.tolerance;

  // Solvers: --solvers, else the file's list, else the default list.
  std::vector<std::pair<std::string, std::string>> specs;  // spec, where
  if (!settings.solvers.empty()) {
    std::size_t start = 0;
    for (;;) {
      const auto comma = settings.solvers.find(',', start);
      std::string spec = settings.solvers.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      spec.erase(0, spec.find_first_not_of(" \t"));
      spec.erase(spec.find_last_not_of(" \t") + 1);
      if (spec.empty())
        throw InputError(fmt::format("--solvers: '{}' has an empty entry; expected e.g. ipopt,nlopt:slsqp",
                                     settings.solvers));
      specs.emplace_back(spec, "--solvers");
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else if (const YAML::Node list = root["solvers"]) {
    if (!list.IsSequence() || list.size() == 0)
      s.fail(list, "solvers", "expected a list of solvers, e.g. [ipopt, nlopt:slsqp]");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string field = fmt::format("solvers[{}]", i);
      specs.emplace_back(yaml::text(s, list[i], field), s.at(list[i], field));
    }
  } else {
    for (const auto& spec : kDefaultSolvers) specs.emplace_back(spec, "default solver list");
  }
  for (const auto& [spec, where] : specs) {
    for (const SolverSpec& earlier : plan.solvers)
      if (earlier.spec == spec) throw InputError(fmt::format("{}: solver '{}' is listed twice", where, spec));
    plan.solvers.push_back(parse_spec(registry, spec, where));
  }

  // Solver options: the file's, each case's, then --solver-opt; bare names apply to all algorithms.
  std::map<std::string, std::string> spec_where;  // every solver_options key, to check it
  const SolverSettings file_options = solver_option_map(s, root["solver_options"], "solver_options", spec_where);
  SolverSettings cli_options;
  for (const std::string& text : settings.solver_options) {
    const auto equals = text.find('=');
    const auto colon = equals == std::string::npos ? std::string::npos : text.rfind(':', equals);
    if (equals == std::string::npos || colon == std::string::npos || colon == 0 || colon + 1 == equals)
      throw OptionError(fmt::format("--solver-opt: '{}' is not of the form SOLVER:key=value (e.g. nlopt:mma:maxeval=500)",
                                    text));
    const std::string spec = text.substr(0, colon), where = fmt::format("--solver-opt {}", text);
    spec_where.emplace(spec, where);
    cli_options.push_back({spec, {{text.substr(colon + 1, equals - colon - 1), text.substr(equals + 1), where}}});
  }

  const YAML::Node cases = yaml::required(s, root, "", "cases");
  if (!cases.IsSequence() || cases.size() == 0) s.fail(cases, "cases", "expected a list of at least one case");
  std::map<std::string, Robot> robots;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const YAML::Node node = cases[i];
    const std::string field = fmt::format("cases[{}]", i);
    yaml::check_keys(s, node, field,
               {"name", "description", "robot", "trajectory", "model", "model_options", "objective",
                "objective_options", "solver_options", "evaluation", "time_limit"});
    Case c;
    c.where = s.at(node, field);
    const YAML::Node name = yaml::required(s, node, field, "name");
    c.name = yaml::text(s, name, field + ".name");
    if (!plain_name(c.name, true))
      s.fail(name, field + ".name",
             fmt::format("'{}' is not a case name: use letters, digits and _ - . + : only", c.name));
    for (const Case& earlier : plan.cases)
      if (earlier.name == c.name)
        s.fail(name, field + ".name", fmt::format("case '{}' is defined twice (also at {})", c.name, earlier.where));
    c.model = yaml::text(s, yaml::required(s, node, field, "model"), field + ".model");
    c.objective = yaml::text(s, yaml::required(s, node, field, "objective"), field + ".objective");
    c.model_options = option_map(s, node["model_options"], field + ".model_options");
    c.objective_options = option_map(s, node["objective_options"], field + ".objective_options");
    c.solver_options = solver_option_map(s, node["solver_options"], field + ".solver_options", spec_where);

    // Robot and trajectory: "default" (or absent) for the built-in ones, else files relative to this one.
    const auto file_field = [&](const char* key, std::string& path) {
      const YAML::Node value = node[key];
      if (!value) return;
      const std::string written = yaml::text(s, value, field + "." + key);
      if (written == "default") return;
      path = relative_to(plan.file, written);
      std::error_code error;
      if (!fs::exists(path, error)) s.fail(value, field + "." + key, fmt::format("no such file '{}'", path));
    };
    file_field("robot", c.robot_file);
    file_field("trajectory", c.trajectory_file);
    if (!robots.count(c.robot_file))
      robots.emplace(c.robot_file, c.robot_file.empty() ? default_robot() : load_robot(c.robot_file));
    c.request.robot = robots.at(c.robot_file);
    const Index joints = c.request.robot.joint_count();
    c.request.trajectory = c.trajectory_file.empty() ? default_trajectory(c.request.robot) : load_trajectory(c.trajectory_file, joints);
    check_finite_reactions(c.request.robot, c.request.trajectory);
    c.request.model = c.model;
    c.request.objective = c.objective;
    c.request.model_options = assignments(c.model_options);
    c.request.objective_options = assignments(c.objective_options);

    // Plugins and their options, checked now rather than when the job runs.
    const YAML::Node model_node = node["model"], objective_node = node["objective"];
    plan.keep["model " + c.model] =
        validated(c.model_options, s.at(model_node, field + ".model"), [&](const OptionAssignments& o) {
          return std::shared_ptr<void>(registry.create_model(c.model, o));
        });
    plan.keep["objective " + c.objective] =
        validated(c.objective_options, s.at(objective_node, field + ".objective"), [&](const OptionAssignments& o) {
          return std::shared_ptr<void>(registry.create_objective(c.objective, o));
        });
    // evaluation: regressor (default) or direct (docs/performance.md); direct takes rms only.
    if (const YAML::Node value = node["evaluation"]) {
      const std::string where = s.at(value, field + ".evaluation");
      c.request.evaluation = parse_evaluation(yaml::text(s, value, field + ".evaluation"), where);
      try {
        if (c.request.evaluation == Evaluation::direct) check_direct_evaluation(registry, c.request);
      } catch (const OptionError& e) {
        throw OptionError(fmt::format("{}: {}", where, e.what()));
      }
    }
    // time_limit: seconds for each solve, as cfw run --time-limit (docs/errors.md, "Misbehaving plugins").
    // Up to .inf (no limit); NaN is refused (!(seconds > 0)).
    if (const YAML::Node value = node["time_limit"]) {
      double seconds = 0;
      try {
        if (value.IsScalar()) seconds = value.as<double>();
      } catch (const YAML::Exception&) {
      }
      if (!(seconds > 0))
        s.fail(value, field + ".time_limit", fmt::format("expected a number of seconds > 0 (.inf: no limit), got '{}'",
                                                         value.IsScalar() ? value.Scalar() : std::string("(not a number)")));
      c.request.time_limit = seconds;
    }
    plan.cases.push_back(std::move(c));
  }

  // Every solver_options key must name a solver (the listed ones need not include it).
  for (const auto& [spec, where] : spec_where) {
    bool listed = false;
    for (const SolverSpec& solver : plan.solvers) listed = listed || solver.spec == spec || solver.plugin == spec;
    if (!listed) parse_spec(registry, spec, where);
  }

  for (std::size_t c = 0; c < plan.cases.size(); ++c)
    for (std::size_t v = 0; v < plan.solvers.size(); ++v) {
      const SolverSpec& solver = plan.solvers[v];
      OptionList merged;
      if (!solver.algorithm.empty()) merge(merged, {"algorithm", solver.algorithm, fmt::format("solver {}", solver.spec)});
      const SolverSettings* const layers[] = {&file_options, &plan.cases[c].solver_options, &cli_options};
      for (const SolverSettings* layer : layers) {
        for (const auto& [spec, options] : *layer)
          if (spec == solver.plugin && spec != solver.spec)
            for (const Setting& setting : options) merge(merged, setting);
        for (const auto& [spec, options] : *layer)
          if (spec == solver.spec)
            for (const Setting& setting : options) merge(merged, setting);
      }
      plan.keep["solver " + solver.plugin] =
          validated(merged, fmt::format("{}: solver {}", plan.cases[c].where, solver.spec),
                    [&](const OptionAssignments& o) {
                      return std::shared_ptr<void>(registry.create_solver(solver.plugin, o));
                    });
      plan.jobs.push_back({c, v, assignments(merged)});
    }
  return plan;
}

// --- running the jobs ------------------------------------------------------------------------

struct Timing {
  std::vector<double> all;  // one per repetition, in order
  double median = 0, min = 0, max = 0, q1 = 0, q3 = 0;
};

// Quartiles by linear interpolation between order statistics.
Timing timing(std::vector<double> all) {
  Timing t;
  t.all = all;
  std::sort(all.begin(), all.end());
  const auto quantile = [&](double p) {
    const double h = p * static_cast<double>(all.size() - 1);
    const std::size_t low = static_cast<std::size_t>(std::floor(h));
    const std::size_t high = std::min(low + 1, all.size() - 1);
    return all[low] + (h - static_cast<double>(low)) * (all[high] - all[low]);
  };
  t.min = all.front();
  t.max = all.back();
  t.median = quantile(0.5);
  t.q1 = quantile(0.25);
  t.q3 = quantile(0.75);
  return t;
}

struct JobResult {
  int error_code = 0;  // a set-up failure (exit code), with its message
  std::string error;
  std::string status, backend_status, message;
  bool converged = false, repeatable = true;
  double original_objective = 0, objective = 0, constraint_violation = 0;
  long iterations = 0;
  EvaluationCounts evaluations;
  Index variables = 0;
  std::vector<double> seconds, setup_seconds;
};

JobResult run_job(const Plan& plan, const Job& job, const PluginRegistry& registry) {
  const Case& c = plan.cases[job.case_index];
  const SolverSpec& solver = plan.solvers[job.solver_index];
  JobResult out;
  try {
    OptimizationRequest request = c.request;
    request.solver = solver.plugin;
    request.solver_options = job.solver_options;
    for (int r = 0; r < plan.repetitions; ++r) {
      const OptimizationResult result = optimize(registry, request);
      const SolverSummary& s = result.summary;
      if (r == 0) {
        out.status = to_string(s.status);
        out.backend_status = s.backend_status;
        out.message = s.message;
        out.converged = is_success(s.status);
        out.original_objective = result.original_objective;
        out.objective = result.optimized_objective;
        out.constraint_violation = s.constraint_violation;
        out.iterations = s.iterations;
        out.evaluations = s.evaluations;
        out.variables = result.variable_count;
      } else if (result.optimized_objective != out.objective || to_string(s.status) != out.status ||
                 s.evaluations.objective != out.evaluations.objective) {
        out.repeatable = false;
      }
      out.seconds.push_back(s.seconds);
      out.setup_seconds.push_back(result.setup_seconds);
    }
  } catch (...) {
    const std::exception_ptr error = std::current_exception();
    out.error_code = code_of(error);
    out.error = fmt::format("{} ({}), solver {}: {}", c.where, c.name, solver.spec, message_of(error));
  }
  return out;
}

// A job's result as it travels between ranks: doubles as their bit patterns, so that rank 0 sees
// exactly what the rank computed (NaN and infinity included).
std::uint64_t bits(double value) {
  std::uint64_t out = 0;
  std::memcpy(&out, &value, sizeof out);
  return out;
}
double from_bits(std::uint64_t value) {
  double out = 0;
  std::memcpy(&out, &value, sizeof out);
  return out;
}
json bits(const std::vector<double>& values) {
  json out = json::array();
  for (const double v : values) out.push_back(bits(v));
  return out;
}
std::vector<double> from_bits(const json& values) {
  std::vector<double> out;
  for (const auto& v : values) out.push_back(from_bits(v.get<std::uint64_t>()));
  return out;
}

json to_json(const JobResult& r) {
  return {{"error_code", r.error_code},
          {"error", r.error},
          {"status", r.status},
          {"backend_status", r.backend_status},
          {"message", r.message},
          {"converged", r.converged},
          {"repeatable", r.repeatable},
          {"original_objective", bits(r.original_objective)},
          {"objective", bits(r.objective)},
          {"constraint_violation", bits(r.constraint_violation)},
          {"iterations", r.iterations},
          {"evaluations",
           {r.evaluations.objective, r.evaluations.gradient, r.evaluations.hessian, r.evaluations.constraints,
            r.evaluations.jacobian}},
          {"variables", r.variables},
          {"seconds", bits(r.seconds)},
          {"setup_seconds", bits(r.setup_seconds)}};
}

JobResult from_json(const json& j) {
  JobResult r;
  r.error_code = j.at("error_code").get<int>();
  r.error = j.at("error").get<std::string>();
  r.status = j.at("status").get<std::string>();
  r.backend_status = j.at("backend_status").get<std::string>();
  r.message = j.at("message").get<std::string>();
  r.converged = j.at("converged").get<bool>();
  r.repeatable = j.at("repeatable").get<bool>();
  r.original_objective = from_bits(j.at("original_objective").get<std::uint64_t>());
  r.objective = from_bits(j.at("objective").get<std::uint64_t>());
  r.constraint_violation = from_bits(j.at("constraint_violation").get<std::uint64_t>());
  r.iterations = j.at("iterations").get<long>();
  const auto& e = j.at("evaluations");
  r.evaluations = {e[0].get<long>(), e[1].get<long>(), e[2].get<long>(), e[3].get<long>(), e[4].get<long>()};
  r.variables = j.at("variables").get<Index>();
  r.seconds = from_bits(j.at("seconds"));
  r.setup_seconds = from_bits(j.at("setup_seconds"));
  return r;
}

// "cfw bench: 3/40 done, last case solver" on the progress line, redrawn as jobs finish.
class Progress {
 public:
  Progress(bool wanted, std::size_t total) : line_(wanted), total_(total) {
    line_.draw(fmt::format("cfw bench: 0/{} done", total_));
  }
  void done(const std::string& what) {
    if (!line_.shown()) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    line_.draw(fmt::format("cfw bench: {}/{} done, last {}", done_, total_, what));
  }

 private:
  ProgressLine line_;
  std::size_t total_, done_ = 0;
  std::mutex mutex_;
};

// What a job's solve must not overlap with, from its solver's capabilities (reentrant,
// shared_state): "" for nothing, else a tag that no two running jobs share. Two plugins on one
// back-end library (e.g. MUMPS) share its tag. Asked of a solver made with the job's options, as
// the back-end can depend on them (Ipopt's linear_solver).
std::string exclusive_tag(const Plan& plan, const Job& job, const PluginRegistry& registry) {
  const std::string& plugin = plan.solvers[job.solver_index].plugin;
  SolverCapabilities can;
  try {
    const auto solver = registry.create_solver(plugin, job.solver_options);
    can = call_plugin(plugin_label(PluginKind::solver, plugin), "capabilities", [&] { return solver->capabilities(); });
  } catch (...) {
    return "solver " + plugin;  // run_job meets the same fault and reports it
  }
  if (!can.shared_state.empty()) return "state " + can.shared_state;
  return can.reentrant ? "" : "solver " + plugin;
}

// Runs `indices` of plan.jobs on `threads` threads, each taking the first job not yet started
// whose exclusive tag is free. After a job fails to set up, only jobs before it are started, so
// the first failure in job order is always found, whatever the threads' timing.
std::map<std::size_t, JobResult> run_jobs(const Plan& plan, const std::vector<std::size_t>& indices, int threads,
                                          const PluginRegistry& registry, Progress& progress) {
  const std::size_t n = indices.size();
  std::vector<JobResult> results(n);
  std::vector<char> taken(n, 0), finished(n, 0);
  std::size_t first_failure = n;
  std::vector<std::string> tags(n);
  for (std::size_t k = 0; k < n; ++k) tags[k] = exclusive_tag(plan, plan.jobs[indices[k]], registry);
  std::set<std::string> busy;  // tags with a solve running
  std::mutex mutex;
  std::condition_variable changed;
  const auto worker = [&] {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      std::optional<std::size_t> pick;
      bool pending = false;
      for (std::size_t k = 0; k < first_failure && !pick; ++k) {
        if (taken[k]) continue;
        pending = true;
        if (tags[k].empty() || !busy.count(tags[k])) pick = k;
      }
      if (!pending) return;
      if (!pick) {
        changed.wait(lock);
        continue;
      }
      const std::size_t k = *pick;
      const Job& job = plan.jobs[indices[k]];
      taken[k] = 1;
      if (!tags[k].empty()) busy.insert(tags[k]);
      lock.unlock();
      JobResult result = run_job(plan, job, registry);
      progress.done(fmt::format("{} {}", plan.cases[job.case_index].name, plan.solvers[job.solver_index].spec));
      lock.lock();
      if (result.error_code != 0) first_failure = std::min(first_failure, k);
      results[k] = std::move(result);
      finished[k] = 1;
      busy.erase(tags[k]);
      changed.notify_all();
    }
  };
  const int count = std::max(1, std::min<int>(threads, static_cast<int>(n)));
  if (count == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < count; ++t) pool.emplace_back(worker);
    for (auto& thread : pool) thread.join();
  }
  std::map<std::size_t, JobResult> out;
  for (std::size_t k = 0; k < n; ++k)
    if (finished[k]) out.emplace(indices[k], std::move(results[k]));
  return out;
}

// --- MPI ---------------------------------------------------------------------------------------

// Started by mpirun (Open MPI, MPICH/Hydra, PMIx launchers)?
bool launched_by_mpi() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(variable) != nullptr) return true;
  return false;
}
int launcher_size() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* value = std::getenv(variable)) return std::max(1, std::atoi(value));
  return 1;
}

// The ranks of an MPI run, or a single process. MPI is initialised only under mpirun, so a plain
// `cfw bench` never touches it.
class Cluster {
 public:
  Cluster() {
#ifdef CFW_WITH_MPI
    if (!launched_by_mpi()) return;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // MPI calls from the main thread only
    active_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &node_size_);
    MPI_Comm_free(&node);
#else
    if (launcher_size() > 1)
      throw InputError(fmt::format(
          "started by mpirun with {} processes, but this cfw was built without MPI (CFW_WITH_MPI=OFF): every process "
          "would run the whole bench; rebuild with libopenmpi-dev installed, or run cfw bench without mpirun",
          launcher_size()));
#endif
  }
  ~Cluster() {
#ifdef CFW_WITH_MPI
    if (active_) MPI_Finalize();
#endif
  }
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  int node_size() const { return node_size_; }

  std::vector<int> all_gather(int value) const {
    std::vector<int> values(static_cast<std::size_t>(size_), value);
#ifdef CFW_WITH_MPI
    if (active_) MPI_Allgather(&value, 1, MPI_INT, values.data(), 1, MPI_INT, MPI_COMM_WORLD);
#endif
    return values;
  }
  int broadcast(int value) const {
#ifdef CFW_WITH_MPI
    if (active_) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
    return value;
  }
  std::uint64_t broadcast(std::uint64_t value) const {
#ifdef CFW_WITH_MPI
    if (active_) MPI_Bcast(&value, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
#endif
    return value;
  }
  // Every rank's string, on rank 0 (empty elsewhere).
  std::vector<std::string> gather(const std::string& mine) const {
#ifdef CFW_WITH_MPI
    if (active_) {
      int length = static_cast<int>(mine.size());
      std::vector<int> lengths(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
      MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
      long total = 0;
      for (int r = 0; r < size_; ++r) {
        offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
        total += lengths[static_cast<std::size_t>(r)];
      }
      if (total > std::numeric_limits<int>::max()) throw Error("cfw bench: results too large to gather over MPI");
      std::string all(rank_ == 0 ? static_cast<std::size_t>(total) : 0, '\0');
      MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0,
                  MPI_COMM_WORLD);
      std::vector<std::string> parts;
      if (rank_ == 0)
        for (int r = 0; r < size_; ++r)
          parts.push_back(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                                     static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)])));
      return parts;
    }
#endif
    return {mine};
  }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1, node_size_ = 1;
};

// Every rank reports its outcome of a phase; all continue only if all succeeded. Otherwise the
// lowest failing rank's error is the run's: rank 0 throws it (main prints it), another rank prints
// it itself; every rank returns its exit code.
int agree(const Cluster& cluster, const std::exception_ptr& failure) {
  const int code = failure ? code_of(failure) : code_ok;
  const std::vector<int> codes = cluster.all_gather(code);
  const auto first = std::find_if(codes.begin(), codes.end(), [](int c) { return c != code_ok; });
  if (first == codes.end()) return code_ok;
  const int failing = static_cast<int>(first - codes.begin());
  if (failing == cluster.rank()) {
    if (cluster.rank() == 0) std::rethrow_exception(failure);
    std::fprintf(stderr, "%s%s\n", code == code_internal ? "internal error: " : "error: ", message_of(failure).c_str());
  }
  return *first;
}

// FNV-1a over what a rank read, to tell whether two ranks read the same (a consistency check
// between ranks of one run, not a defence against anyone).
class Fingerprint {
 public:
  void add(const std::string& bytes) {
    for (const unsigned char c : std::to_string(bytes.size()) + ":" + bytes) value_ = (value_ ^ c) * 1099511628211ull;
  }
  void add_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream contents;
    contents << in.rdbuf();
    add(in ? contents.str() : "(unreadable)");
  }
  void add_matrix(const Matrix& m) {
    add(std::string(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double)));
  }
  std::uint64_t value() const { return value_; }

 private:
  std::uint64_t value_ = 14695981039346656037ull;
};

// The case file, the robot and trajectory files it names, the samples loaded (which include what
// task sets and CSV files hold) and every file an option names (points=FILE, mounts=FILE).
std::uint64_t case_set_fingerprint(const Plan& plan) {
  Fingerprint f;
  f.add_file(plan.file);
  for (const Case& c : plan.cases) {
    for (const std::string& file : {c.robot_file, c.trajectory_file})
      if (!file.empty()) f.add_file(file);
    const Trajectory& t = c.request.trajectory;
    f.add_matrix(t.time);
    for (const Matrix* m : {&t.q, &t.qd, &t.qdd}) f.add_matrix(*m);
    for (const OptionAssignments* options : {&c.request.model_options, &c.request.objective_options})
      for (const auto& [key, value] : *options) {
        std::error_code error;
        f.add(key + "=" + value);
        if (fs::is_regular_file(value, error)) f.add_file(value);
      }
  }
  return f.value();
}

// Each plugin the plan uses: its name, version and file contents.
std::uint64_t plugin_set_fingerprint(const Plan& plan, const PluginRegistry& registry) {
  std::set<std::pair<PluginKind, std::string>> used;
  for (const Case& c : plan.cases) {
    used.emplace(PluginKind::model, c.model);
    used.emplace(PluginKind::objective, c.objective);
  }
  for (const SolverSpec& s : plan.solvers) used.emplace(PluginKind::solver, s.plugin);
  Fingerprint f;
  for (const auto& [kind, name] : used) {
    const PluginEntry entry = registry.find(kind, name);
    f.add(to_string(kind) + " " + name + " " + entry.info.version);
    f.add_file(entry.file);
  }
  return f.value();
}

// Under MPI every rank must have read the same case set and loaded the same plugins, or the
// gathered results would mix problems: each rank compares its fingerprints with rank 0's.
std::exception_ptr same_inputs_as_root(const Cluster& cluster, const Plan& plan, const PluginRegistry& registry) {
  if (cluster.size() == 1) return nullptr;
  const char* const what[] = {"case set (the case file, and the robot, trajectory and option files it names)",
                              "plugin set (the plugin files the cases use)"};
  std::uint64_t mine[] = {0, 0};
  std::exception_ptr failure;
  try {
    mine[0] = case_set_fingerprint(plan);
    mine[1] = plugin_set_fingerprint(plan, registry);
  } catch (...) {
    failure = std::current_exception();
  }
  for (int k = 0; k < 2; ++k)  // every rank takes part in both broadcasts, failed or not
    if (cluster.broadcast(mine[k]) != mine[k] && !failure)
      failure = std::make_exception_ptr(InputError(fmt::format(
          "cfw bench under MPI: rank {} of {} read another {} than rank 0: every rank must read the same files",
          cluster.rank(), cluster.size(), what[k])));
  return failure;
}

// --- analysis --------------------------------------------------------------------------------

struct Outcome {
  double gap = 0;
  bool solved = false;
  double ratio_time = std::numeric_limits<double>::infinity();
  double ratio_evaluations = std::numeric_limits<double>::infinity();
  Timing seconds, setup_seconds;
};

struct CaseSummary {
  double best = 0;
  std::string best_solver;
  bool any_feasible = false;
};

struct Analysis {
  std::vector<Outcome> outcomes;  // per job
  std::vector<CaseSummary> cases;
};

double relative_gap(double value, double best) { return best != 0 ? (value - best) / std::abs(best) : value - best; }

Analysis analyse(const Plan& plan, const std::vector<JobResult>& results) {
  Analysis a;
  a.outcomes.resize(results.size());
  const std::size_t S = plan.solvers.size();
  for (std::size_t c = 0; c < plan.cases.size(); ++c) {
    CaseSummary summary;
    // The best objective over feasible results (over all when none is feasible).
    for (const bool feasible_only : {true, false}) {
      bool found = false;
      for (std::size_t v = 0; v < S; ++v) {
        const JobResult& r = results[c * S + v];
        if (!std::isfinite(r.objective) || (feasible_only && !(r.constraint_violation <= kFeasibility))) continue;
        if (!found || r.objective < summary.best) {
          summary.best = r.objective;
          summary.best_solver = plan.solvers[v].spec;
        }
        found = true;
      }
      summary.any_feasible = feasible_only && found;
      if (found) break;
    }
    double fastest = std::numeric_limits<double>::infinity(), fewest = fastest;
    for (std::size_t v = 0; v < S; ++v) {
      const JobResult& r = results[c * S + v];
      Outcome& o = a.outcomes[c * S + v];
      o.seconds = timing(r.seconds);
      o.setup_seconds = timing(r.setup_seconds);
      o.gap = relative_gap(r.objective, summary.best);
      o.solved = r.converged && std::isfinite(r.objective) && r.constraint_violation <= kFeasibility &&
                 o.gap <= plan.tolerance;
      if (o.solved) {
        fastest = std::min(fastest, std::max(o.seconds.median, 1e-9));
        fewest = std::min(fewest, std::max<double>(static_cast<double>(r.evaluations.objective), 1));
      }
    }
    for (std::size_t v = 0; v < S; ++v) {
      Outcome& o = a.outcomes[c * S + v];
      if (!o.solved) continue;
      o.ratio_time = std::max(o.seconds.median, 1e-9) / fastest;
      o.ratio_evaluations =
          std::max<double>(static_cast<double>(results[c * S + v].evaluations.objective), 1) / fewest;
    }
    a.cases.push_back(summary);
  }
  return a;
}

// rho_s(tau) as its breakpoints: (1, rho(1)), then (r, rho(r)) at each larger ratio r reached.
std::vector<std::pair<double, double>> profile(const Plan& plan, const Analysis& a, std::size_t solver, bool time) {
  std::vector<double> ratios;
  const std::size_t S = plan.solvers.size(), P = plan.cases.size();
  for (std::size_t c = 0; c < P; ++c) {
    const Outcome& o = a.outcomes[c * S + solver];
    const double r = time ? o.ratio_time : o.ratio_evaluations;
    if (std::isfinite(r)) ratios.push_back(r);
  }
  std::sort(ratios.begin(), ratios.end());
  std::vector<std::pair<double, double>> points;
  const auto rho = [&](double tau) {
    return static_cast<double>(std::upper_bound(ratios.begin(), ratios.end(), tau) - ratios.begin()) /
           static_cast<double>(P);
  };
  points.emplace_back(1.0, rho(1.0));
  for (const double r : ratios)
    if (r > points.back().first) points.emplace_back(r, rho(r));
  return points;
}

double rho_at(const std::vector<std::pair<double, double>>& points, double tau) {
  double value = 0;
  for (const auto& [x, y] : points)
    if (x <= tau) value = y;
  return value;
}

// --- outputs ---------------------------------------------------------------------------------

std::string format_gap(double gap) { return gap == 0 ? "0" : fmt::format("{:.2e}", gap); }
std::string milliseconds(double seconds) { return fmt::format("{:.3f}", 1e3 * seconds); }

json options_json(const OptionAssignments& options) {
  json object = json::object();
  for (const auto& [key, value] : options) object[key] = value;
  return object;
}

json ratio_json(double ratio) { return std::isfinite(ratio) ? json(ratio) : json(nullptr); }

json timing_json(const Timing& t) {
  return {{"median", t.median}, {"min", t.min}, {"max", t.max}, {"q1", t.q1}, {"q3", t.q3}, {"all", t.all}};
}

struct RunInfo {
  int ranks = 1, threads = 1;
  double wall_seconds = 0;
};

std::string bench_json(const Plan& plan, const std::vector<JobResult>& results, const Analysis& a,
                       const RunInfo& info) {
  const std::size_t S = plan.solvers.size();
  json cases = json::array();
  for (std::size_t c = 0; c < plan.cases.size(); ++c) {
    const Case& k = plan.cases[c];
    cases.push_back({{"name", k.name},
                     {"robot", {{"name", k.request.robot.name}, {"source", k.request.robot.source},
                                {"joints", k.request.robot.joint_count()}}},
                     {"trajectory", {{"source", k.request.trajectory.source},
                                     {"samples", k.request.trajectory.sample_count()}}},
                     {"model", {{"name", k.model}, {"options", options_json(k.request.model_options)}}},
                     {"objective", {{"name", k.objective}, {"options", options_json(k.request.objective_options)}}},
                     {"evaluation", to_string(k.request.evaluation)},
                     {"variables", results[c * S].variables},
                     {"original_objective", results[c * S].original_objective},
                     {"best_objective", a.cases[c].best},
                     {"best_solver", a.cases[c].best_solver},
                     {"best_feasible", a.cases[c].any_feasible}});
  }
  json rows = json::array();
  for (std::size_t j = 0; j < plan.jobs.size(); ++j) {
    const Job& job = plan.jobs[j];
    const JobResult& r = results[j];
    const Outcome& o = a.outcomes[j];
    rows.push_back({{"case", plan.cases[job.case_index].name},
                    {"solver", plan.solvers[job.solver_index].spec},
                    {"plugin", plan.solvers[job.solver_index].plugin},
                    {"options", options_json(job.solver_options)},
                    {"status", r.status},
                    {"backend_status", r.backend_status},
                    {"message", r.message},
                    {"converged", r.converged},
                    {"solved", o.solved},
                    {"objective", r.objective},
                    {"gap", o.gap},
                    {"constraint_violation", r.constraint_violation},
                    {"iterations", r.iterations},
                    {"evaluations", r.evaluations.objective},
                    {"gradient_evaluations", r.evaluations.gradient},
                    {"hessian_evaluations", r.evaluations.hessian},
                    {"constraint_evaluations", r.evaluations.constraints},
                    {"jacobian_evaluations", r.evaluations.jacobian},
                    {"repeatable", r.repeatable},
                    {"seconds", timing_json(o.seconds)},
                    {"setup_seconds", timing_json(o.setup_seconds)},
                    {"ratio", {{"time", ratio_json(o.ratio_time)}, {"evaluations", ratio_json(o.ratio_evaluations)}}}});
  }
  json solvers = json::array();
  for (std::size_t v = 0; v < S; ++v) {
    long solved = 0;
    for (std::size_t c = 0; c < plan.cases.size(); ++c) solved += a.outcomes[c * S + v].solved;
    json time = json::array(), evaluations = json::array();
    for (const auto& [tau, rho] : profile(plan, a, v, true)) time.push_back({tau, rho});
    for (const auto& [tau, rho] : profile(plan, a, v, false)) evaluations.push_back({tau, rho});
    solvers.push_back({{"solver", plan.solvers[v].spec}, {"solved", solved}, {"time", time}, {"evaluations", evaluations}});
  }
  json document = {{"schema", "cfw-bench/1"},
                   {"case_file", plan.file},
                   {"repetitions", plan.repetitions},
                   {"tolerance", plan.tolerance},
                   {"feasibility", kFeasibility},
                   {"solvers", [&] {
                      json list = json::array();
                      for (const auto& s : plan.solvers) list.push_back(s.spec);
                      return list;
                    }()},
                   {"cases", cases},
                   {"results", rows},
                   {"profile", {{"cases", plan.cases.size()}, {"solvers", solvers}}},
                   {"run", {{"ranks", info.ranks}, {"threads_per_rank", info.threads}, {"wall_seconds", info.wall_seconds}}}};
  return outputs::json_text(document);
}

std::string number(double value) { return fmt::format("{:.17g}", value); }

std::string bench_csv(const Plan& plan, const std::vector<JobResult>& results, const Analysis& a) {
  std::string out =
      "case,solver,status,converged,solved,objective,gap,original_objective,constraint_violation,iterations,"
      "evaluations,gradient_evaluations,hessian_evaluations,seconds_median,seconds_min,seconds_max,seconds_q1,"
      "seconds_q3,setup_seconds_median,ratio_time,ratio_evaluations\n";
  const auto ratio = [](double r) { return std::isfinite(r) ? number(r) : std::string(); };
  for (std::size_t j = 0; j < plan.jobs.size(); ++j) {
    const Job& job = plan.jobs[j];
    const JobResult& r = results[j];
    const Outcome& o = a.outcomes[j];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", plan.cases[job.case_index].name,
                       plan.solvers[job.solver_index].spec, r.status, r.converged, o.solved, number(r.objective),
                       number(o.gap), number(r.original_objective), number(r.constraint_violation), r.iterations,
                       r.evaluations.objective, r.evaluations.gradient, r.evaluations.hessian, number(o.seconds.median),
                       number(o.seconds.min), number(o.seconds.max), number(o.seconds.q1), number(o.seconds.q3),
                       number(o.setup_seconds.median), ratio(o.ratio_time), ratio(o.ratio_evaluations));
  }
  return out;
}

std::string bench_text(const Plan& plan, const std::vector<JobResult>& results, const Analysis& a) {
  const std::size_t S = plan.solvers.size();
  std::size_t case_width = 4, solver_width = 6;
  for (const Case& c : plan.cases) case_width = std::max(case_width, c.name.size());
  for (const SolverSpec& s : plan.solvers) solver_width = std::max(solver_width, s.spec.size());
  const auto count = [](std::size_t n, const char* what) { return fmt::format("{} {}{}", n, what, n == 1 ? "" : "s"); };
  std::string out = fmt::format("cfw bench: {} x {}, {} each; {}\n", count(plan.cases.size(), "case"),
                                count(S, "solver"), count(static_cast<std::size_t>(plan.repetitions), "repetition"),
                                plan.file);
  out += fmt::format("{:<{}}  {:<{}}  {:<17} {:>16} {:>9} {:>3} {:>7} {:>8}  {:>12}  {}\n", "case", case_width, "solver",
                     solver_width, "status", "objective", "gap", "ok", "iter", "evals", "time (ms)", "[min, max]");
  for (std::size_t j = 0; j < plan.jobs.size(); ++j) {
    const Job& job = plan.jobs[j];
    const JobResult& r = results[j];
    const Outcome& o = a.outcomes[j];
    out += fmt::format("{:<{}}  {:<{}}  {:<17} {:>16.10g} {:>9} {:>3} {:>7} {:>8}  {:>12}  [{}, {}]{}\n",
                       plan.cases[job.case_index].name, case_width, plan.solvers[job.solver_index].spec, solver_width,
                       r.status, r.objective, format_gap(o.gap), o.solved ? "yes" : "no", r.iterations,
                       r.evaluations.objective, milliseconds(o.seconds.median), milliseconds(o.seconds.min),
                       milliseconds(o.seconds.max), r.repeatable ? "" : "  (repetitions differ)");
  }
  out += fmt::format(
      "\nPerformance profile over {} cases: rho(tau) = share of cases solved within tau x the best solver's median\n"
      "solve time / objective evaluations; a result counts when converged, feasible and within a relative gap of "
      "{:g}\n",
      plan.cases.size(), plan.tolerance);
  out += fmt::format("{:<{}}  {:>7}   {:>7} {:>7} {:>7}   {:>7} {:>7} {:>7}\n", "", solver_width, "", "time", "",
                     "", "evals", "", "");
  out += fmt::format("{:<{}}  {:>7}   {:>7} {:>7} {:>7}   {:>7} {:>7} {:>7}\n", "solver", solver_width, "solved",
                     "rho(1)", "rho(2)", "rho(10)", "rho(1)", "rho(2)", "rho(10)");
  for (std::size_t v = 0; v < S; ++v) {
    long solved = 0;
    for (std::size_t c = 0; c < plan.cases.size(); ++c) solved += a.outcomes[c * S + v].solved;
    const auto time = profile(plan, a, v, true), evaluations = profile(plan, a, v, false);
    out += fmt::format("{:<{}}  {:>7}   {:>7.3f} {:>7.3f} {:>7.3f}   {:>7.3f} {:>7.3f} {:>7.3f}\n", plan.solvers[v].spec,
                       solver_width, fmt::format("{}/{}", solved, plan.cases.size()), rho_at(time, 1), rho_at(time, 2),
                       rho_at(time, 10), rho_at(evaluations, 1), rho_at(evaluations, 2), rho_at(evaluations, 10));
  }
  return out;
}

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// The two performance-profile figures: step functions rho_s(tau) on a log2 tau axis.
plot::Drawing profile_drawing(const Plan& plan, const Analysis& a) {
  static const char* const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                        "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  const std::size_t S = plan.solvers.size();
  plot::Drawing drawing;
  for (const bool time : {true, false}) {
    std::vector<std::vector<std::pair<double, double>>> curves;
    double largest = 2;
    for (std::size_t v = 0; v < S; ++v) {
      curves.push_back(profile(plan, a, v, time));
      largest = std::max(largest, curves.back().back().first);
    }
    const double right = std::pow(2.0, std::ceil(std::log2(largest * 1.25)));
    std::string data;
    for (std::size_t v = 0; v < S; ++v) {
      data += fmt::format("# {}\n", plan.solvers[v].spec);
      for (const auto& [tau, rho] : curves[v]) data += fmt::format("{:.17g} {:.17g}\n", tau, rho);
      data += fmt::format("{:.17g} {:.17g}\n\n\n", right, curves[v].back().second);
    }
    const std::string name = kProfileFigures[time ? 0 : 1];
    drawing.files.emplace_back(name + ".dat", data);
    std::string commands = fmt::format(
        "set title {}\nset xlabel {}\nset ylabel {}\nset logscale x 2\nset xrange [1:{:.17g}]\nset yrange "
        "[0:1.05]\nset grid\nset key outside right top vertical\nplot ",
        gnuplot_quote(fmt::format("Performance profile over {} ({} cases; failed: not converged, infeasible or "
                                  "gap > {:g})",
                                  time ? "median solve time" : "objective evaluations", plan.cases.size(),
                                  plan.tolerance)),
        gnuplot_quote(time ? "tau (solve time / best solve time on the case)"
                           : "tau (evaluations / fewest evaluations on the case)"),
        gnuplot_quote("rho(tau): share of cases within tau of the best"), right);
    for (std::size_t v = 0; v < S; ++v)
      commands += fmt::format("{}'{}.dat' index {} using 1:2 with steps lw 2 dt {} lc rgb '{}' title {}",
                              v ? ", " : "", name, v, v / std::size(colours) + 1, colours[v % std::size(colours)],
                              gnuplot_quote(plan.solvers[v].spec));
    drawing.figures.emplace_back(name, commands + "\n");
  }
  return drawing;
}

// Every output of the bench, and the files that the cases' plugin options name (Ipopt's output_file
// among the solver options), declared and prepared before any job runs.
void prepare_outputs(OutputTransaction& outputs, const Settings& settings, const Plan& plan,
                     const std::optional<plot::Options>& figures, const PluginRegistry& registry) {
  for (const Case& c : plan.cases) {
    outputs.add_plugin_files(registry.find(PluginKind::model, c.model).info, c.request.model_options,
                             fmt::format("{}: model {}", c.where, c.model));
    outputs.add_plugin_files(registry.find(PluginKind::objective, c.objective).info, c.request.objective_options,
                             fmt::format("{}: objective {}", c.where, c.objective));
  }
  for (const Job& job : plan.jobs) {
    const SolverSpec& solver = plan.solvers[job.solver_index];
    outputs.add_plugin_files(registry.find(PluginKind::solver, solver.plugin).info, job.solver_options,
                             fmt::format("{}: solver {}", plan.cases[job.case_index].where, solver.spec));
  }
  if (!settings.output.empty()) outputs.add_output(settings.output, "--output");
  if (!settings.csv.empty()) outputs.add_output(settings.csv, "--csv");
  if (figures) plot::declare_figures(outputs, *figures, kProfileFigures, "--plot");
  outputs.prepare();
}

}  // namespace

void add_options(CLI::App& command, Settings& settings) {
  command.add_option("case_file", settings.case_file,
                     "case file (bench/cases/*.yaml; format in docs/bench.md); default: the default case set");
  command.add_option("--solvers", settings.solvers,
                     "solvers, comma-separated: NAME or NAME:ALGORITHM (e.g. ipopt,nlopt:slsqp,nlopt:mma); default: "
                     "the case file's list");
  command.add_option("--solver-opt", settings.solver_options,
                     "solver option SOLVER:key=value, SOLVER a name (all its algorithms) or NAME:ALGORITHM, e.g. "
                     "nlopt:mma:maxeval=500 (repeatable; overrides the case file)");
  command.add_option("--repetitions", settings.repetitions, "solves per case and solver, for the timings (default 3)")
      ->check(CLI::Range(1, 1000000));
  command.add_option("--tolerance", settings.tolerance,
                     "relative objective gap to the best above which a result counts as failed (default 1e-6)")
      ->check(cli::non_negative_number);
  command.add_option("--jobs", settings.jobs, "worker threads (per MPI rank); default: the cores available")
      ->check(CLI::Range(1, 4096));
  command.add_flag("--quiet", settings.quiet, "no progress display");
  command.add_option("--output", settings.output, "write the results as JSON to this file")
      ->check(outputs::non_empty_path());
  command.add_option("--csv", settings.csv, "write the results as CSV to this file")->check(outputs::non_empty_path());
  CLI::Option* plot = command.add_option(
      "--plot", settings.plot_directory, "draw the performance profiles (time, evaluations) with gnuplot into this directory")
      ->check(outputs::non_empty_path());
  command.add_option("--plot-format", settings.plot_format, "figure format: png, svg or both (default both)")->needs(plot);
  command.add_option("--plot-size", settings.plot_size, "figure size WIDTHxHEIGHT in pixels (default 1200x800)")
      ->needs(plot);
  cli::add_plugin_options(command, settings.plugin_path, settings.allow_untrusted_plugins);
}

void check_case_file(const Settings& settings, const PluginRegistry& registry) { read_plan(settings, registry); }

int mpi_processes() { return launcher_size(); }

int run(const Settings& settings) {
  const auto start = std::chrono::steady_clock::now();
  Cluster cluster;
  const bool root = cluster.rank() == 0;
  const PluginRegistry registry(settings.plugin_path, {settings.allow_untrusted_plugins});

  // Phase 1, on every rank: read and check everything (and, on rank 0, the outputs' places).
  Plan plan;
  std::optional<plot::Options> figure_options;
  OutputTransaction outputs;  // rank 0's
  std::exception_ptr failure;
  try {
    if (root) {
      if (!settings.plot_directory.empty()) {
        plot::Options options;
        options.directory = settings.plot_directory;
        plot::set_format(options, settings.plot_format, "--plot-format");
        plot::set_size(options, settings.plot_size, "--plot-size");
        figure_options = options;
      }
    }
    plan = read_plan(settings, registry);
    if (figure_options) plot::find_gnuplot();  // before any computation, as run --plot
    if (root) prepare_outputs(outputs, settings, plan, figure_options, registry);
  } catch (...) {
    failure = std::current_exception();
  }
  if (const int code = agree(cluster, failure)) return code;
  if (const int code = agree(cluster, same_inputs_as_root(cluster, plan, registry))) return code;

  // Phase 2: this rank's jobs (round-robin over the ranks) on its threads.
  std::vector<std::size_t> mine;
  for (std::size_t j = static_cast<std::size_t>(cluster.rank()); j < plan.jobs.size();
       j += static_cast<std::size_t>(cluster.size()))
    mine.push_back(j);
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = settings.jobs > 0 ? settings.jobs : std::max(1, hardware / std::max(1, cluster.node_size()));
  std::string serialized;
  {
    Progress progress(root && !settings.quiet, mine.size());
    json local = json::array();
    for (auto& [index, result] : run_jobs(plan, mine, threads, registry, progress))
      local.push_back({{"job", index}, {"result", to_json(result)}});
    serialized = local.dump();
  }
  const std::vector<std::string> gathered = cluster.gather(serialized);

  // Phase 3, on rank 0: the first failed job in job order is the run's error; else the outputs.
  std::exception_ptr outcome;
  std::string report;
  if (root) {
    try {
      std::vector<std::optional<JobResult>> collected(plan.jobs.size());
      for (const std::string& part : gathered)
        for (const json& entry : json::parse(part))
          collected.at(entry.at("job").get<std::size_t>()) = from_json(entry.at("result"));
      for (const auto& result : collected)
        if (result && result->error_code != 0) throw_as(result->error_code, result->error);
      std::vector<JobResult> results;
      for (auto& result : collected) {
        if (!result) throw Error("cfw bench: a job's result is missing");
        results.push_back(std::move(*result));
      }
      const Analysis analysis = analyse(plan, results);
      RunInfo info{cluster.size(), threads,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
      std::optional<plot::Figures> figures;  // rendered before any output is written
      if (figure_options) figures.emplace(profile_drawing(plan, analysis), *figure_options);
      report = bench_text(plan, results, analysis);
      if (figures) report += "\n" + figures->summary();
      for (const std::string* path : {&settings.output, &settings.csv})
        if (!path->empty()) report += fmt::format("wrote       {}\n", *path);
      report += fmt::format("ran {} jobs on {} rank{} x {} thread{} in {:.2f} s\n", plan.jobs.size(), cluster.size(),
                            cluster.size() == 1 ? "" : "s", threads, threads == 1 ? "" : "s",
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      try {  // as run: when an output cannot be written at the end, the report is printed anyway
        if (!settings.output.empty()) outputs.write(settings.output, bench_json(plan, results, analysis, info));
        if (!settings.csv.empty()) outputs.write(settings.csv, bench_csv(plan, results, analysis));
        if (figures) figures->write_to(outputs);
        outputs.commit();
      } catch (const InputError&) {
        std::fputs(report.c_str(), stdout);
        report.clear();
        throw;
      }
    } catch (...) {
      outcome = std::current_exception();
    }
  }
  const int code = cluster.broadcast(outcome ? code_of(outcome) : code_ok);
  if (outcome) std::rethrow_exception(outcome);
  if (root) std::fputs(report.c_str(), stdout);
  return code;
}

}  // namespace cfw::bench
