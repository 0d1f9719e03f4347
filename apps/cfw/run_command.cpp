#include "commands.hpp"

#include "density_output.hpp"
#include "exit_codes.hpp"
#include "number_checks.hpp"
#include "outputs.hpp"
#include "progress.hpp"
#include "report.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/optimization.hpp>
#include <cfw/registry.hpp>
#include <cfw/urdf.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

namespace cfw::cli {

namespace {

// A plugin call still running this long after --time-limit will not return: the watchdog ends cfw.
constexpr double kWatchdogGrace = 2.0;

// The files the plugins' options name (a points file, Ipopt's output_file), by their declared roles.
void declare_plugin_files(OutputTransaction& outputs, const PluginRegistry& registry,
                          const OptimizationRequest& request) {
  outputs.add_plugin_files(registry.find(PluginKind::model, request.model).info, request.model_options,
                           "model " + request.model);
  outputs.add_plugin_files(registry.find(PluginKind::objective, request.objective).info,
                           request.objective_options, "objective " + request.objective);
  outputs.add_plugin_files(registry.find(PluginKind::solver, request.solver).info, request.solver_options,
                           "solver " + request.solver);
}

// --density-out DIR: a .vti per link, and with --plot a figure per link in the figure directory.
void declare_density_outputs(OutputTransaction& outputs, const InputOptions& input,
                             const std::optional<plot::Options>& figures, const Robot& robot) {
  if (input.density_directory.empty()) return;
  for (const std::string& path : density_output::field_paths(input.density_directory, robot))
    outputs.add_output(path, "--density-out", true);
  if (figures) plot::declare_figures(outputs, *figures, density_output::figure_stems(robot), "--plot");
}

// Whether the model gives a density field (asked at its start point, before the solve).
bool gives_density_field(const PluginRegistry& registry, const OptimizationRequest& request) {
  const std::shared_ptr<Model> model = registry.create_model(request.model, request.model_options);
  const Parametrisation parametrisation = model->parametrise(request.robot);
  return model->density_field(parametrisation.start, 0).has_value();
}

// --density-out needs a model with a density field: asked before the solve, so that a run is not
// spent on outputs that cannot be written.
void check_density_model(const PluginRegistry& registry, const InputOptions& input, const OptimizationRequest& request) {
  if (input.density_directory.empty()) return;
  if (!gives_density_field(registry, request))
    throw InputError(
        fmt::format("--density-out: model {} gives no density field (the density model does)", request.model));
}

// The density figures, drawn before anything is written.
std::optional<plot::Figures> density_outputs(const InputOptions& input, const std::optional<plot::Options>& figures,
                                             const OptimizationRequest& request, const OptimizationResult& result) {
  if (input.density_directory.empty()) return std::nullopt;
  for (const LinkDesign& link : result.links)
    if (!link.density)
      throw PluginError(fmt::format("model {} gave a density field at its start but none for its design", request.model));
  if (!figures) return std::nullopt;
  return plot::Figures(density_output::drawing(request.robot, result), *figures);
}

// The option that turns the solver's own log on (SolverCapabilities::log_option), asked of the
// solver as configured; an empty name when it has none.
std::pair<std::string, std::string> solver_log_option(const PluginRegistry& registry, const OptimizationRequest& request) {
  const auto solver = registry.create_solver(request.solver, request.solver_options);
  const std::string plugin =
      plugin_label(PluginKind::solver, request.solver, registry.find(PluginKind::solver, request.solver).file);
  return call_plugin(plugin, "capabilities", [&] { return solver->capabilities(); }).log_option;
}

// Runs the optimisation with, when --verbose, the solver's own log if it has one (its capabilities'
// log option, e.g. Ipopt's print_level 5 on stdout, unless the option is given) or else the
// kernel's trace of every objective evaluation on stderr; otherwise the progress line (a terminal
// only, not with --quiet). The request itself is reported unchanged: --verbose changes no output file.
OptimizationResult optimize_with_display(const PluginRegistry& registry, OptimizationRequest request,
                                         const Display& display) {
  if (display.verbose) {
    const auto log_option = solver_log_option(registry, request);
    if (log_option.first.empty())
      request.on_evaluation = [](long evaluation, double value) {
        std::fprintf(stderr, "evaluation %ld: objective %.17g\n", evaluation, value);
      };
    else if (std::none_of(request.solver_options.begin(), request.solver_options.end(),
                          [&](const auto& o) { return o.first == log_option.first; }))
      request.solver_options.push_back(log_option);
    return optimize(registry, request);
  }
  ProgressLine progress(!display.quiet);
  if (progress.shown())
    request.on_evaluation = [&progress](long evaluation, double value) {
      if (progress.due()) progress.draw(fmt::format("cfw run: {} evaluations, objective {:.6f}", evaluation, value));
    };
  return optimize(registry, request);
}

// The request of the command line: robot, trajectory, plugins and their options.
OptimizationRequest run_request(const RunArguments& run) {
  OptimizationRequest request;
  request.robot = load_robot(run.input);
  request.trajectory = load_trajectory(run.input, request.robot);
  request.model = run.model;
  request.objective = run.objective;
  request.solver = run.solver;
  request.model_options = assignments(run.model_options, "--model-opt");
  request.objective_options = assignments(run.objective_options, "--objective-opt");
  request.solver_options = assignments(run.solver_options, "--solver-opt");
  request.evaluation = parse_evaluation(run.evaluation, "--evaluation");
  request.time_limit = run.time_limit;
  return request;
}

// Not converged (exit 4): the solver's summary, why, and the best point found, on stderr.
void report_not_converged(const RunArguments& run, const OptimizationRequest& request,
                          const OptimizationResult& result) {
  std::fputs(result.summary.full().c_str(), stderr);
  const std::string what = result.summary.status == SolverStatus::time_limit
                               ? fmt::format("solver {} reached the time limit of {} s", run.solver, run.time_limit)
                               : report::not_converged_text(request, result);
  // A density model has thousands of variables: the first ones say enough on a terminal.
  constexpr Index kShown = 60;
  const Vector& x = result.summary.x;
  const Index shown = std::min(x.size(), kShown);
  const std::string more = x.size() > shown ? fmt::format(" ... ({} values in all)", x.size()) : "";
  std::fputs(fmt::format("error: {}; best point found (objective {:.10g}):\n  {}{}\nno output written\n", what,
                         result.summary.objective, fmt::join(x.data(), x.data() + shown, " "), more)
                 .c_str(),
             stderr);
}

// The reaction figures of the original and the optimized design.
plot::Figures reaction_figures(const OptimizationRequest& request, const OptimizationResult& result,
                               const plot::Options& options) {
  plot::Data data{request.trajectory.time, result.moment_mode, {}};
  data.series.push_back(plot::series("original", result.original_history, result.moment_mode));
  data.series.push_back(plot::series("optimized", result.optimized_history, result.moment_mode));
  return plot::Figures(data, options);
}

// Every file of the run, into the transaction (committed by the caller).
void write_run_outputs(OutputTransaction& outputs, const InputOptions& input, const OptimizationRequest& request,
                       const OptimizationResult& result, const std::optional<plot::Figures>& figures,
                       const std::optional<plot::Figures>& density_figures) {
  if (!input.output.empty()) outputs.write(input.output, report::run_json(request, result));
  if (!input.urdf_output.empty()) outputs.write(input.urdf_output, to_urdf(result.optimized_robot));
  if (!input.mjcf_output.empty()) outputs.write(input.mjcf_output, to_mjcf(result.optimized_robot));
  if (!input.csv_directory.empty()) {
    outputs.write(csv_path(input.csv_directory, "original.csv"),
                  report::reactions_csv(request.robot, request.trajectory, result.original_history));
    outputs.write(csv_path(input.csv_directory, "optimized.csv"),
                  report::reactions_csv(result.optimized_robot, request.trajectory, result.optimized_history));
  }
  if (figures) figures->write_to(outputs);
  if (!input.density_directory.empty()) {
    const std::vector<std::string> paths = density_output::field_paths(input.density_directory, request.robot);
    for (std::size_t i = 0; i < paths.size(); ++i) outputs.write(paths[i], density_output::vti(*result.links[i].density));
  }
  if (density_figures) density_figures->write_to(outputs);
}

}  // namespace

void add_run_options(CLI::App& command, RunArguments& run) {
  add_input_options(command, run.input);
  command.add_option("--model", run.model, "model plugin, e.g. sevenpoint")->required();
  command.add_option("--objective", run.objective, "objective plugin, e.g. rms")->required();
  command.add_option("--solver", run.solver, "solver plugin, e.g. ipopt or nlopt")->required();
  command.add_option("--model-opt", run.model_options, "model option key=value (repeatable)");
  command.add_option("--objective-opt", run.objective_options, "objective option key=value (repeatable)");
  command.add_option("--solver-opt", run.solver_options, "solver option key=value (repeatable)");
  command.add_option("--evaluation", run.evaluation,
                     "regressor (default) or direct: Newton-Euler over all samples at every evaluation, "
                     "finite-difference gradients (rms only; for comparison, see docs/performance.md)")
      ->check(CLI::IsMember({"regressor", "direct"}));
  command.add_option("--time-limit", run.time_limit,
                     "wall-clock seconds for the optimisation, > 0 (inf or >= 1e9: no limit); then the best point is "
                     "reported (exit 4), and a plugin call still running 2 s later ends cfw (exit 3)")
      ->check(cli::positive_number);
  add_plot_options(command, run.plot, kReactionFiguresHelp);
  command.add_option("--density-out", run.input.density_directory,
                     "a density model's field per link as VTK image data (DIR/LINK.vti, ParaView; default with --plot: "
                     "its directory); with --plot also a figure per link (density_LINK)")
      ->check(outputs::non_empty_path());
  CLI::Option* quiet = command.add_flag("--quiet", run.display.quiet, "no progress line on the terminal while solving");
  command.add_flag("--verbose", run.display.verbose,
                   "show the solver's own log (the option its capabilities name; Ipopt's on stdout) or, for a "
                   "solver without one, every objective evaluation on stderr")
      ->excludes(quiet);
}

int run_command(const RunArguments& run) {
  InputOptions input = run.input;
  const std::optional<plot::Options> figure_request = drawable_figures(run.plot);
  const PluginRegistry registry(input.plugin_path, {input.allow_untrusted_plugins});
  const OptimizationRequest request = run_request(run);
  // --plot DIR with a model that has a density field: its fields and figures go to DIR too, unless
  // --density-out names another directory (docs/density.md).
  if (input.density_directory.empty() && figure_request && gives_density_field(registry, request))
    input.density_directory = figure_request->directory;
  OutputTransaction outputs;
  declare_plugin_files(outputs, registry, request);
  declare_outputs(outputs, input, figure_request, {"original.csv", "optimized.csv"});
  declare_density_outputs(outputs, input, figure_request, request.robot);
  outputs.prepare();
  check_density_model(registry, input, request);

  std::optional<Watchdog> watchdog;  // disarmed before any output is written
  if (run.time_limit > 0)
    watchdog.emplace(run.time_limit + kWatchdogGrace, exit_plugin_error,
                     fmt::format("--time-limit {} s passed {} s ago and a plugin call has not returned", run.time_limit,
                                 kWatchdogGrace));
  const OptimizationResult result = optimize_with_display(registry, request, run.display);
  watchdog.reset();
  if (!is_success(result.summary.status)) {
    report_not_converged(run, request, result);
    return exit_not_converged;
  }
  std::optional<plot::Figures> figures;  // rendered before any output is written
  if (figure_request) figures.emplace(reaction_figures(request, result, *figure_request));
  const std::optional<plot::Figures> density_figures = density_outputs(input, figure_request, request, result);
  outputs::write_then_report(
      outputs, [&] { write_run_outputs(outputs, input, request, result, figures, density_figures); },
      report::run_text(request, result));
  if (figures) std::fputs(figures->summary().c_str(), stdout);
  if (density_figures) std::fputs(density_figures->summary().c_str(), stdout);
  return exit_success;
}

}  // namespace cfw::cli
