// cfw: reaction wrenches of serial manipulators and the mass redistribution that minimises them.
#include "bench.hpp"
#include "density_output.hpp"
#include "plugin_options.hpp"
#include "outputs.hpp"
#include "number_checks.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "report.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/optimization.hpp>
#include <cfw/urdf.hpp>
#include <cfw/registry.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

namespace {

// Documented in README.md ("Exit codes").
enum ExitCode : int {
  exit_success = 0,
  exit_internal_error = 1,
  exit_bad_input = 2,
  exit_plugin_error = 3,
  exit_not_converged = 4,
  exit_plot_error = 5,  // gnuplot not found or failed, or the figures could not be put in place
};

// A plugin call still running this long after --time-limit will not return: the watchdog ends cfw.
constexpr double kWatchdogGrace = 2.0;

struct InputOptions {
  std::string robot, trajectory, output, csv_directory, urdf_output, mjcf_output;
  std::vector<std::string> plugin_path;
  bool allow_untrusted_plugins = false;
  cfw::ChainSelection chain;       // --base, --tip, --fixed-base (and --lock, parsed from `locks`)
  std::vector<std::string> locks;  // --lock JOINT=VALUE
  bool strict_limits = false;
  std::string density_directory;   // cfw run --density-out DIR
  std::string geometry = "collision";      // --geometry collision|visual|none
  std::vector<std::string> package_paths;  // --package-path NAME=DIR
};

// --plot DIR [--plot-format F] [--plot-size WxH] on run and analyze; cfw plot has the same as
// --output, --format, --size.
struct PlotOptions {
  std::string directory, format = "both", size = "1200x800";
};

void add_plot_options(CLI::App& command, PlotOptions& plot) {
  CLI::Option* directory = command.add_option(
      "--plot", plot.directory, "draw force, moment and RMS figures with gnuplot into this directory")
      ->check(cfw::outputs::non_empty_path());
  command.add_option("--plot-format", plot.format, "figure format: png, svg or both (default both)")
      ->needs(directory);
  command.add_option("--plot-size", plot.size, "figure size WIDTHxHEIGHT in pixels (default 1200x800)")
      ->needs(directory);
}

cfw::plot::Options figure_options(const std::string& directory, const PlotOptions& plot, const char* format_flag,
                                  const char* size_flag) {
  cfw::plot::Options options;
  options.directory = directory;
  cfw::plot::set_format(options, plot.format, format_flag);
  cfw::plot::set_size(options, plot.size, size_flag);
  return options;
}

// Checked before any computation, so that a missing gnuplot costs nothing.
std::optional<cfw::plot::Options> requested_figures(const PlotOptions& plot) {
  if (plot.directory.empty()) return std::nullopt;
  cfw::plot::Options options = figure_options(plot.directory, plot, "--plot-format", "--plot-size");
  cfw::plot::find_gnuplot();
  return options;
}

void add_input_options(CLI::App& command, InputOptions& input) {
  command.add_option("--robot", input.robot, "robot file (native YAML, URDF or MJCF); default: the paper's PUMA 560");
  command.add_option("--trajectory", input.trajectory,
                     "trajectory file (.yaml: cycloidal, quintic, via, csv or tasks; or .csv samples); default: "
                     "eq. (28), 1001 samples");
  command.add_option("--urdf-out", input.urdf_output,
                     "write the design (run: optimized; analyze: as given) as URDF to this file")
      ->check(cfw::outputs::non_empty_path());
  command.add_option("--mjcf-out", input.mjcf_output,
                     "write the design (run: optimized; analyze: as given) as MJCF (MuJoCo XML) to this file")
      ->check(cfw::outputs::non_empty_path());
  command.add_option("--output", input.output, "write the result as JSON to this file")
      ->check(cfw::outputs::non_empty_path());
  command.add_option("--csv", input.csv_directory, "write per-sample reactions as CSV into this directory")
      ->check(cfw::outputs::non_empty_path());
  cfw::cli::add_plugin_options(command, input.plugin_path, input.allow_untrusted_plugins);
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

// --lock JOINT=VALUE, the value a finite number.
std::pair<std::string, double> parse_lock(const std::string& text) {
  const auto [joint, value] = cfw::parse_assignment(text, "--lock");
  double number = 0;
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), number);
  if (error != std::errc() || end != value.data() + value.size() || !std::isfinite(number))
    throw cfw::InputError(fmt::format("--lock {}: expected JOINT=VALUE with a finite number (rad or m), got '{}'", text, value));
  return {joint, number};
}

cfw::Robot load_robot(const InputOptions& input) {
  cfw::ChainSelection chain = input.chain;
  for (const std::string& lock : input.locks) chain.locks.push_back(parse_lock(lock));
  if (input.robot.empty() && !chain.empty())
    throw cfw::InputError("--base, --tip, --lock and --fixed-base choose a chain in a URDF or MJCF --robot; the "
                          "default robot is one chain already");
  cfw::GeometryOptions geometry;
  geometry.elements = cfw::geometry_elements(input.geometry);
  for (const std::string& path : input.package_paths) geometry.package_paths.push_back(cfw::parse_assignment(path, "--package-path"));
  cfw::Robot robot = input.robot.empty() ? cfw::default_robot() : cfw::load_robot(input.robot, chain, geometry);
  for (const std::string& warning : robot.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  return robot;
}

std::vector<std::string> joint_names(const cfw::Robot& robot) {
  std::vector<std::string> names;
  for (const cfw::Link& link : robot.links) names.push_back(link.file_joint.name);
  return names;
}

// The trajectory, checked against the robot file's joint limits: warnings, or with --strict-limits an error.
cfw::Trajectory load_trajectory(const InputOptions& input, const cfw::Robot& robot) {
  cfw::Trajectory trajectory = input.trajectory.empty() ? cfw::default_trajectory(robot)
                                                        : cfw::load_trajectory(input.trajectory, robot.joint_count(), joint_names(robot));
  cfw::follow_mimic_joints(robot, trajectory);
  cfw::check_finite_reactions(robot, trajectory);
  const std::vector<std::string> violations = cfw::joint_limit_violations(robot, trajectory);
  if (input.strict_limits && !violations.empty())
    throw cfw::InputError(fmt::format("trajectory {} (--strict-limits): {}", trajectory.source, fmt::join(violations, "; ")));
  for (const std::string& violation : violations)
    std::fprintf(stderr, "warning: trajectory %s: %s\n", trajectory.source.c_str(), violation.c_str());
  return trajectory;
}

cfw::OptionAssignments assignments(const std::vector<std::string>& texts, const char* flag) {
  cfw::OptionAssignments result;
  for (const auto& text : texts) result.push_back(cfw::parse_assignment(text, flag));
  return result;
}

std::string csv_path(const std::string& directory, const std::string& name) {
  return (std::filesystem::path(directory) / name).string();
}

// Every output of run or analyze, declared before any work (csv_names: the files of --csv DIR);
// the caller adds the inputs the kernel does not read itself, then prepares.
void declare_outputs(cfw::OutputTransaction& outputs, const InputOptions& input,
                     const std::optional<cfw::plot::Options>& figures, const std::vector<std::string>& csv_names) {
  if (!input.output.empty()) outputs.add_output(input.output, "--output");
  if (!input.urdf_output.empty()) outputs.add_output(input.urdf_output, "--urdf-out");
  if (!input.mjcf_output.empty()) outputs.add_output(input.mjcf_output, "--mjcf-out");
  if (!input.csv_directory.empty())
    for (const std::string& name : csv_names) outputs.add_output(csv_path(input.csv_directory, name), "--csv", true);
  if (figures) cfw::plot::declare_figures(outputs, *figures, cfw::plot::kReactionFigures, "--plot");
}

// The files the plugins' options name (a points file, Ipopt's output_file), by their declared roles.
void declare_plugin_files(cfw::OutputTransaction& outputs, const cfw::PluginRegistry& registry,
                          const cfw::OptimizationRequest& request) {
  outputs.add_plugin_files(registry.find(cfw::PluginKind::model, request.model).info, request.model_options,
                           "model " + request.model);
  outputs.add_plugin_files(registry.find(cfw::PluginKind::objective, request.objective).info,
                           request.objective_options, "objective " + request.objective);
  outputs.add_plugin_files(registry.find(cfw::PluginKind::solver, request.solver).info, request.solver_options,
                           "solver " + request.solver);
}

// --density-out DIR: a .vti per link, and with --plot a figure per link in the figure directory.
void declare_density_outputs(cfw::OutputTransaction& outputs, const InputOptions& input,
                             const std::optional<cfw::plot::Options>& figures, const cfw::Robot& robot) {
  if (input.density_directory.empty()) return;
  for (const std::string& path : cfw::density_output::field_paths(input.density_directory, robot))
    outputs.add_output(path, "--density-out", true);
  if (figures) cfw::plot::declare_figures(outputs, *figures, cfw::density_output::figure_stems(robot), "--plot");
}

// The density figures, drawn before anything is written; an error when the model has no field.
std::optional<cfw::plot::Figures> density_outputs(const InputOptions& input,
                                                  const std::optional<cfw::plot::Options>& figures,
                                                  const cfw::OptimizationRequest& request,
                                                  const cfw::OptimizationResult& result) {
  if (input.density_directory.empty()) return std::nullopt;
  for (const cfw::LinkDesign& link : result.links)
    if (!link.density)
      throw cfw::InputError(fmt::format("--density-out: model {} gives no density field (the density model does)",
                                        request.model));
  if (!figures) return std::nullopt;
  return cfw::plot::Figures(cfw::density_output::drawing(request.robot, result), *figures);
}

// What cfw run shows on the terminal while the solver works (--quiet, --verbose).
struct Display {
  bool quiet = false, verbose = false;
};

bool has_option(const cfw::PluginInfo& info, const std::string& name) {
  return std::any_of(info.options.begin(), info.options.end(), [&](const auto& o) { return o.name == name; });
}

// Runs the optimisation with, when --verbose, the solver's own log if it has one (a print_level
// option: Ipopt's, on stdout, level 5 unless given) or else the kernel's trace of every objective
// evaluation on stderr; otherwise the progress line (a terminal only, not with --quiet). The
// request itself is reported unchanged: --verbose changes no output file.
cfw::OptimizationResult optimize_with_display(const cfw::PluginRegistry& registry, cfw::OptimizationRequest request,
                                              const Display& display) {
  if (display.verbose) {
    if (!has_option(registry.find(cfw::PluginKind::solver, request.solver).info, "print_level"))
      request.on_evaluation = [](long evaluation, double value) {
        std::fprintf(stderr, "evaluation %ld: objective %.17g\n", evaluation, value);
      };
    else if (std::none_of(request.solver_options.begin(), request.solver_options.end(),
                          [](const auto& o) { return o.first == "print_level"; }))
      request.solver_options.emplace_back("print_level", "5");
    return cfw::optimize(registry, request);
  }
  cfw::ProgressLine progress(!display.quiet);
  if (progress.shown())
    request.on_evaluation = [&progress](long evaluation, double value) {
      if (progress.due()) progress.draw(fmt::format("cfw run: {} evaluations, objective {:.6f}", evaluation, value));
    };
  return cfw::optimize(registry, request);
}

int run_command(const InputOptions& input, const PlotOptions& plot, const Display& display, const std::string& model,
                const std::string& objective, const std::string& solver,
                const std::vector<std::string>& model_options, const std::vector<std::string>& objective_options,
                const std::vector<std::string>& solver_options, const std::string& evaluation, double time_limit) {
  const std::optional<cfw::plot::Options> figure_request = requested_figures(plot);
  const cfw::PluginRegistry registry(input.plugin_path, {input.allow_untrusted_plugins});
  cfw::OptimizationRequest request;
  request.robot = load_robot(input);
  request.trajectory = load_trajectory(input, request.robot);
  request.model = model;
  request.objective = objective;
  request.solver = solver;
  request.model_options = assignments(model_options, "--model-opt");
  request.objective_options = assignments(objective_options, "--objective-opt");
  request.solver_options = assignments(solver_options, "--solver-opt");
  request.evaluation = cfw::parse_evaluation(evaluation, "--evaluation");
  request.time_limit = time_limit;
  cfw::OutputTransaction outputs;
  declare_plugin_files(outputs, registry, request);
  declare_outputs(outputs, input, figure_request, {"original.csv", "optimized.csv"});
  declare_density_outputs(outputs, input, figure_request, request.robot);
  outputs.prepare();

  std::optional<cfw::Watchdog> watchdog;  // disarmed before any output is written
  if (time_limit > 0)
    watchdog.emplace(time_limit + kWatchdogGrace, exit_plugin_error,
                     fmt::format("--time-limit {} s passed {} s ago and a plugin call has not returned", time_limit,
                                 kWatchdogGrace));
  const cfw::OptimizationResult result = optimize_with_display(registry, request, display);
  watchdog.reset();
  if (!cfw::is_success(result.summary.status)) {
    std::fputs(result.summary.full().c_str(), stderr);
    const std::string what = result.summary.status == cfw::SolverStatus::time_limit
                                 ? fmt::format("solver {} reached the time limit of {} s", solver, time_limit)
                                 : cfw::report::not_converged_text(request, result);
    std::fputs(fmt::format("error: {}; best point found (objective {:.10g}):\n  {}\nno output written\n", what,
                           result.summary.objective,
                           fmt::join(result.summary.x.data(), result.summary.x.data() + result.summary.x.size(), " "))
                   .c_str(),
               stderr);
    return exit_not_converged;
  }
  std::optional<cfw::plot::Figures> figures;  // rendered before any output is written
  if (figure_request) {
    cfw::plot::Data data{request.trajectory.time, result.moment_mode, {}};
    data.series.push_back(cfw::plot::series("original", result.original_history, result.moment_mode));
    data.series.push_back(cfw::plot::series("optimized", result.optimized_history, result.moment_mode));
    figures.emplace(data, *figure_request);
  }
  const std::optional<cfw::plot::Figures> density_figures = density_outputs(input, figure_request, request, result);
  cfw::outputs::write_then_report(
      outputs,
      [&] {
        if (!input.output.empty()) outputs.write(input.output, cfw::report::run_json(request, result));
        if (!input.urdf_output.empty()) outputs.write(input.urdf_output, cfw::to_urdf(result.optimized_robot));
        if (!input.mjcf_output.empty()) outputs.write(input.mjcf_output, cfw::to_mjcf(result.optimized_robot));
        if (!input.csv_directory.empty()) {
          outputs.write(csv_path(input.csv_directory, "original.csv"),
                        cfw::report::reactions_csv(request.robot, request.trajectory, result.original_history));
          outputs.write(csv_path(input.csv_directory, "optimized.csv"),
                        cfw::report::reactions_csv(result.optimized_robot, request.trajectory, result.optimized_history));
        }
        if (figures) figures->write_to(outputs);
        if (!input.density_directory.empty()) {
          const std::vector<std::string> paths = cfw::density_output::field_paths(input.density_directory, request.robot);
          for (std::size_t i = 0; i < paths.size(); ++i) outputs.write(paths[i], cfw::density_output::vti(*result.links[i].density));
        }
        if (density_figures) density_figures->write_to(outputs);
      },
      cfw::report::run_text(request, result));
  if (figures) std::fputs(figures->summary().c_str(), stdout);
  if (density_figures) std::fputs(density_figures->summary().c_str(), stdout);
  return exit_success;
}

int analyze_command(const InputOptions& input, const PlotOptions& plot) {
  const std::optional<cfw::plot::Options> figure_request = requested_figures(plot);
  const cfw::Robot robot = load_robot(input);
  const cfw::Trajectory trajectory = load_trajectory(input, robot);
  cfw::OutputTransaction outputs;
  declare_outputs(outputs, input, figure_request, {"reactions.csv"});
  outputs.prepare();
  const cfw::ReactionHistory history = cfw::reaction_history(robot, trajectory);
  const cfw::RmsTable rms = cfw::rms_table(history);
  // No moment mode here: the full moment, the paper's |n| (cfw plot --moment constraint re-draws).
  std::optional<cfw::plot::Figures> figures;
  if (figure_request)
    figures.emplace(cfw::plot::Data{trajectory.time, cfw::MomentMode::full,
                                    {cfw::plot::series("original", history, cfw::MomentMode::full)}},
                    *figure_request);
  cfw::outputs::write_then_report(
      outputs,
      [&] {
        if (!input.output.empty()) outputs.write(input.output, cfw::report::analysis_json(robot, trajectory, rms));
        if (!input.urdf_output.empty()) outputs.write(input.urdf_output, cfw::to_urdf(robot));
        if (!input.mjcf_output.empty()) outputs.write(input.mjcf_output, cfw::to_mjcf(robot));
        if (!input.csv_directory.empty())
          outputs.write(csv_path(input.csv_directory, "reactions.csv"),
                        cfw::report::reactions_csv(robot, trajectory, history));
        if (figures) figures->write_to(outputs);
      },
      cfw::report::analysis_text(robot, trajectory, rms));
  if (figures) std::fputs(figures->summary().c_str(), stdout);
  return exit_success;
}

int plot_command(const std::string& csv_directory, const std::string& output, const PlotOptions& plot,
                 const std::string& moment) {
  const cfw::plot::Options options =
      figure_options(output.empty() ? csv_directory : output, plot, "--format", "--size");
  const cfw::plot::Data data = cfw::plot::read_csv_directory(
      csv_directory, moment == "constraint" ? cfw::MomentMode::constraint : cfw::MomentMode::full);
  cfw::OutputTransaction outputs;
  cfw::plot::declare_figures(outputs, options, cfw::plot::kReactionFigures, "--output");
  outputs.prepare();
  const cfw::plot::Figures figures(data, options);
  cfw::outputs::write_then_report(outputs, [&] { figures.write_to(outputs); }, figures.summary());
  return exit_success;
}

// Both survive a plugin file that fails, crashes or exits while loading: it is named, and the
// exit status is 3 (README "Exit codes").
int plugins_command(const std::vector<std::string>& plugin_path, bool allow_untrusted) {
  const cfw::PluginRegistry registry(plugin_path, {allow_untrusted});
  const cfw::PluginSurvey survey = registry.survey();
  std::fputs(cfw::report::plugins_text(survey, registry.directories()).c_str(), stdout);
  if (survey.failures.empty()) return exit_success;
  std::fprintf(stderr, "error: %zu plugin file(s) could not be loaded (listed above)\n", survey.failures.size());
  return exit_plugin_error;
}

int describe_command(const std::string& name, const std::vector<std::string>& plugin_path, bool allow_untrusted) {
  const cfw::PluginRegistry registry(plugin_path, {allow_untrusted});
  const cfw::PluginSurvey survey = registry.survey();
  std::string out;
  std::vector<std::string> known;
  for (const auto& entry : survey.plugins) {
    if (entry.info.name == name) out += (out.empty() ? "" : "\n") + cfw::report::plugin_text(entry);
    if (std::find(known.begin(), known.end(), entry.info.name) == known.end()) known.push_back(entry.info.name);
  }
  for (const auto& failure : survey.failures) std::fprintf(stderr, "error: %s\n", cfw::printable(failure.reason).c_str());
  if (out.empty())
    throw cfw::InputError(fmt::format("unknown plugin '{}'; known plugins: {} (searched {})", cfw::printable(name),
                                      known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")),
                                      fmt::join(registry.directories(), ":")));
  std::fputs(out.c_str(), stdout);
  return survey.failures.empty() ? exit_success : exit_plugin_error;
}

// Only cfw bench divides its work over MPI ranks: any other command under mpirun -np N would run
// N times over, N processes writing the same outputs. Refused on every rank (docs/bench.md, "MPI").
void refuse_mpi_launch(const std::string& command) {
  const int processes = cfw::bench::mpi_processes();
  if (processes > 1)
    throw cfw::InputError(fmt::format("cfw {0} was started by mpirun with {1} processes and would run {1} times: only "
                                      "cfw bench divides its work over MPI ranks; run cfw {0} without mpirun",
                                      command, processes));
}

// `cfw help COMMAND` prints what `cfw COMMAND --help` prints; `cfw help` what `cfw --help` does.
int help_command(const CLI::App& app, const std::string& command) {
  if (command.empty()) {
    std::fputs(app.get_formatter()->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal).c_str(), stdout);
    return exit_success;
  }
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == command) {
      std::fputs(sub->help(app.get_name()).c_str(), stdout);
      return exit_success;
    }
    commands.push_back(sub->get_name());
  }
  throw cfw::InputError(fmt::format("unknown command '{}'; commands: {}", command, fmt::join(commands, ", ")));
}

}  // namespace

int main(int argc, char** argv) {
  cfw::handle_termination_signals();  // before any thread starts
  // Whole lines on stdout before each message on stderr, in a pipe as at a terminal (a report longer
  // than stdio's buffer was otherwise cut by the error line that follows it).
  std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
  CLI::App app{"cfw: joint reaction forces of serial manipulators, and link mass designs that minimise them"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cfw 0.1.0");

  InputOptions run_input, analyze_input;
  PlotOptions run_plot, analyze_plot, plot_plot;
  std::string plot_csv, plot_output, plot_moment = "full";
  std::string model, objective, solver, evaluation = "regressor";
  double time_limit = 0;
  std::vector<std::string> model_options, objective_options, solver_options, plugins_path;
  bool allow_untrusted_plugins = false;

  CLI::App* run = app.add_subcommand("run", "optimise the link mass distribution and report original vs optimized");
  add_input_options(*run, run_input);
  run->add_option("--model", model, "model plugin, e.g. sevenpoint")->required();
  run->add_option("--objective", objective, "objective plugin, e.g. rms")->required();
  run->add_option("--solver", solver, "solver plugin, e.g. ipopt or nlopt")->required();
  run->add_option("--model-opt", model_options, "model option key=value (repeatable)");
  run->add_option("--objective-opt", objective_options, "objective option key=value (repeatable)");
  run->add_option("--solver-opt", solver_options, "solver option key=value (repeatable)");
  run->add_option("--evaluation", evaluation,
                  "regressor (default) or direct: Newton-Euler over all samples at every evaluation, "
                  "finite-difference gradients (rms only; for comparison, see docs/performance.md)")
      ->check(CLI::IsMember({"regressor", "direct"}));
  run->add_option("--time-limit", time_limit,
                  "wall-clock seconds for the optimisation, > 0 (inf or >= 1e9: no limit); then the best point is "
                  "reported (exit 4), and a plugin call still running 2 s later ends cfw (exit 3)")
      ->check(cfw::cli::positive_number);
  add_plot_options(*run, run_plot);
  run->add_option("--density-out", run_input.density_directory,
                  "a density model's field per link as VTK image data (DIR/LINK.vti, ParaView); with --plot also a "
                  "figure per link (density_LINK)")
      ->check(cfw::outputs::non_empty_path());
  Display run_display;
  CLI::Option* quiet = run->add_flag("--quiet", run_display.quiet, "no progress line on the terminal while solving");
  run->add_flag("--verbose", run_display.verbose,
                "show the solver's log (Ipopt: print_level 5 on stdout) or, for a solver without one, every "
                "objective evaluation on stderr")
      ->excludes(quiet);

  CLI::App* analyze = app.add_subcommand("analyze", "reactions of the robot as given, no optimisation");
  add_input_options(*analyze, analyze_input);
  add_plot_options(*analyze, analyze_plot);

  CLI::App* plot = app.add_subcommand("plot", "re-draw the figures from the CSV files of run/analyze --csv DIR");
  plot->add_option("--csv", plot_csv, "directory with original.csv and optimized.csv (run) or reactions.csv (analyze)")
      ->required()
      ->check(cfw::outputs::non_empty_path());
  plot->add_option("--output", plot_output, "directory the figures go to (default: the --csv directory)")
      ->check(cfw::outputs::non_empty_path());
  plot->add_option("--format", plot_plot.format, "figure format: png, svg or both (default both)");
  plot->add_option("--size", plot_plot.size, "figure size WIDTHxHEIGHT in pixels (default 1200x800)");
  plot->add_option("--moment", plot_moment, "moment magnitude: full (default) or constraint, as the run's objective")
      ->check(CLI::IsMember({"full", "constraint"}));

  cfw::bench::Settings bench_settings;
  CLI::App* bench = app.add_subcommand(
      "bench", "solve a set of cases with several solvers: table, JSON, CSV and performance profiles");
  cfw::bench::add_options(*bench, bench_settings);

  CLI::App* plugins = app.add_subcommand("plugins", "list every plugin found, with its options");
  cfw::cli::add_plugin_options(*plugins, plugins_path, allow_untrusted_plugins);

  std::string describe_name;
  CLI::App* describe = app.add_subcommand("describe", "one plugin: kind, version, summary and every option");
  describe->add_option("plugin", describe_name, "plugin name, e.g. ipopt")->required();
  cfw::cli::add_plugin_options(*describe, plugins_path, allow_untrusted_plugins);

  std::string help_topic;
  CLI::App* help = app.add_subcommand("help", "the help of a command (the same as cfw COMMAND --help)");
  help->add_option("command", help_topic, "a command, e.g. run");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? exit_success : exit_bad_input;
  }

  try {
    if (!*bench) refuse_mpi_launch(app.get_subcommands().front()->get_name());
    if (*run)
      return run_command(run_input, run_plot, run_display, model, objective, solver, model_options, objective_options,
                         solver_options, evaluation, time_limit);
    if (*analyze) return analyze_command(analyze_input, analyze_plot);
    if (*plot) return plot_command(plot_csv, plot_output, plot_plot, plot_moment);
    if (*plugins) return plugins_command(plugins_path, allow_untrusted_plugins);
    if (*describe) return describe_command(describe_name, plugins_path, allow_untrusted_plugins);
    if (*help) return help_command(app, help_topic);
    if (*bench) return cfw::bench::run(bench_settings);
  } catch (const cfw::PluginError& e) {
    std::fprintf(stderr, "error: %s\n", cfw::printable(e.what()).c_str());
    return exit_plugin_error;
  } catch (const cfw::InputError& e) {
    std::fprintf(stderr, "error: %s\n", cfw::printable(e.what()).c_str());
    return exit_bad_input;
  } catch (const cfw::plot::PlotError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return exit_plot_error;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", cfw::printable(e.what()).c_str());
    return exit_internal_error;
  } catch (...) {
    std::fputs("internal error: an exception not derived from std::exception\n", stderr);
    return exit_internal_error;
  }
  return exit_internal_error;
}
