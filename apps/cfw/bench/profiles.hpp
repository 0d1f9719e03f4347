// cfw bench's analysis: per case the best objective, per job the gap, whether it counts as
// solved, its timings, and the Dolan-More performance profiles over solve time and evaluations.
#pragma once

#include "bench/jobs.hpp"
#include "bench/plan.hpp"
#include "plot.hpp"

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace cfw::bench {

inline const std::vector<std::string> kProfileFigures = {"profile_time", "profile_evaluations"};

struct Timing {
  std::vector<double> all;  // one per repetition, in order
  double median = 0, min = 0, max = 0, q1 = 0, q3 = 0;
};

// Quartiles by linear interpolation between order statistics.
Timing timing(std::vector<double> all);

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

// (value - best) / |best|, or value - best when best is 0.
double relative_gap(double value, double best);

Analysis analyse(const Plan& plan, const std::vector<JobResult>& results);

// rho_s(tau) as its breakpoints: (1, rho(1)), then (r, rho(r)) at each larger ratio r reached.
std::vector<std::pair<double, double>> profile(const Plan& plan, const Analysis& a, std::size_t solver, bool time);
// rho(tau) read off the breakpoints.
double rho_at(const std::vector<std::pair<double, double>>& points, double tau);

// The two performance-profile figures: step functions rho_s(tau) on a log2 tau axis.
plot::Drawing profile_drawing(const Plan& plan, const Analysis& a);

}  // namespace cfw::bench
