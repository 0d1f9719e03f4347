// Benchmark of the default job (the paper's PUMA problem): prints medians of repeated runs.
// Not a test: run build/bin/cfw_bench and copy the figures into docs/performance.md, with the commit they come from.
//   cfw_bench              the default run (well under a minute): regressor, evaluations, the
//                          reaction pass against KDL, direct evaluation, solves, the whole CLI
//   cfw_bench --scaling    also the scaling sweep: regressor build and evaluation against the
//                          samples (10^2 .. 10^6) and the links (6 .. 60), memory (a few minutes)
#include "composed.hpp"     // test::composed: an objective over the model's variables
#include "random_arms.hpp"  // random_robot, random_states: the arms and states of the sweeps

#include <cfw/optimization.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>

#include <fmt/format.h>

#ifdef CFW_BENCH_KDL
#include "kdl_chain.hpp"

#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntarray.hpp>
#endif

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <stdexcept>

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

// Medians of two pieces of work timed alternately (a, b, a, b, ...): both see the same load.
std::pair<double, double> median_pair(int repeats, int inner, const std::function<void()>& a,
                                      const std::function<void()>& b) {
  std::vector<double> ta, tb;
  for (int r = 0; r < repeats; ++r) {
    ta.push_back(median_seconds(1, inner, a));
    tb.push_back(median_seconds(1, inner, b));
  }
  const auto median = [](std::vector<double>& t) {
    std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
    return t[t.size() / 2];
  };
  return {median(ta), median(tb)};
}

volatile double sink = 0;  // keeps the evaluations from being optimised away

struct Prepared {
  Trajectory trajectory;
  std::unique_ptr<Regressor> regressor;
  Parametrisation parametrisation;
  std::shared_ptr<Objective> objective;
};

Trajectory sweep_trajectory(Index joints, Index samples) {
  return cycloidal_trajectory(std::vector<CycloidalJoint>(joints, {0, std::numbers::pi, 10}), samples);
}

Prepared prepare(const PluginRegistry& registry, const Robot& robot, const Trajectory& trajectory) {
  Prepared p;
  p.trajectory = trajectory;
  p.regressor = std::make_unique<Regressor>(robot, p.trajectory);
  p.parametrisation = registry.create_model("sevenpoint", {})->parametrise(robot);
  p.objective = registry.create_objective("rms", {});
  p.objective = test::composed(p.objective, *p.regressor, p.parametrisation);
  return p;
}
Prepared prepare(const PluginRegistry& registry, const Robot& robot, Index samples) {
  return prepare(registry, robot, sweep_trajectory(robot.joint_count(), samples));
}

// Objective + gradient at the model's start point; `inner` calls per timing.
double evaluation_seconds(const Objective& objective, const Vector& x, int repeats = 21, int inner = 20000) {
  return median_seconds(repeats, inner, [&] {
    sink = sink + objective.value(x);
    sink = sink + objective.gradient(x)[0];
  });
}

// Least-squares slope of log(y) against log(x): the growth exponent.
double fitted_exponent(const std::vector<double>& x, const std::vector<double>& y) {
  const Index n = static_cast<Index>(x.size());
  double mx = 0, my = 0;
  for (Index i = 0; i < n; ++i) mx += std::log(x[i]) / n, my += std::log(y[i]) / n;
  double sxy = 0, sxx = 0;
  for (Index i = 0; i < n; ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

// Heap bytes in use (glibc: small chunks plus mmap'ed large blocks), for the memory a structure
// holds: the difference before and after.
double heap_bytes() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd);
}
double peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);
}
std::string megabytes(double bytes) { return fmt::format("{:.3f}MB", bytes / 1e6); }

// Bytes of every Gram matrix a regressor keeps.
double gram_bytes(const Regressor& regressor) {
  double bytes = 0;
  for (Index j = 0; j < regressor.joint_count(); ++j)
    for (Index r = 0; r < kWrenchRows; ++r) bytes += sizeof(double) * static_cast<double>(regressor.row_gram(j, r).size());
  return bytes;
}

#ifdef CFW_BENCH_KDL
using test::kdl_chain;  // bench/kdl_chain.hpp: from the DH parameters, as crosscheck_kdl builds it
using test::kdl_vector;
#endif

// The reaction pass per sample: cfw's reaction_wrenches (kinematics and every joint's wrench)
// against KDL's ChainIdSolver_RNE (joint torques only), the same random states.
void reaction_pass(const Robot& robot) {
  const Index n = robot.joint_count(), count = 1000;
  // The tests' random states, one column per state (contiguous, so no copies while timing).
  const Trajectory states = test::random_states(n, count, 42);
  const Matrix q = states.q.transpose(), qd = states.qd.transpose(), qdd = states.qdd.transpose();
  const auto cfw_pass = [&] {
    for (Index k = 0; k < count; ++k) sink = sink + reaction_wrenches(robot, q.col(k), qd.col(k), qdd.col(k))[0][0];
  };
#ifdef CFW_BENCH_KDL
  const KDL::Chain chain = kdl_chain(robot);
  KDL::ChainIdSolver_RNE solver(chain, kdl_vector(robot.gravity));
  std::vector<KDL::JntArray> kq, kqd, kqdd;
  for (Index k = 0; k < count; ++k) {
    kq.emplace_back(n), kqd.emplace_back(n), kqdd.emplace_back(n);
    kq.back().data = q.col(k), kqd.back().data = qd.col(k), kqdd.back().data = qdd.col(k);
  }
  KDL::JntArray torques(n);
  const KDL::Wrenches external(chain.getNrOfSegments(), KDL::Wrench::Zero());
  // The two agree (tests/crosscheck_kdl.cpp checks it to 1e-9): the same work is timed.
  double worst = 0;
  for (Index k = 0; k < count; ++k) {
    solver.CartToJnt(kq[k], kqd[k], kqdd[k], external, torques);
    const auto w = reaction_wrenches(robot, q.col(k), qd.col(k), qdd.col(k));
    for (Index i = 0; i < n; ++i)
      worst = std::max(worst, std::abs(drive_effort(robot.links[i].joint, w[i]) - torques(i)) /
                                  std::max(1.0, torques.data.cwiseAbs().maxCoeff()));
  }
  const auto kdl_pass = [&] {
    for (Index k = 0; k < count; ++k) {
      solver.CartToJnt(kq[k], kqd[k], kqdd[k], external, torques);
      sink = sink + torques(0);
    }
  };
  const auto [ours, theirs] = median_pair(51, 5, cfw_pass, kdl_pass);
  fmt::print("{:<48} {:>10.3f} us  (all {} joint wrenches)\n", "reaction pass per sample, cfw reaction_wrenches",
             1e6 * ours / count, n);
  fmt::print("{:<48} {:>10.3f} us  (joint torques only; max torque difference {:.1e})\n",
             "reaction pass per sample, KDL ChainIdSolver_RNE", 1e6 * theirs / count, worst);
  fmt::print("{:<48} {:>10.2f}  ({})\n", "ratio KDL / cfw", theirs / ours, ours < theirs ? "cfw faster" : "KDL faster");
#else
  fmt::print("{:<48} {:>10.3f} us  (KDL not found at build time: no comparison)\n",
             "reaction pass per sample, cfw reaction_wrenches", 1e6 * median_seconds(51, 5, cfw_pass) / count);
#endif
}

// One evaluation of the paper's objective by each path, at the same point.
void direct_evaluation(const PluginRegistry& registry, const Robot& robot, const Trajectory& trajectory) {
  const Prepared p = prepare(registry, robot, trajectory);
  const auto direct = test::composed(registry.create_objective("rms_direct", {}), *p.regressor, p.parametrisation);
  const Vector& x = p.parametrisation.start;
  const double regressor_value = median_seconds(21, 20000, [&] { sink = sink + p.objective->value(x); });
  const double regressor_both = evaluation_seconds(*p.objective, x);
  const double direct_value = median_seconds(11, 1, [&] { sink = sink + direct->value(x); });
  const double direct_both = median_seconds(5, 1, [&] {
    sink = sink + direct->value(x);
    sink = sink + direct->gradient(x)[0];
  });
  const std::string samples = std::to_string(trajectory.sample_count());
  fmt::print("{:<48} {:>10.3f} us\n", "objective, regressor, " + samples + " samples", 1e6 * regressor_value);
  fmt::print("{:<48} {:>10.3f} ms  ({:.0f}x the regressor's)\n", "objective, direct Newton-Euler, " + samples,
             1e3 * direct_value, direct_value / regressor_value);
  const Index parameters = robot.joint_count() * kLinkParameters;  // rms_direct differentiates in phi
  fmt::print("{:<48} {:>10.3f} ms  ({} inertial parameters: {} evaluations; {:.0f}x the regressor's {:.3f} us)\n",
             "objective + FD gradient, direct, " + samples, 1e3 * direct_both, parameters, 2 * parameters + 1,
             direct_both / regressor_both, 1e6 * regressor_both);
  fmt::print("{:<48} {:>10.2e}\n", "|direct - regressor| / regressor, value",
             std::abs(direct->value(x) - p.objective->value(x)) / p.objective->value(x));
}

// --- the scaling sweep (--scaling) -------------------------------------------------------------

void scaling_samples(const PluginRegistry& registry, const Robot& robot) {
  fmt::print("\nscaling with the samples: PUMA 560, eq. (28) resampled, sevenpoint + rms; medians\n");
  fmt::print("{:>9} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}\n", "samples", "regressor", "obj + grad",
             "direct obj", "trajectory", "regressor", "its Gram", "objective", "peak RSS");
  fmt::print("{:>9} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}\n", "", "build (ms)", "(us)", "(ms)", "heap",
             "heap", "matrices", "heap held", "so far");
  std::vector<double> sizes, builds, evaluations, directs;
  const Parametrisation parametrisation = registry.create_model("sevenpoint", {})->parametrise(robot);
  sink = sink + static_cast<double>(registry.create_objective("rms", {}) != nullptr);  // the plugin loaded once
  for (const Index samples : {100, 1000, 10000, 100000, 1000000}) {
    const double before = heap_bytes();
    Trajectory trajectory = sweep_trajectory(6, samples);
    const double trajectory_heap = heap_bytes() - before;
    const int repeats = samples <= 10000 ? 11 : samples <= 100000 ? 5 : 3;
    const double build = median_seconds(repeats, 1, [&] {
      const Regressor r(robot, trajectory);
      sink = sink + r.row_gram(0, 0)(0, 0);
    });
    const double regressor_before = heap_bytes();
    auto regressor = std::make_unique<Regressor>(robot, trajectory);
    const double regressor_heap = heap_bytes() - regressor_before;  // its Gram matrices and its trajectory copy
    double direct_value = 0;
    {
      const auto direct = test::composed(registry.create_objective("rms_direct", {}), *regressor, parametrisation);
      direct_value = median_seconds(samples <= 100000 ? 5 : 3, 1, [&] { sink = sink + direct->value(parametrisation.start); });
    }
    const double grams = gram_bytes(*regressor);
    std::shared_ptr<Objective> objective = registry.create_objective("rms", {});
    objective = test::composed(objective, *regressor, parametrisation);
    // What the prepared objective keeps once the regressor and the trajectory are gone.
    regressor.reset();
    trajectory = {};
    const double held = heap_bytes() - before;
    const double evaluation = evaluation_seconds(*objective, parametrisation.start, 11, 20000);
    fmt::print("{:>9} {:>12.3f} {:>12.3f} {:>12.3f} {:>12} {:>12} {:>12} {:>12} {:>12}\n", samples, 1e3 * build,
               1e6 * evaluation, 1e3 * direct_value, megabytes(trajectory_heap), megabytes(regressor_heap),
               megabytes(grams), megabytes(held), megabytes(peak_rss_bytes()));
    std::fflush(stdout);
    sizes.push_back(static_cast<double>(samples));
    builds.push_back(build);
    evaluations.push_back(evaluation);
    directs.push_back(direct_value);
  }
  const auto tail = [](const std::vector<double>& v) { return std::vector<double>(v.begin() + 2, v.end()); };
  fmt::print("fitted exponent t ~ N^k: regressor build k = {:.3f} (10^2..10^6), {:.3f} (10^4..10^6); "
             "objective + gradient k = {:.3f}; direct objective k = {:.3f}\n",
             fitted_exponent(sizes, builds), fitted_exponent(tail(sizes), tail(builds)),
             fitted_exponent(sizes, evaluations), fitted_exponent(sizes, directs));
  fmt::print("ratio 10^6 / 10^2 samples: regressor build {:.0f}x, objective + gradient {:.2f}x\n",
             builds.back() / builds.front(), evaluations.back() / evaluations.front());
}

void scaling_links(const PluginRegistry& registry) {
  const Index samples = 201;
  fmt::print("\nscaling with the links: random arms (bench/random_arms.hpp random_robot, every third joint prismatic), "
             "{} samples, sevenpoint + rms; medians\n", samples);
  fmt::print("{:>6} {:>10} {:>14} {:>14} {:>16} {:>14} {:>14}\n", "links", "variables", "regressor", "objective",
             "obj + grad", "Gram matrices", "objective");
  fmt::print("{:>6} {:>10} {:>14} {:>14} {:>16} {:>14} {:>14}\n", "", "", "build (ms)", "prepare (ms)", "(us)",
             "(regressor)", "heap held");
  std::vector<double> links, builds, prepares, evaluations;
  for (const Index n : {6, 12, 24, 36, 48, 60}) {
    const Robot robot = test::random_robot(n, 1000 + static_cast<unsigned>(n), true);
    const Trajectory trajectory = sweep_trajectory(n, samples);
    const int repeats = n <= 24 ? 5 : 3;
    const double build = median_seconds(repeats, 1, [&] {
      const Regressor r(robot, trajectory);
      sink = sink + r.row_gram(0, 0)(0, 0);
    });
    const Regressor regressor(robot, trajectory);
    const Parametrisation parametrisation = registry.create_model("sevenpoint", {})->parametrise(robot);
    std::shared_ptr<Objective> objective;
    double held = 0;
    const double prepare_time = median_seconds(n <= 24 ? 5 : 1, 1, [&] {
      objective.reset();
      const double before = heap_bytes();
      objective = test::composed(registry.create_objective("rms", {}), regressor, parametrisation);
      held = heap_bytes() - before;
    });
    const int inner = static_cast<int>(std::max<Index>(20, 200000 / (n * n * n / 6 + 1)));
    const double evaluation = evaluation_seconds(*objective, parametrisation.start, 11, inner);
    fmt::print("{:>6} {:>10} {:>14.3f} {:>14.3f} {:>16.3f} {:>14} {:>14}\n", n, parametrisation.variable_count(),
               1e3 * build, 1e3 * prepare_time, 1e6 * evaluation, megabytes(gram_bytes(regressor)), megabytes(held));
    std::fflush(stdout);
    links.push_back(static_cast<double>(n));
    builds.push_back(build);
    prepares.push_back(prepare_time);
    evaluations.push_back(evaluation);
  }
  const auto from12 = [](const std::vector<double>& v) { return std::vector<double>(v.begin() + 1, v.end()); };
  fmt::print("fitted exponent t ~ n^k (12..60 links): regressor build k = {:.2f}, objective prepare k = {:.2f}, "
             "objective + gradient k = {:.2f}\n",
             fitted_exponent(from12(links), from12(builds)), fitted_exponent(from12(links), from12(prepares)),
             fitted_exponent(from12(links), from12(evaluations)));
}

// --- the 10^5-variable case (--large) ------------------------------------------------------------

// A cloud of `per_link` non-negative point masses per link on the PUMA (a 26^3 grid over the box
// of the link's puma560_grid.yaml points, cut to `per_link`), the paper's trajectory and rms:
// bounded variables, so nothing is reduced and Ipopt takes the lifted form.
void large_model(const PluginRegistry& registry, Index per_link, const std::string& working_set) {
  const Robot robot = default_robot();
  const Trajectory trajectory = default_trajectory(6);
  const std::string grid = std::string(CFW_SOURCE_DIR) + "/plugins/models/cloud/puma560_grid.yaml";
  const auto grid_model = registry.create_model("cloud", {{"points", grid}});
  const Parametrisation grid_p = grid_model->parametrise(robot);
  std::string text = "links:\n";
  for (Index link = 0; link < robot.joint_count(); ++link) {
    Vector3 low = Vector3::Constant(1e300), high = Vector3::Constant(-1e300);
    for (const PointMass& m : grid_model->point_masses(grid_p.start, link)) {
      low = low.cwiseMin(m.position);
      high = high.cwiseMax(m.position);
    }
    text += "  - points: [";
    for (Index k = 0; k < per_link; ++k) {
      const Vector3 t(static_cast<double>(k % 26) / 25, static_cast<double>(k / 26 % 26) / 25, static_cast<double>(k / 676) / 25);
      const Vector3 p = low + t.cwiseProduct(high - low);
      text += fmt::format("{}[{:.6f}, {:.6f}, {:.6f}]", k ? ", " : "", p.x(), p.y(), p.z());
    }
    text += "]\n";
  }
  std::string dir_template = (std::filesystem::temp_directory_path() / "cfw_bench_large_XXXXXX").string();
  if (::mkdtemp(dir_template.data()) == nullptr) throw std::runtime_error("cannot create a temporary directory");
  const std::filesystem::path dir = dir_template;
  std::ofstream(dir / "points.yaml") << text;
  const OptionAssignments model{{"points", (dir / "points.yaml").string()}, {"nonnegative", "true"}};

  fmt::print("\n10^5 variables: cloud of {} non-negative points per link ({} variables), rms, ipopt (lifted, "
             "working_set={})\n", per_link, per_link * robot.joint_count(), working_set);
  // Objective + gradient over the model's variables, composed as optimize() does.
  {
    const auto model_plugin = registry.create_model("cloud", model);
    const Parametrisation p = model_plugin->parametrise(robot);
    const Regressor regressor(robot, trajectory);
    const auto objective = test::composed(registry.create_objective("rms", {}), regressor, p);
    const auto& composed = dynamic_cast<const ComposedObjective&>(*objective);
    const Vector v = composed.lift(p.start);
    const double lifted = median_seconds(11, 2000, [&] {
      sink = sink + composed.inner().value(v);
      sink = sink + composed.lifted_gradient(v)[0];
    });
    fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient over phi (what ipopt calls)", 1e6 * lifted);
    // As a solver calls it: the value, then the gradient, at a new point each time (the kernel
    // keeps the last point's phi, so one point again and again would skip the map product).
    const Vector moved = 1.001 * p.start;
    bool at_start = false;
    const double composed_both = median_seconds(11, 20, [&] {
      at_start = !at_start;
      const Vector& x = at_start ? p.start : moved;
      sink = sink + objective->value(x);
      sink = sink + objective->gradient(x)[0];
    });
    fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient over x (composed)", 1e6 * composed_both);
    fmt::print("{:<48} {:>10}\n", "map non-zeros", p.map.nonZeros());
  }
  const auto started = std::chrono::steady_clock::now();
  const OptimizationRequest request{robot, trajectory, "cloud", "rms", "ipopt", model, {}, {{"working_set", working_set}}};
  const OptimizationResult r = optimize(registry, request);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  fmt::print("{:<48} {:>10.3f} s\n", "prepare (regressor, model, objective, start)", r.setup_seconds);
  fmt::print("{:<48} {:>10.3f} s  ({} iterations, {})\n", "ipopt solve", r.summary.seconds, r.summary.iterations,
             to_string(r.summary.status));
  fmt::print("{:<48} {:>10.3f} s\n", "optimize() in all", total);
  fmt::print("{:<48} {}\n", "solver's message", r.summary.message);
  fmt::print("{:<48} {:>10.6f}  ({})\n", "objective", r.optimized_objective, r.certificate.describe());
  fmt::print("{:<48} {:>10.1e}\n", "certificate gap", r.certificate.gap);
  fmt::print("{:<48} {:>10}\n", "peak RSS of the process", megabytes(peak_rss_bytes()));
  std::filesystem::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  bool scaling = false;
  Index large = 0;
  std::string working_set = "auto";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scaling") == 0) {
      scaling = true;
    } else if (std::strcmp(argv[i], "--large") == 0) {
      large = 16700;
      // ipopt's working_set for the solve: auto (the default) or off, to compare.
      if (i + 1 < argc && (std::strcmp(argv[i + 1], "auto") == 0 || std::strcmp(argv[i + 1], "off") == 0))
        working_set = argv[++i];
    } else {
      fmt::print(stderr, "usage: cfw_bench [--scaling | --large [auto|off]]\n");
      return 2;
    }
  }
  if (large > 0) {
    large_model(PluginRegistry(), large, working_set);  // alone: its peak RSS is its own
    return 0;
  }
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
  const Vector& start = p101.parametrisation.start;
  const double e101 = evaluation_seconds(*p101.objective, start), e1001 = evaluation_seconds(*p1001.objective, start),
               e10001 = evaluation_seconds(*p10001.objective, start);
  fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient, 101 samples", 1e6 * e101);
  fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient, 1001 samples", 1e6 * e1001);
  fmt::print("{:<48} {:>10.3f} us\n", "objective + gradient, 10001 samples", 1e6 * e10001);
  fmt::print("{:<48} {:>10.2f}\n", "ratio 10001 / 101 samples", e10001 / e101);

  reaction_pass(robot);
  direct_evaluation(registry, robot, trajectory);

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

  if (scaling) {
    scaling_samples(registry, robot);
    scaling_links(registry);
  }
  return 0;
}
