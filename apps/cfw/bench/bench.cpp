#include "bench/bench.hpp"

#include "bench/cluster.hpp"
#include "bench/jobs.hpp"
#include "bench/plan.hpp"
#include "bench/profiles.hpp"
#include "bench/results.hpp"
#include "exit_codes.hpp"
#include "number_checks.hpp"
#include "outputs.hpp"
#include "plot.hpp"
#include "plugin_options.hpp"

#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/registry.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <thread>

namespace cfw::bench {

using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Phase 1, on every rank: read and check everything (and, on rank 0, the outputs' places); the
// failure, if any, for agree().
std::exception_ptr prepare(const Settings& settings, const PluginRegistry& registry, bool root, Plan& plan,
                           std::optional<plot::Options>& figures, OutputTransaction& outputs) {
  try {
    if (root) figures = cli::requested_figures(settings.plot);
    plan = read_plan(settings, registry);
    if (figures) plot::find_gnuplot();  // before any computation, as run --plot
    if (root) prepare_outputs(outputs, settings, plan, figures, registry);
  } catch (...) {
    return std::current_exception();
  }
  return nullptr;
}

// Worker threads per rank: --jobs, else the cores divided among the node's ranks.
int thread_count(const Settings& settings, const Cluster& cluster) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return settings.jobs > 0 ? settings.jobs : std::max(1, hardware / std::max(1, cluster.node_size()));
}

// Phase 2: this rank's jobs (round-robin over the ranks) on its threads, as the wire text that
// rank 0 gathers.
std::string run_share(const Plan& plan, const Cluster& cluster, int threads, const PluginRegistry& registry,
                      bool progress_wanted) {
  std::vector<std::size_t> mine;
  for (std::size_t j = static_cast<std::size_t>(cluster.rank()); j < plan.jobs.size();
       j += static_cast<std::size_t>(cluster.size()))
    mine.push_back(j);
  Progress progress(progress_wanted, mine.size());
  json local = json::array();
  for (auto& [index, result] : run_jobs(plan, mine, threads, registry, progress))
    local.push_back({{"job", index}, {"result", to_wire(result)}});
  return local.dump();
}

// Every job's result in job order from the ranks' wire texts; the first failed job in job order
// is the run's error (thrown as its exit code's type).
std::vector<JobResult> collect_results(const Plan& plan, const std::vector<std::string>& gathered) {
  std::vector<std::optional<JobResult>> collected(plan.jobs.size());
  for (const std::string& part : gathered)
    for (const json& entry : json::parse(part))
      collected.at(entry.at("job").get<std::size_t>()) = from_wire(entry.at("result"));
  for (const auto& result : collected)
    if (result && result->error_code != 0) cli::throw_for_code(result->error_code, result->error);
  std::vector<JobResult> results;
  for (auto& result : collected) {
    if (!result) throw Error("cfw bench: a job's result is missing");
    results.push_back(std::move(*result));
  }
  return results;
}

// Phase 3, on rank 0: the analysis, the figures (rendered before any output is written), the
// outputs and the report.
void finish(const Settings& settings, const Plan& plan, const std::vector<std::string>& gathered,
            const std::optional<plot::Options>& figure_options, OutputTransaction& outputs, const RunInfo& run,
            Clock::time_point start) {
  const std::vector<JobResult> results = collect_results(plan, gathered);
  const Analysis analysis = analyse(plan, results);
  RunInfo info = run;
  info.wall_seconds = seconds_since(start);
  std::optional<plot::Figures> figures;
  if (figure_options) figures.emplace(profile_drawing(plan, analysis), *figure_options);
  std::string report = bench_text(plan, results, analysis);
  if (figures) report += "\n" + figures->summary();
  for (const std::string* path : {&settings.output, &settings.csv})
    if (!path->empty()) report += fmt::format("wrote       {}\n", *path);
  report += fmt::format("ran {} jobs on {} rank{} x {} thread{} in {:.2f} s\n", plan.jobs.size(), run.ranks,
                        run.ranks == 1 ? "" : "s", run.threads, run.threads == 1 ? "" : "s", seconds_since(start));
  outputs::write_then_report(
      outputs,
      [&] {
        if (!settings.output.empty()) outputs.write(settings.output, bench_json(plan, results, analysis, info));
        if (!settings.csv.empty()) outputs.write(settings.csv, bench_csv(plan, results, analysis));
        if (figures) figures->write_to(outputs);
      },
      report);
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
  cli::add_plot_options(command, settings.plot,
                        "draw the performance profiles (time, evaluations) with gnuplot into this directory");
  cli::add_plugin_options(command, settings.plugin_path, settings.allow_untrusted_plugins);
}

void check_case_file(const Settings& settings, const PluginRegistry& registry) { read_plan(settings, registry); }

int mpi_processes() { return launcher_size(); }

int run(const Settings& settings) {
  const auto start = Clock::now();
  Cluster cluster;
  const bool root = cluster.rank() == 0;
  const PluginRegistry registry(settings.plugin_path, {settings.allow_untrusted_plugins});

  Plan plan;
  std::optional<plot::Options> figures;
  OutputTransaction outputs;  // rank 0's
  if (const int code = agree(cluster, prepare(settings, registry, root, plan, figures, outputs))) return code;
  if (const int code = agree(cluster, same_inputs_as_root(cluster, plan, registry))) return code;

  const int threads = thread_count(settings, cluster);
  const std::vector<std::string> gathered =
      cluster.gather(run_share(plan, cluster, threads, registry, root && !settings.quiet));

  std::exception_ptr outcome;
  if (root) {
    try {
      finish(settings, plan, gathered, figures, outputs, {cluster.size(), threads, 0}, start);
    } catch (...) {
      outcome = std::current_exception();
    }
  }
  const int code = cluster.broadcast(outcome ? cli::exit_code(outcome) : cli::exit_success);
  if (outcome) std::rethrow_exception(outcome);
  return code;
}

}  // namespace cfw::bench
