// Running cfw bench's jobs: each job's solves (repeated for timing) on a pool of threads that
// keeps solvers which must not overlap apart, and a job's result in the form it travels between
// MPI ranks.
#pragma once

#include "bench/plan.hpp"
#include "progress.hpp"

#include <cfw/solver.hpp>

#include <nlohmann/json.hpp>

#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace cfw::bench {

struct JobResult {
  int error_code = 0;  // a set-up failure (exit code), with its message
  std::string error;
  SolverSummary summary;  // of the first repetition, without x and history
  bool repeatable = true;
  double original_objective = 0, objective = 0;
  Index variables = 0;
  std::vector<double> seconds, setup_seconds;  // per repetition

  bool converged() const { return is_success(summary.status); }
};

// The job's solves: plan.repetitions of them, the first one's outcome kept, the others compared
// with it. A set-up failure is caught into error_code and error, naming the case and solver.
JobResult run_job(const Plan& plan, const Job& job, const PluginRegistry& registry);

// A job's result as it travels between ranks: doubles as their bit patterns, so that rank 0 sees
// exactly what the rank computed (NaN and infinity included).
nlohmann::json to_wire(const JobResult& result);
JobResult from_wire(const nlohmann::json& wire);

// "cfw bench: 3/40 done, last case solver" on the progress line, redrawn as jobs finish.
class Progress {
 public:
  Progress(bool wanted, std::size_t total);
  void done(const std::string& what);

 private:
  ProgressLine line_;
  std::size_t total_, done_ = 0;
  std::mutex mutex_;
};

// Runs `indices` of plan.jobs on `threads` threads, each taking the first job not yet started
// whose solver may run beside the running ones. After a job fails to set up, only jobs before it
// are started, so the first failure in job order is always found, whatever the threads' timing.
std::map<std::size_t, JobResult> run_jobs(const Plan& plan, const std::vector<std::size_t>& indices, int threads,
                                          const PluginRegistry& registry, Progress& progress);

}  // namespace cfw::bench
