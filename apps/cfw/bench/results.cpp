#include "bench/results.hpp"

#include "outputs.hpp"
#include "summary_json.hpp"

#include <cfw/plugin.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace cfw::bench {

using nlohmann::json;

namespace {

std::string format_gap(double gap) { return gap == 0 ? "0" : fmt::format("{:.2e}", gap); }
std::string milliseconds(double seconds) { return fmt::format("{:.3f}", 1e3 * seconds); }

json ratio_json(double ratio) { return std::isfinite(ratio) ? json(ratio) : json(nullptr); }

json timing_json(const Timing& t) {
  return {{"median", t.median}, {"min", t.min}, {"max", t.max}, {"q1", t.q1}, {"q3", t.q3}, {"all", t.all}};
}

std::string number(double value) { return fmt::format("{:.17g}", value); }

}  // namespace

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
                     {"model", {{"name", k.model}, {"options", report::options_json(k.request.model_options)}}},
                     {"objective", {{"name", k.objective}, {"options", report::options_json(k.request.objective_options)}}},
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
    json row = report::solve_json(r.summary);
    row.update({{"case", plan.cases[job.case_index].name},
                {"solver", plan.solvers[job.solver_index].spec},
                {"plugin", plan.solvers[job.solver_index].plugin},
                {"options", report::options_json(job.solver_options)},
                {"converged", r.converged()},
                {"solved", o.solved},
                {"objective", r.objective},
                {"gap", o.gap},
                {"repeatable", r.repeatable},
                {"seconds", timing_json(o.seconds)},
                {"setup_seconds", timing_json(o.setup_seconds)},
                {"ratio", {{"time", ratio_json(o.ratio_time)}, {"evaluations", ratio_json(o.ratio_evaluations)}}}});
    rows.push_back(row);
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
    const SolverSummary& s = r.summary;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", plan.cases[job.case_index].name,
                       plan.solvers[job.solver_index].spec, to_string(s.status), r.converged(), o.solved,
                       number(r.objective), number(o.gap), number(r.original_objective),
                       number(s.constraint_violation), s.iterations, s.evaluations.objective, s.evaluations.gradient,
                       s.evaluations.hessian, number(o.seconds.median), number(o.seconds.min), number(o.seconds.max),
                       number(o.seconds.q1), number(o.seconds.q3), number(o.setup_seconds.median),
                       ratio(o.ratio_time), ratio(o.ratio_evaluations));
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
                       to_string(r.summary.status), r.objective, format_gap(o.gap), o.solved ? "yes" : "no",
                       r.summary.iterations, r.summary.evaluations.objective, milliseconds(o.seconds.median),
                       milliseconds(o.seconds.min), milliseconds(o.seconds.max),
                       r.repeatable ? "" : "  (repetitions differ)");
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

}  // namespace cfw::bench
