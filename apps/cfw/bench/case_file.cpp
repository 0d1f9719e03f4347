// Reading a case file (docs/bench.md) into a plan: its top-level settings, its solver list and
// options, and each case with its robot, trajectory and plugins.
#include "bench/plan.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/yaml.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

namespace cfw::bench {

namespace fs = std::filesystem;

namespace {

// A path written in the case file: relative to the case file's directory.
std::string relative_to(const std::string& case_file, const std::string& path) {
  const fs::path p(path);
  return (p.is_absolute() ? p : (fs::path(case_file).parent_path() / p)).lexically_normal().string();
}

// "(not a number)" for a node that is no scalar, for the messages.
std::string written(const YAML::Node& node) { return node.IsScalar() ? node.Scalar() : std::string("(not a number)"); }

// The node's value as T, or nothing when it is no scalar or does not convert.
template <class T>
std::optional<T> scalar_as(const YAML::Node& node) {
  if (!node.IsScalar()) return std::nullopt;
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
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
  if (!node || node.IsNull()) return out;
  if (!node.IsMap()) s.fail(node, field, "expected a mapping of option names to values");
  for (const auto& entry : node) {
    const std::string key = yaml::key_text(s, entry.first, field, "option names");
    merge(out, {key, option_value(s, entry.second, field + "." + key), s.at(entry.first, field + "." + key)});
  }
  return out;
}

// solver_options: {SOLVER or SOLVER:ALGORITHM: {key: value}}.
SolverSettings solver_option_map(const yaml::Context& s, const YAML::Node& node, const std::string& field,
                                 SpecPlaces& places) {
  SolverSettings out;
  if (!node || node.IsNull()) return out;
  if (!node.IsMap()) s.fail(node, field, "expected a mapping of solvers (name or name:algorithm) to their options");
  for (const auto& entry : node) {
    const std::string spec = yaml::key_text(s, entry.first, field, "solver names");
    places.emplace(spec, s.at(entry.first, field + "." + spec));
    out.emplace_back(spec, option_map(s, entry.second, field + "." + spec));
  }
  return out;
}

// repetitions and tolerance: the file's, then the command line's.
void read_run_settings(const yaml::Context& s, const YAML::Node& root, const Settings& settings, Plan& plan) {
  if (const YAML::Node node = root["repetitions"]) {
    const std::optional<long> value = scalar_as<long>(node);
    if (!value || *value < 1 || *value > 1000000)
      s.fail(node, "repetitions", fmt::format("expected a whole number of at least 1, got '{}'", written(node)));
    plan.repetitions = static_cast<int>(*value);
  }
  if (const YAML::Node node = root["tolerance"]) {
    const std::optional<double> value = scalar_as<double>(node);
    if (!value || !std::isfinite(*value) || *value < 0)
      s.fail(node, "tolerance", fmt::format("expected a finite number >= 0, got '{}'", written(node)));
    plan.tolerance = *value;
  }
  if (settings.repetitions > 0) plan.repetitions = settings.repetitions;
  if (settings.tolerance >= 0) plan.tolerance = settings.tolerance;
}

// The solvers and where each was listed: --solvers, else the file's list, else the default list.
std::vector<std::pair<std::string, std::string>> listed_solvers(const yaml::Context& s, const YAML::Node& root,
                                                                const Settings& settings) {
  std::vector<std::pair<std::string, std::string>> specs;
  if (!settings.solvers.empty()) {
    for (const std::string& spec : split_solver_list(settings.solvers)) specs.emplace_back(spec, "--solvers");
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
  return specs;
}

// A case's name, plugins and options as written (the name checked and unique among `earlier`).
Case case_fields(const yaml::Context& s, const YAML::Node& node, const std::string& field,
                 const std::vector<Case>& earlier, SpecPlaces& places) {
  yaml::check_keys(s, node, field,
                   {"name", "description", "robot", "trajectory", "model", "model_options", "objective",
                    "objective_options", "solver_options", "evaluation", "time_limit"});
  Case c;
  c.where = s.at(node, field);
  const YAML::Node name = yaml::required(s, node, field, "name");
  c.name = yaml::text(s, name, field + ".name");
  if (!plain_name(c.name, true))
    s.fail(name, field + ".name", fmt::format("'{}' is not a case name: use letters, digits and _ - . + : only", c.name));
  for (const Case& other : earlier)
    if (other.name == c.name)
      s.fail(name, field + ".name", fmt::format("case '{}' is defined twice (also at {})", c.name, other.where));
  c.model = yaml::text(s, yaml::required(s, node, field, "model"), field + ".model");
  c.objective = yaml::text(s, yaml::required(s, node, field, "objective"), field + ".objective");
  c.model_options = option_map(s, node["model_options"], field + ".model_options");
  c.objective_options = option_map(s, node["objective_options"], field + ".objective_options");
  c.solver_options = solver_option_map(s, node["solver_options"], field + ".solver_options", places);
  return c;
}

// robot and trajectory: "default" (or absent) for the built-in ones, else files relative to the
// case file; loaded (a robot once for all the cases that name it) into c.request.
void load_case_inputs(const yaml::Context& s, const YAML::Node& node, const std::string& field, Case& c,
                      std::map<std::string, Robot>& robots) {
  const auto file_field = [&](const char* key, std::string& path) {
    const YAML::Node value = node[key];
    if (!value) return;
    const std::string text = yaml::text(s, value, field + "." + key);
    if (text == "default") return;
    path = relative_to(s.file, text);
    std::error_code error;
    if (!fs::exists(path, error)) s.fail(value, field + "." + key, fmt::format("no such file '{}'", path));
  };
  file_field("robot", c.robot_file);
  file_field("trajectory", c.trajectory_file);
  if (!robots.count(c.robot_file))
    robots.emplace(c.robot_file, c.robot_file.empty() ? default_robot() : load_robot(c.robot_file));
  c.request.robot = robots.at(c.robot_file);
  const Index joints = c.request.robot.joint_count();
  c.request.trajectory =
      c.trajectory_file.empty() ? default_trajectory(c.request.robot) : load_trajectory(c.trajectory_file, joints);
  check_finite_reactions(c.request.robot, c.request.trajectory);
}

// The case's model and objective created with their options (checked now rather than when the
// job runs; the instances kept in plan.keep).
void check_case_plugins(const yaml::Context& s, const YAML::Node& node, const std::string& field, Case& c,
                        const PluginRegistry& registry, Plan& plan) {
  c.request.model = c.model;
  c.request.objective = c.objective;
  c.request.model_options = assignments(c.model_options);
  c.request.objective_options = assignments(c.objective_options);
  plan.keep["model " + c.model] =
      validated(c.model_options, s.at(node["model"], field + ".model"), [&](const OptionAssignments& o) {
        return std::shared_ptr<void>(registry.create_model(c.model, o));
      });
  plan.keep["objective " + c.objective] =
      validated(c.objective_options, s.at(node["objective"], field + ".objective"), [&](const OptionAssignments& o) {
        return std::shared_ptr<void>(registry.create_objective(c.objective, o));
      });
}

// evaluation: regressor (default) or direct (docs/performance.md); direct takes rms only.
// time_limit: seconds for each solve, as cfw run --time-limit (docs/errors.md, "Misbehaving
// plugins"), up to .inf (no limit); NaN is refused (!(seconds > 0)).
void read_solve_settings(const yaml::Context& s, const YAML::Node& node, const std::string& field, Case& c,
                         const PluginRegistry& registry) {
  if (const YAML::Node value = node["evaluation"]) {
    const std::string where = s.at(value, field + ".evaluation");
    c.request.evaluation = parse_evaluation(yaml::text(s, value, field + ".evaluation"), where);
    try {
      if (c.request.evaluation == Evaluation::direct) check_direct_evaluation(registry, c.request);
    } catch (const OptionError& e) {
      throw OptionError(fmt::format("{}: {}", where, e.what()));
    }
  }
  if (const YAML::Node value = node["time_limit"]) {
    const double seconds = scalar_as<double>(value).value_or(0);
    if (!(seconds > 0))
      s.fail(value, field + ".time_limit",
             fmt::format("expected a number of seconds > 0 (.inf: no limit), got '{}'", written(value)));
    c.request.time_limit = seconds;
  }
}

}  // namespace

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

Plan read_plan(const Settings& settings, const PluginRegistry& registry) {
  Plan plan;
  plan.file = settings.case_file.empty() ? default_case_file() : settings.case_file;
  const yaml::Context s{plan.file};
  const YAML::Node root = load_yaml_file(plan.file, "case");
  if (!root || root.IsNull()) throw InputError(fmt::format("{}: empty case file: expected cases: [...]", plan.file));
  yaml::check_keys(s, root, "", {"description", "repetitions", "tolerance", "solvers", "solver_options", "cases"});
  read_run_settings(s, root, settings, plan);
  plan.solvers = checked_solvers(registry, listed_solvers(s, root, settings));

  // Solver options: the file's, each case's, then --solver-opt; bare names apply to all algorithms.
  SpecPlaces places;
  const SolverSettings file_options = solver_option_map(s, root["solver_options"], "solver_options", places);
  const SolverSettings command_line_options = command_line_solver_options(settings.solver_options, places);

  const YAML::Node cases = yaml::required(s, root, "", "cases");
  if (!cases.IsSequence() || cases.size() == 0) s.fail(cases, "cases", "expected a list of at least one case");
  std::map<std::string, Robot> robots;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const YAML::Node node = cases[i];
    const std::string field = fmt::format("cases[{}]", i);
    Case c = case_fields(s, node, field, plan.cases, places);
    load_case_inputs(s, node, field, c, robots);
    check_case_plugins(s, node, field, c, registry, plan);
    read_solve_settings(s, node, field, c, registry);
    plan.cases.push_back(std::move(c));
  }
  check_solver_option_keys(registry, places, plan.solvers);
  plan_jobs(plan, file_options, command_line_options, registry);
  return plan;
}

}  // namespace cfw::bench
