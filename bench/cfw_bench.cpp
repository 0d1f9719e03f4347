// Benchmark of the default job (the paper's PUMA problem): prints medians of repeated runs.
// Not a test: run build/bin/cfw_bench and copy the figures into README.md.
#include <cfw/optimization.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>

using namespace cfw;

namespace {

using Clock = std::chrono::steady_clock;

// Median wall time in seconds of `repeats` calls (each call may loop `inner` times).
double median_seconds(int repeats, int inner, const std::function<void()>& work) {
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < inner; ++i) work();
    times.push_back(std::chrono::duration<double>(Clock::now() - start).count() / inner);
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

volatile double sink = 0;  // keeps the evaluations from being optimised away

struct Prepared {
  Trajectory trajectory;
  std::unique_ptr<Regressor> regressor;
  Parametrisation parametrisation;
  std::shared_ptr<Objective> objective;
};

Prepared prepare(const PluginRegistry& registry, const Robot& robot, Index samples) {
  Prepared p;
  p.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, 3.141592653589793, 10}), samples);
  p.regressor = std::make_unique<Regressor>(robot, p.trajectory);
  p.parametrisation = registry.create_model("sevenpoint", {})->parametrise(robot);
  p.objective = registry.create_objective("rms", {});
  p.objective->prepare(ReactionModel(*p.regressor, p.parametrisation));
  return p;
}

double evaluation_seconds(const Prepared& p) {
  const Vector x = p.parametrisation.start;
  return median_seconds(21, 20000, [&] {
    sink = sink + p.objective->value(x);
    sink = sink + p.objective->gradient(x)[0];
  });
}

}  // namespace

int main() {
  const PluginRegistry registry;
  const Robot robot = default_robot();
  const Trajectory trajectory = default_trajectory(6);
  fmt::print("cfw_bench: PUMA 560, eq. (28), sevenpoint + rms; medians\n\n");

  const double regressor = median_seconds(21, 1, [&] { Regressor r(robot, trajectory); sink = sink + r.row_gram(0, 0)(0, 0); });
  fmt::print("{:<48} {:>10.3f} ms\n", "regressor build, 1001 samples", 1e3 * regressor);

  const double prepare_time = median_seconds(21, 1, [&] { prepare(registry, robot, 1001); });
  fmt::print("{:<48} {:>10.3f} ms\n", "regressor + model + objective prepare, 1001", 1e3 * prepare_time);

  const Prepared p101 = prepare(registry, robot, 101), p1001 = prepare(registry, robot, 1001),
                 p10001 = prepare(registry, robot, 10001);
  const double e101 = evaluation_seconds(p101), e1001 = evaluation_seconds(p1001), e10001 = evaluation_seconds(p10001);
  fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient, 101 samples", 1e6 * e101);
  fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient, 1001 samples", 1e6 * e1001);
  fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient, 10001 samples", 1e6 * e10001);
  fmt::print("{:<48} {:>10.2f}\n", "ratio 10001 / 101 samples", e10001 / e101);

  for (const auto& [solver, options] : std::vector<std::pair<std::string, OptionAssignments>>{
           {"ipopt", {}}, {"nlopt", {{"algorithm", "slsqp"}}}, {"nlopt", {{"algorithm", "auglag"}}}}) {
    OptimizationRequest request{robot, trajectory, "sevenpoint", "rms", solver, {}, {}, options};
    OptimizationResult result;
    const double solve = median_seconds(7, 1, [&] { result = optimize(registry, request); });
    const std::string name = solver + (options.empty() ? "" : " " + options[0].second);
    fmt::print("{:<48} {:>10.3f} ms  (solver only {:.3f} ms, {} iterations, z = {:.6f})\n",
               fmt::format("optimize() end to end, {}", name), 1e3 * solve, 1e3 * result.summary.seconds,
               result.summary.iterations, result.optimized_objective);
  }

  const std::string command = std::string("'") + CFW_CLI + "' run --model sevenpoint --objective rms --solver ipopt > /dev/null";
  const double cli = median_seconds(11, 1, [&] { sink = sink + std::system(command.c_str()); });
  fmt::print("{:<48} {:>10.3f} ms\n", "cfw run (default job, whole process)", 1e3 * cli);
  return 0;
}
