// Misbehaving plugins (fixtures/faults.hpp): every fault is caught at the kernel's boundary and
// named (plugin, file, call, entry), with its exit code and no output; and the time limit.
#include "support.hpp"

#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/problem.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <ctime>
#include <limits>
#include <regex>
#include <thread>

using namespace cfw;
namespace fs = std::filesystem;

namespace {

const std::string kFixtures = std::string(CFW_FIXTURE_DIR) + "/faults";
// The plugin label of a fixture: "model faulty (<dir>/cfw_model_faulty.so)".
std::string fixture(const std::string& kind) { return kind + " faulty (" + kFixtures + "/cfw_" + kind + "_faulty.so)"; }
const std::string kModel = fixture("model");
const std::string kObjective = fixture("objective");
const std::string kSolver = fixture("solver");

std::string in_quotes(const fs::path& path) { return std::string("'").append(path.string()).append("'"); }

struct Outcome {
  test::CommandResult result;
  double seconds = 0;
};

// `cfw run` with the fixtures found first and every output asked for; checks the exit code, the
// message and that nothing was written.
Outcome run_faulty(const std::string& arguments, int exit_code, const std::string& message) {
  const fs::path dir = test::fresh_directory("faults");
  const auto start = std::chrono::steady_clock::now();
  Outcome o;
  o.result = test::run_cli("run --plugin-path " + in_quotes(kFixtures) + " " + arguments + " --output " +
                           in_quotes(dir / "result.json") + " --urdf-out " + in_quotes(dir / "design.urdf") + " --csv " +
                           in_quotes(dir / "csv"));
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO(arguments << "\n" << o.result.output);
  CHECK(o.result.exit_code == exit_code);
  CHECK(o.result.output.find(message) != std::string::npos);
  CHECK(o.result.output.find("internal error") == std::string::npos);
  CHECK_FALSE(fs::exists(dir / "result.json"));
  CHECK_FALSE(fs::exists(dir / "design.urdf"));
  CHECK_FALSE(fs::exists(dir / "csv" / "original.csv"));
  fs::remove_all(dir);
  return o;
}

// The objective printed after "best point found (objective ...)".
double best_objective(const std::string& output) {
  std::smatch match;
  REQUIRE(std::regex_search(output, match, std::regex(R"(best point found \(objective ([-0-9.e+]+)\))")));
  return std::stod(match[1]);
}

struct Case {
  std::string arguments, message;
};

}  // namespace

TEST_CASE("faults: a model that throws, or returns NaN, inf or the wrong size, is named with the call (exit 3)") {
  const std::string run = "--objective rms --solver ipopt --model faulty ";
  const std::vector<Case> cases = {
      {"--model-opt fault=throw", kModel + ": parametrise threw std::runtime_error: fixture fault in parametrise"},
      {"--model-opt fault=throw_other", kModel + ": parametrise threw an exception not derived from std::exception"},
      {"--model-opt fault=nan", kModel + ": parametrise returned NaN in the start point at entry (2, 0)"},
      {"--model-opt fault=inf", kModel + ": parametrise returned inf in the start point at entry (2, 0)"},
      {"--model-opt fault=size", kModel + ": parametrise: lower bounds has size 5, expected 6"},
      {"--model-opt fault=throw --model-opt call=point_masses",
       kModel + ": point_masses threw std::runtime_error: fixture fault in point_masses"},
      {"--model-opt fault=inf --model-opt call=point_masses",
       kModel + ": point_masses returned a non-finite mass or position for link 1"},
  };
  for (const Case& c : cases) run_faulty(run + c.arguments, 3, c.message);
}

TEST_CASE("faults: an objective's fault inside either solver is named with the call and the entry (exit 3)") {
  // Objectives work on the inertial parameters phi (10 per link): their results are checked there,
  // before the kernel composes them with the model's map, so an entry is named by its parameter.
  // The fixture spoils entry 7 (link 1's Ixy) of a result, or its last if shorter.
  const std::string run = "--model faulty --objective faulty ";
  const std::vector<Case> cases = {
      {"--objective-opt fault=throw --objective-opt call=gradient",
       kObjective + ": gradient threw std::runtime_error: fixture fault in gradient"},
      {"--objective-opt fault=throw_other --objective-opt call=prepare",
       kObjective + ": prepare threw an exception not derived from std::exception"},
      {"--objective-opt fault=throw --objective-opt call=use_factory",
       kObjective + ": use_factory threw std::runtime_error: fixture fault in use_factory"},
      {"--objective-opt fault=nan --objective-opt call=gradient",
       kObjective + ": gradient returned NaN at entry 7 (link 1 Ixy)"},
      {"--objective-opt fault=inf --objective-opt call=gradient --objective-opt after=3",
       kObjective + ": gradient returned inf at entry 7 (link 1 Ixy)"},
      {"--objective-opt fault=size --objective-opt call=gradient", kObjective + ": gradient returned 59 entries, expected 60 (inertial parameters, then auxiliaries)"},
      // after=1: the kernel's own evaluation of the original design behaves, the solver's first does not.
      {"--objective-opt fault=inf --objective-opt call=value --objective-opt after=1", kObjective + ": value returned inf"},
      {"--objective-opt fault=nan --objective-opt call=hessian",
       kObjective + ": hessian returned NaN at entry (7, 0) (link 1 Ixy, link 1 m)"},
      {"--objective-opt fault=size --objective-opt call=hessian",
       kObjective + ": hessian returned a 59x60 matrix, expected 60x60 (over the inertial parameters, then auxiliaries)"},
      // inner=max: one auxiliary variable and one constraint per sample (epigraph form).
      {"--objective-opt inner=max --objective-opt fault=nan --objective-opt call=constraints",
       kObjective + ": constraints returned NaN at entry 7 (constraint 7)"},
      // The first call fixes the pattern (before the solve), the second is Ipopt's. Row 0 of the
      // epigraph stores the parameters its joint's reactions depend on and its auxiliary one;
      // stored entry 7 is its link 2 mz.
      {"--objective-opt inner=max --objective-opt fault=nan --objective-opt call=constraint_jacobian",
       kObjective + ": sparse_constraint_jacobian returned NaN at entry (0, 13) (constraint 0, link 2 mz)"},
      {"--objective-opt inner=max --objective-opt fault=nan --objective-opt call=constraint_jacobian "
       "--objective-opt after=1",
       kObjective + ": sparse_constraint_jacobian returned NaN at entry (0, 13) (constraint 0, link 2 mz)"},
      {"--objective-opt inner=max --objective-opt fault=inf --objective-opt call=auxiliary_start",
       kObjective + ": auxiliary_start returned inf at entry 7 (variable auxiliary 7)"},
  };
  for (const Case& c : cases) run_faulty(run + "--solver ipopt " + c.arguments, 3, c.message);
  // NLopt's callbacks pass the fault on as Ipopt's do; it takes the dense Jacobian.
  run_faulty(run + "--solver nlopt --objective-opt fault=nan --objective-opt call=gradient --objective-opt after=2", 3,
             kObjective + ": gradient returned NaN at entry 7 (link 1 Ixy)");
  run_faulty(run + "--solver nlopt --objective-opt fault=throw_other --objective-opt call=value --objective-opt after=2",
             3, kObjective + ": value threw an exception not derived from std::exception");
  run_faulty(run + "--solver nlopt --objective-opt inner=max --objective-opt fault=nan --objective-opt call=constraint_jacobian "
             "--objective-opt after=1", 3, kObjective + ": sparse_constraint_jacobian returned NaN at entry (0, 13) (constraint 0, link 2 mz)");
}

TEST_CASE("faults: a solver that throws or returns a bad point is the culprit named, not the objective (exit 3)") {
  const std::string run = "--model faulty --objective rms --solver faulty ";
  const std::vector<Case> cases = {
      {"--solver-opt fault=throw", kSolver + ": solve threw std::runtime_error: fixture fault in solve"},
      {"--solver-opt fault=throw_other", kSolver + ": solve threw an exception not derived from std::exception"},
      {"--solver-opt fault=throw --solver-opt call=capabilities",
       kSolver + ": capabilities threw std::runtime_error: fixture fault in capabilities"},
      {"--solver-opt fault=size", kSolver + ": solve returned a point of size 5, expected 6"},
      {"--solver-opt fault=nan", kSolver + ": solve returned a point with a non-finite entry 5 (nan)"},
      {"--solver-opt fault=bad_point", "value was asked for a point with NaN at entry 0 (variable s1): the solver's fault"},
  };
  for (const Case& c : cases) run_faulty(run + c.arguments, 3, c.message);
  // A solver that catches the objective's fault and claims convergence cannot hide it.
  run_faulty("--model faulty --objective faulty --objective-opt fault=nan --objective-opt call=gradient "
             "--solver faulty --solver-opt fault=swallow",
             3, kObjective + ": gradient returned NaN at entry 7 (link 1 Ixy)");
}

TEST_CASE("faults: a bad option, or an option that does not fit the robot, stays bad input (exit 2)") {
  run_faulty("--model faulty --objective faulty --solver ipopt --objective-opt fault=bogus", 2,
             "objective faulty: option fault=bogus is invalid");
  run_faulty("--model faulty --objective rms --solver ipopt --objective-opt force_weight=1,2", 2, "force_weight");
  run_faulty("--model faulty --objective rms --solver ipopt --solver-opt ipopt.tol=abc", 2,
             "option ipopt.tol=abc is invalid");
}

TEST_CASE("faults: call_plugin names plugin, call and exception type, and lets cfw's own verdicts through") {
  CHECK_THROWS_WITH_AS(call_plugin("objective x", "value", []() -> double { throw std::out_of_range("index 9"); }),
                       "objective x: value threw std::out_of_range: index 9", PluginError);
  CHECK_THROWS_WITH_AS(call_plugin("model y", "parametrise", [] { throw cfw::Error("plain"); }),
                       "model y: parametrise threw cfw::Error: plain", PluginError);
  CHECK_THROWS_WITH_AS(call_plugin("solver z", "solve", [] { throw OptionError("solver z: option a=b is invalid"); }),
                       "solver z: option a=b is invalid", OptionError);
  CHECK_THROWS_WITH_AS(call_plugin("solver z", "solve", [] { throw PluginError("objective x: value returned NaN"); }),
                       "objective x: value returned NaN", PluginError);
  CHECK_THROWS_AS(call_plugin("solver z", "solve", [] { throw TimeLimitReached("late"); }), TimeLimitReached);
  // While a call runs it is listed, innermost last; afterwards it is gone.
  call_plugin("solver z", "solve", [] {
    call_plugin("objective x", "gradient", [] {
      const std::vector<std::string> running = running_plugin_calls();
      REQUIRE(running.size() == 2);
      CHECK(running[0].rfind("solver z: solve (running for 0.", 0) == 0);
      CHECK(running[1].rfind("objective x: gradient (running for 0.", 0) == 0);
    });
  });
  CHECK(running_plugin_calls().empty());
}

namespace {

// f = a + b on the box [0, 1]^2 with a + b >= 1 (feasible exactly when f >= 1).
class Sum final : public Objective {
 public:
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override { return x.sum(); }
  Vector gradient(const VectorRef& x) const override { return Vector::Ones(x.size()); }
};

// Rosenbrock's valley from (-1.2, 1), each evaluation made slow: no solver finishes in 0.2 s.
class SlowRosenbrock final : public Objective {
 public:
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
  }
  Vector gradient(const VectorRef& x) const override {
    Vector g(2);
    g << -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]), 200 * (x[1] - x[0] * x[0]);
    return g;
  }
};

Parametrisation box(const Vector& lower, const Vector& upper, const Vector& start) {
  Parametrisation p;
  p.map = Matrix::Identity(2, 2).sparseView();
  p.offset = Vector::Zero(2);
  p.lower = lower;
  p.upper = upper;
  p.start = start;
  p.linear.matrix = Matrix(0, 2);
  p.variable_names = {"a", "b"};
  return p;
}

Vector point(double a, double b) { return (Vector(2) << a, b).finished(); }

}  // namespace

TEST_CASE("faults: a time limit becomes a deadline without overflow: huge and infinite ones are no deadline") {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point now = Clock::now(), never = Clock::time_point::max();
  CHECK(deadline_after(now, 1.5) - now == std::chrono::milliseconds(1500));
  // 1e10 s is 1e19 ns, past int64: it wrapped into the past (an instant time limit), 1e19 s spun the watchdog.
  for (const double seconds : {1e9, 1e10, 1e19, 1e300, std::numeric_limits<double>::infinity()})
    CHECK(deadline_after(now, seconds) == never);
  CHECK(deadline_after(never, 0.5) == never);
  CHECK(deadline_after(never - std::chrono::seconds(1), 2.0) == never);
  CHECK(deadline_after(now, 1e8) > now + std::chrono::hours(24 * 365 * 3));
  // A watchdog without a deadline waits without spinning (it burnt a core at 1e19 s).
  const std::clock_t cpu_start = std::clock();
  {
    const Watchdog watchdog(1e19, 3, "never");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  CHECK(static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC < 0.15);
}

TEST_CASE("faults: under a time limit Problem keeps the best point, feasible first, and stops evaluating after it") {
  Parametrisation p = box(point(0, 0), point(1, 1), point(1, 1));
  p.linear.matrix = Matrix::Ones(1, 2);
  p.linear.lower = Vector::Ones(1);
  p.linear.upper = Vector::Constant(1, std::numeric_limits<double>::infinity());
  const Sum sum;
  Problem problem(p, sum, "objective sum");
  CHECK(problem.seconds_left() == std::numeric_limits<double>::infinity());
  problem.objective(point(0.1, 0.1));  // not kept: no time limit yet
  CHECK(problem.best_point().size() == 0);

  const auto now = std::chrono::steady_clock::now();
  problem.set_time_limit(now + std::chrono::hours(1), now + std::chrono::hours(1));
  CHECK(problem.seconds_left() > 3500);
  problem.objective(point(0.2, 0.2));  // infeasible by 0.6
  CHECK(problem.best_point() == point(0.2, 0.2));
  problem.objective(point(0.5, 0.4));  // infeasible by 0.1: less infeasible wins
  CHECK(problem.best_point() == point(0.5, 0.4));
  problem.objective(point(1, 1));      // feasible beats infeasible, whatever the objective
  CHECK(problem.best_point() == point(1, 1));
  problem.objective(point(0.6, 0.6));  // feasible and lower
  problem.objective(point(0.3, 0.3));  // lower but infeasible: not kept
  problem.objective(point(0.9, 0.9));  // feasible but higher: not kept
  CHECK(problem.best_point() == point(0.6, 0.6));
  CHECK(problem.best_objective() == doctest::Approx(1.2));

  problem.set_time_limit(now, now);
  CHECK(problem.seconds_left() == 0);
  CHECK_FALSE(problem.time_limit_reached());
  CHECK_THROWS_AS(problem.gradient(point(0.6, 0.6)), TimeLimitReached);
  CHECK(problem.time_limit_reached());
  const auto unlimited = std::chrono::steady_clock::time_point::max();
  problem.set_time_limit(unlimited, unlimited);
  CHECK(problem.objective(point(0.5, 0.5)) == 1.0);
  CHECK(problem.best_point() == point(0.6, 0.6));  // evaluations without a limit are not kept
}

TEST_CASE("faults: ipopt and nlopt stop by themselves at Problem's time limit with status time_limit") {
  const SlowRosenbrock rosenbrock;
  Problem problem(box(point(-5, -5), point(5, 5), point(-1.2, 1)), rosenbrock, "objective rosenbrock");
  const PluginRegistry registry;
  for (const std::string solver : {"ipopt", "nlopt"}) {
    INFO(solver);
    const std::shared_ptr<Solver> instance = registry.create_solver(solver, {});  // loading is not the solve's time
    const auto start = std::chrono::steady_clock::now();
    // Only the solver's own limit: cfw's stop is never reached.
    problem.set_time_limit(start + std::chrono::milliseconds(200), std::chrono::steady_clock::time_point::max());
    const SolverResult summary = instance->solve(problem);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO(summary.message);
    CHECK(summary.status == SolverStatus::time_limit);
    CHECK(seconds >= 0.2);
    CHECK(seconds < 0.6);
    CHECK(summary.x.size() == 2);
    CHECK(problem.objective(summary.x) < 24.2);  // below f at the start, (1 + 1.2)^2 + 100 (1 - 1.44)^2 = 24.2
  }
}

TEST_CASE("faults: --time-limit stops a solver that ignores it and reports the best point (exit 4, no output)") {
  // The optimum by Ipopt without a limit, to judge the point reported.
  const fs::path dir = test::fresh_directory("faults_optimum");
  const test::CommandResult optimum =
      test::run_cli("run --plugin-path " + in_quotes(kFixtures) + " --model faulty --objective rms --solver ipopt --output " +
                    in_quotes(dir / "result.json"));
  REQUIRE(optimum.exit_code == 0);
  const auto json = test::read_json(dir / "result.json");
  const double original = json["original"]["objective"].get<double>();
  const double best = json["optimized"]["objective"].get<double>();
  fs::remove_all(dir);

  const Outcome o = run_faulty("--model faulty --objective rms --solver faulty --solver-opt fault=ignore_limit "
                               "--time-limit 0.5",
                               4, "error: solver faulty reached the time limit of 0.5 s; best point found (objective ");
  CHECK(o.result.output.find("stopped by cfw at the time limit of 0.5 s") != std::string::npos);
  CHECK(o.seconds < 2.5);  // it would never stop by itself
  const double reported = best_objective(o.result.output);
  CHECK(reported < original);
  CHECK(reported >= best - 1e-6 * best);
}

TEST_CASE("faults: a plugin call that never returns is named by the watchdog 2 s after the limit (exit 3)") {
  // The limit counts from the start of the optimisation, set-up included: 1 s leaves set-up time
  // on a loaded machine, so that the gradient is reached before the limit.
  const Outcome solve = run_faulty("--model faulty --objective faulty --objective-opt fault=sleep --objective-opt "
                                   "call=gradient --solver ipopt --time-limit 1",
                                   3, "error: --time-limit 1 s passed 2 s ago and a plugin call has not returned");
  CHECK(solve.result.output.find("still running: solver ipopt (" + PluginRegistry::default_directory() +
                                 "/cfw_solver_ipopt.so): solve (running for ") != std::string::npos);
  CHECK(solve.result.output.find("still running: " + kObjective + ": gradient (running for ") != std::string::npos);
  CHECK(solve.result.output.find("no output written") != std::string::npos);
  CHECK(solve.seconds >= 3.0);
  CHECK(solve.seconds < 4.5);
  // Set-up calls are watched too.
  const Outcome setup = run_faulty("--model faulty --model-opt fault=sleep --objective rms --solver ipopt --time-limit 0.1",
                                   3, "still running: " + kModel + ": parametrise (running for ");
  CHECK(setup.seconds < 3.5);
}
