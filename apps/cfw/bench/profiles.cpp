#include "bench/profiles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

namespace cfw::bench {

Timing timing(std::vector<double> all) {
  Timing t;
  t.all = all;
  std::sort(all.begin(), all.end());
  const auto quantile = [&](double p) {
    const double h = p * static_cast<double>(all.size() - 1);
    const std::size_t low = static_cast<std::size_t>(std::floor(h));
    const std::size_t high = std::min(low + 1, all.size() - 1);
    return all[low] + (h - static_cast<double>(low)) * (all[high] - all[low]);
  };
  t.min = all.front();
  t.max = all.back();
  t.median = quantile(0.5);
  t.q1 = quantile(0.25);
  t.q3 = quantile(0.75);
  return t;
}

double relative_gap(double value, double best) { return best != 0 ? (value - best) / std::abs(best) : value - best; }

Analysis analyse(const Plan& plan, const std::vector<JobResult>& results) {
  Analysis a;
  a.outcomes.resize(results.size());
  const std::size_t S = plan.solvers.size();
  for (std::size_t c = 0; c < plan.cases.size(); ++c) {
    CaseSummary summary;
    // The best objective over feasible results (over all when none is feasible).
    for (const bool feasible_only : {true, false}) {
      bool found = false;
      for (std::size_t v = 0; v < S; ++v) {
        const JobResult& r = results[c * S + v];
        const bool feasible = r.summary.constraint_violation <= kFeasibility;
        if (!std::isfinite(r.objective) || (feasible_only && !feasible)) continue;
        if (!found || r.objective < summary.best) {
          summary.best = r.objective;
          summary.best_solver = plan.solvers[v].spec;
        }
        found = true;
      }
      summary.any_feasible = feasible_only && found;
      if (found) break;
    }
    double fastest = std::numeric_limits<double>::infinity(), fewest = fastest;
    for (std::size_t v = 0; v < S; ++v) {
      const JobResult& r = results[c * S + v];
      Outcome& o = a.outcomes[c * S + v];
      o.seconds = timing(r.seconds);
      o.setup_seconds = timing(r.setup_seconds);
      o.gap = relative_gap(r.objective, summary.best);
      o.solved = r.converged() && std::isfinite(r.objective) && r.summary.constraint_violation <= kFeasibility &&
                 o.gap <= plan.tolerance;
      if (o.solved) {
        fastest = std::min(fastest, std::max(o.seconds.median, 1e-9));
        fewest = std::min(fewest, std::max<double>(static_cast<double>(r.summary.evaluations.objective), 1));
      }
    }
    for (std::size_t v = 0; v < S; ++v) {
      Outcome& o = a.outcomes[c * S + v];
      if (!o.solved) continue;
      o.ratio_time = std::max(o.seconds.median, 1e-9) / fastest;
      o.ratio_evaluations =
          std::max<double>(static_cast<double>(results[c * S + v].summary.evaluations.objective), 1) / fewest;
    }
    a.cases.push_back(summary);
  }
  return a;
}

std::vector<std::pair<double, double>> profile(const Plan& plan, const Analysis& a, std::size_t solver, bool time) {
  std::vector<double> ratios;
  const std::size_t S = plan.solvers.size(), P = plan.cases.size();
  for (std::size_t c = 0; c < P; ++c) {
    const Outcome& o = a.outcomes[c * S + solver];
    const double r = time ? o.ratio_time : o.ratio_evaluations;
    if (std::isfinite(r)) ratios.push_back(r);
  }
  std::sort(ratios.begin(), ratios.end());
  std::vector<std::pair<double, double>> points;
  const auto rho = [&](double tau) {
    return static_cast<double>(std::upper_bound(ratios.begin(), ratios.end(), tau) - ratios.begin()) /
           static_cast<double>(P);
  };
  points.emplace_back(1.0, rho(1.0));
  for (const double r : ratios)
    if (r > points.back().first) points.emplace_back(r, rho(r));
  return points;
}

double rho_at(const std::vector<std::pair<double, double>>& points, double tau) {
  double value = 0;
  for (const auto& [x, y] : points)
    if (x <= tau) value = y;
  return value;
}

plot::Drawing profile_drawing(const Plan& plan, const Analysis& a) {
  static const char* const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                        "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  const std::size_t S = plan.solvers.size();
  plot::Drawing drawing;
  for (const bool time : {true, false}) {
    std::vector<std::vector<std::pair<double, double>>> curves;
    double largest = 2;
    for (std::size_t v = 0; v < S; ++v) {
      curves.push_back(profile(plan, a, v, time));
      largest = std::max(largest, curves.back().back().first);
    }
    const double right = std::pow(2.0, std::ceil(std::log2(largest * 1.25)));
    std::string data;
    for (std::size_t v = 0; v < S; ++v) {
      data += fmt::format("# {}\n", plan.solvers[v].spec);
      for (const auto& [tau, rho] : curves[v]) data += fmt::format("{:.17g} {:.17g}\n", tau, rho);
      data += fmt::format("{:.17g} {:.17g}\n\n\n", right, curves[v].back().second);
    }
    const std::string name = kProfileFigures[time ? 0 : 1];
    drawing.files.emplace_back(name + ".dat", data);
    std::string commands = fmt::format(
        "set title {}\nset xlabel {}\nset ylabel {}\nset logscale x 2\nset xrange [1:{:.17g}]\nset yrange "
        "[0:1.05]\nset grid\nset key outside right top vertical\nplot ",
        plot::quote(fmt::format("Performance profile over {} ({} cases; failed: not converged, infeasible or "
                                  "gap > {:g})",
                                  time ? "median solve time" : "objective evaluations", plan.cases.size(),
                                  plan.tolerance)),
        plot::quote(time ? "tau (solve time / best solve time on the case)"
                           : "tau (evaluations / fewest evaluations on the case)"),
        plot::quote("rho(tau): share of cases within tau of the best"), right);
    for (std::size_t v = 0; v < S; ++v)
      commands += fmt::format("{}'{}.dat' index {} using 1:2 with steps lw 2 dt {} lc rgb '{}' title {}",
                              v ? ", " : "", name, v, v / std::size(colours) + 1, colours[v % std::size(colours)],
                              plot::quote(plan.solvers[v].spec));
    drawing.figures.emplace_back(name, commands + "\n");
  }
  return drawing;
}

}  // namespace cfw::bench
