// cfw bench's outputs (docs/bench.md, "Outputs"): the table on stdout, the JSON and CSV files, and
// the declaration of every output before any job runs.
#pragma once

#include "bench/jobs.hpp"
#include "bench/plan.hpp"
#include "bench/profiles.hpp"
#include "plot.hpp"

#include <cfw/io.hpp>

#include <optional>
#include <string>
#include <vector>

namespace cfw::bench {

struct RunInfo {
  int ranks = 1, threads = 1;
  double wall_seconds = 0;
};

std::string bench_text(const Plan& plan, const std::vector<JobResult>& results, const Analysis& a);
std::string bench_json(const Plan& plan, const std::vector<JobResult>& results, const Analysis& a, const RunInfo& info);
std::string bench_csv(const Plan& plan, const std::vector<JobResult>& results, const Analysis& a);

// Every output of the bench, and the files that the cases' plugin options name (Ipopt's output_file
// among the solver options), declared and prepared before any job runs.
void prepare_outputs(OutputTransaction& outputs, const Settings& settings, const Plan& plan,
                     const std::optional<plot::Options>& figures, const PluginRegistry& registry);

}  // namespace cfw::bench
