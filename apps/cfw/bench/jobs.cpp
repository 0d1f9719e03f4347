#include "bench/jobs.hpp"

#include "exit_codes.hpp"

#include <cfw/boundary.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <optional>
#include <set>
#include <thread>

namespace cfw::bench {

using nlohmann::json;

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
        out.summary = s;
        out.original_objective = result.original_objective;
        out.objective = result.optimized_objective;
        out.variables = result.variable_count;
      } else if (result.optimized_objective != out.objective || s.status != out.summary.status ||
                 s.evaluations.objective != out.summary.evaluations.objective) {
        out.repeatable = false;
      }
      out.seconds.push_back(s.seconds);
      out.setup_seconds.push_back(result.setup_seconds);
    }
  } catch (...) {
    const std::exception_ptr error = std::current_exception();
    out.error_code = cli::exit_code(error);
    out.error = fmt::format("{} ({}), solver {}: {}", c.where, c.name, solver.spec, cli::error_message(error));
  }
  return out;
}

namespace {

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

}  // namespace

json to_wire(const JobResult& r) {
  const SolverSummary& s = r.summary;
  return {{"error_code", r.error_code},
          {"error", r.error},
          {"status", static_cast<int>(s.status)},  // ranks run one build: the enum's value is the same
          {"backend_status", s.backend_status},
          {"message", s.message},
          {"repeatable", r.repeatable},
          {"original_objective", bits(r.original_objective)},
          {"objective", bits(r.objective)},
          {"constraint_violation", bits(s.constraint_violation)},
          {"iterations", s.iterations},
          {"evaluations",
           {s.evaluations.objective, s.evaluations.gradient, s.evaluations.hessian, s.evaluations.constraints,
            s.evaluations.jacobian}},
          {"variables", r.variables},
          {"seconds", bits(r.seconds)},
          {"setup_seconds", bits(r.setup_seconds)}};
}

JobResult from_wire(const json& j) {
  JobResult r;
  SolverSummary& s = r.summary;
  r.error_code = j.at("error_code").get<int>();
  r.error = j.at("error").get<std::string>();
  s.status = static_cast<SolverStatus>(j.at("status").get<int>());
  s.backend_status = j.at("backend_status").get<std::string>();
  s.message = j.at("message").get<std::string>();
  r.repeatable = j.at("repeatable").get<bool>();
  r.original_objective = from_bits(j.at("original_objective").get<std::uint64_t>());
  r.objective = from_bits(j.at("objective").get<std::uint64_t>());
  s.constraint_violation = from_bits(j.at("constraint_violation").get<std::uint64_t>());
  s.iterations = j.at("iterations").get<long>();
  const auto& e = j.at("evaluations");
  s.evaluations = {e[0].get<long>(), e[1].get<long>(), e[2].get<long>(), e[3].get<long>(), e[4].get<long>()};
  r.variables = j.at("variables").get<Index>();
  r.seconds = from_bits(j.at("seconds"));
  r.setup_seconds = from_bits(j.at("setup_seconds"));
  return r;
}

Progress::Progress(bool wanted, std::size_t total) : line_(wanted), total_(total) {
  line_.draw(fmt::format("cfw bench: 0/{} done", total_));
}

void Progress::done(const std::string& what) {
  if (!line_.shown()) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  line_.draw(fmt::format("cfw bench: {}/{} done, last {}", done_, total_, what));
}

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

}  // namespace cfw::bench
