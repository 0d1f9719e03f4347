#include "commands.hpp"

#include "exit_codes.hpp"
#include "outputs.hpp"
#include "plot.hpp"
#include "plugin_options.hpp"
#include "report.hpp"

#include <cfw/dynamics.hpp>
#include <cfw/error.hpp>
#include <cfw/mjcf.hpp>
#include <cfw/registry.hpp>
#include <cfw/urdf.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <optional>

namespace cfw::cli {

namespace {

int analyze_command(const InputOptions& input, const PlotOptions& plot) {
  const std::optional<cfw::plot::Options> figure_request = drawable_figures(plot);
  const Robot robot = load_robot(input);
  const Trajectory trajectory = load_trajectory(input, robot);
  OutputTransaction outputs;
  declare_outputs(outputs, input, figure_request, {"reactions.csv"});
  outputs.prepare();
  const ReactionHistory history = reaction_history(robot, trajectory);
  const RmsTable rms = rms_table(history);
  // No moment mode here: the full moment, the paper's |n| (cfw plot --moment constraint re-draws).
  std::optional<cfw::plot::Figures> figures;
  if (figure_request)
    figures.emplace(
        cfw::plot::Data{trajectory.time, MomentMode::full, {cfw::plot::series("original", history, MomentMode::full)}},
        *figure_request);
  outputs::write_then_report(
      outputs,
      [&] {
        if (!input.output.empty()) outputs.write(input.output, report::analysis_json(robot, trajectory, rms));
        if (!input.urdf_output.empty()) outputs.write(input.urdf_output, to_urdf(robot));
        if (!input.mjcf_output.empty()) outputs.write(input.mjcf_output, to_mjcf(robot));
        if (!input.csv_directory.empty())
          outputs.write(csv_path(input.csv_directory, "reactions.csv"),
                        report::reactions_csv(robot, trajectory, history));
        if (figures) figures->write_to(outputs);
      },
      report::analysis_text(robot, trajectory, rms));
  if (figures) std::fputs(figures->summary().c_str(), stdout);
  return exit_success;
}

int plot_command(const PlotArguments& arguments) {
  const std::string& csv_directory = arguments.csv_directory;
  const cfw::plot::Options options = figure_options(arguments.output.empty() ? csv_directory : arguments.output,
                                                    arguments.plot, "--format", "--size");
  const cfw::plot::Data data = cfw::plot::read_csv_directory(
      csv_directory, arguments.moment == "constraint" ? MomentMode::constraint : MomentMode::full);
  OutputTransaction outputs;
  cfw::plot::declare_figures(outputs, options, cfw::plot::kReactionFigures, "--output");
  outputs.prepare();
  const cfw::plot::Figures figures(data, options);
  outputs::write_then_report(outputs, [&] { figures.write_to(outputs); }, figures.summary());
  return exit_success;
}

// Both survive a plugin file that fails, crashes or exits while loading: it is named, and the
// exit status is 3 (README "Exit codes").
int plugins_command(const PluginArguments& plugins) {
  const PluginRegistry registry(plugins.path, {plugins.allow_untrusted});
  const PluginSurvey survey = registry.survey();
  std::fputs(report::plugins_text(survey, registry.directories()).c_str(), stdout);
  if (survey.failures.empty()) return exit_success;
  std::fprintf(stderr, "error: %zu plugin file(s) could not be loaded (listed above)\n", survey.failures.size());
  return exit_plugin_error;
}

int describe_command(const std::string& name, const PluginArguments& plugins) {
  const PluginRegistry registry(plugins.path, {plugins.allow_untrusted});
  const PluginSurvey survey = registry.survey();
  std::string out;
  std::vector<std::string> known;
  for (const auto& entry : survey.plugins) {
    if (entry.info.name == name) out += (out.empty() ? "" : "\n") + report::plugin_text(entry);
    if (std::find(known.begin(), known.end(), entry.info.name) == known.end()) known.push_back(entry.info.name);
  }
  for (const auto& failure : survey.failures) std::fprintf(stderr, "error: %s\n", printable(failure.reason).c_str());
  if (out.empty())
    throw InputError(fmt::format("unknown plugin '{}'; known plugins: {} (searched {})", printable(name),
                                 known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")),
                                 fmt::join(registry.directories(), ":")));
  std::fputs(out.c_str(), stdout);
  return survey.failures.empty() ? exit_success : exit_plugin_error;
}

// Only cfw bench divides its work over MPI ranks: any other command under mpirun -np N would run
// N times over, N processes writing the same outputs. Refused on every rank (docs/bench.md, "MPI").
void refuse_mpi_launch(const std::string& command) {
  const int processes = bench::mpi_processes();
  if (processes > 1)
    throw InputError(fmt::format("cfw {0} was started by mpirun with {1} processes and would run {1} times: only "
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
  throw InputError(fmt::format("unknown command '{}'; commands: {}", command, fmt::join(commands, ", ")));
}

// cfw plot's options: --csv DIR, --output DIR and the figures' format, size and moment.
void add_plot_command_options(CLI::App& command, PlotArguments& plot) {
  command.add_option("--csv", plot.csv_directory,
                     "directory with original.csv and optimized.csv (run) or reactions.csv (analyze)")
      ->required()
      ->check(outputs::non_empty_path());
  command.add_option("--output", plot.output, "directory the figures go to (default: the --csv directory)")
      ->check(outputs::non_empty_path());
  command.add_option("--format", plot.plot.format, "figure format: png, svg or both (default both)");
  command.add_option("--size", plot.plot.size, "figure size WIDTHxHEIGHT in pixels (default 1200x800)");
  command.add_option("--moment", plot.moment, "moment magnitude: full (default) or constraint, as the run's objective")
      ->check(CLI::IsMember({"full", "constraint"}));
}

}  // namespace

Commands add_commands(CLI::App& app, Arguments& arguments) {
  Commands commands{};
  commands.run = app.add_subcommand("run", "optimise the link mass distribution and report original vs optimized");
  add_run_options(*commands.run, arguments.run);

  commands.analyze = app.add_subcommand("analyze", "reactions of the robot as given, no optimisation");
  add_input_options(*commands.analyze, arguments.analyze_input);
  add_plot_options(*commands.analyze, arguments.analyze_plot, kReactionFiguresHelp);

  commands.plot = app.add_subcommand("plot", "re-draw the figures from the CSV files of run/analyze --csv DIR");
  add_plot_command_options(*commands.plot, arguments.plot);

  commands.bench = app.add_subcommand(
      "bench", "solve a set of cases with several solvers: table, JSON, CSV and performance profiles");
  bench::add_options(*commands.bench, arguments.bench);

  commands.plugins = app.add_subcommand("plugins", "list every plugin found, with its options");
  add_plugin_options(*commands.plugins, arguments.plugins.path, arguments.plugins.allow_untrusted);

  commands.describe = app.add_subcommand("describe", "one plugin: kind, version, summary and every option");
  commands.describe->add_option("plugin", arguments.describe_name, "plugin name, e.g. ipopt")->required();
  add_plugin_options(*commands.describe, arguments.plugins.path, arguments.plugins.allow_untrusted);

  commands.help = app.add_subcommand("help", "the help of a command (the same as cfw COMMAND --help)");
  commands.help->add_option("command", arguments.help_topic, "a command, e.g. run");
  return commands;
}

int run_chosen(const CLI::App& app, const Commands& commands, const Arguments& arguments) {
  if (!*commands.bench) refuse_mpi_launch(app.get_subcommands().front()->get_name());
  if (*commands.run) return run_command(arguments.run);
  if (*commands.analyze) return analyze_command(arguments.analyze_input, arguments.analyze_plot);
  if (*commands.plot) return plot_command(arguments.plot);
  if (*commands.plugins) return plugins_command(arguments.plugins);
  if (*commands.describe) return describe_command(arguments.describe_name, arguments.plugins);
  if (*commands.help) return help_command(app, arguments.help_topic);
  if (*commands.bench) return bench::run(arguments.bench);
  return exit_internal_error;  // app.require_subcommand(1): not reached
}

}  // namespace cfw::cli
