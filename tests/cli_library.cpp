// The CLI's pieces in process (cfw_cli_lib, apps/cfw): the exit-code mapping, the JSON writer of
// solves and options, the command line's parse, and cfw bench's plan, jobs' wire form, timings and
// performance profiles. The cli_* suites that run the cfw program check the same end to end.
#include "bench/jobs.hpp"
#include "bench/plan.hpp"
#include "bench/profiles.hpp"
#include "bench/results.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "plot.hpp"
#include "report.hpp"
#include "summary_json.hpp"
#include "support.hpp"

#include <cfw/error.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace cfw;

namespace {

template <class E>
std::exception_ptr error(const std::string& message) {
  return std::make_exception_ptr(E(message));
}

}  // namespace

TEST_CASE("exit codes: each error type has its code and its line") {
  CHECK(cli::exit_code(error<InputError>("x")) == 2);
  CHECK(cli::exit_code(error<OptionError>("x")) == 2);
  CHECK(cli::exit_code(error<PluginError>("x")) == 3);
  CHECK(cli::exit_code(error<plot::PlotError>("x")) == 5);
  CHECK(cli::exit_code(error<std::runtime_error>("x")) == 1);
  CHECK(cli::exit_code(error<TimeLimitReached>("x")) == 1);
  CHECK(cli::exit_code(std::make_exception_ptr(42)) == 1);

  CHECK(cli::error_line(error<InputError>("bad \x1b[31m")) == "error: bad \\x1b[31m\n");
  CHECK(cli::error_line(error<std::logic_error>("oops")) == "internal error: oops\n");
  CHECK(cli::error_line(std::make_exception_ptr(42)) ==
        "internal error: an exception not derived from std::exception\n");
  // gnuplot's stderr stays as its lines
  CHECK(cli::error_line(error<plot::PlotError>("gnuplot failed:\nline 1")) == "error: gnuplot failed:\nline 1\n");
}

TEST_CASE("exit codes: a code thrown again maps back to itself") {
  for (const int code : {1, 2, 3, 5}) {
    CAPTURE(code);
    try {
      cli::throw_for_code(code, "the message");
      FAIL("nothing thrown");
    } catch (...) {
      CHECK(cli::exit_code(std::current_exception()) == code);
      CHECK(cli::error_message(std::current_exception()) == "the message");
    }
  }
}

TEST_CASE("summary json: a solve's outcome and options, as result.json and cfw bench write them") {
  SolverSummary summary;
  summary.status = SolverStatus::iteration_limit;
  summary.backend_status = "Maximum_Iterations_Exceeded";
  summary.message = "stopped\x07";
  summary.iterations = 7;
  summary.evaluations = {11, 12, 13, 14, 15};
  summary.constraint_violation = 2.5e-9;
  const nlohmann::json json = report::solve_json(summary);
  CHECK(json.at("status") == "iteration_limit");
  CHECK(json.at("backend_status") == "Maximum_Iterations_Exceeded");
  CHECK(json.at("message") == "stopped\\x07");
  CHECK(json.at("iterations") == 7);
  CHECK(json.at("constraint_violation") == 2.5e-9);
  CHECK(json.at("evaluations") == 11);
  CHECK(json.at("gradient_evaluations") == 12);
  CHECK(json.at("hessian_evaluations") == 13);
  CHECK(json.at("constraint_evaluations") == 14);
  CHECK(json.at("jacobian_evaluations") == 15);
  CHECK(json.size() == 10);

  CHECK(report::options_json({{"tol", "1e-9"}, {"algorithm", "mma"}}) ==
        nlohmann::json{{"tol", "1e-9"}, {"algorithm", "mma"}});
  CHECK(report::options_json({}).is_object());
}

namespace {

// Every field of solve_json, with its value, in `document` (an object).
void check_holds_solve(const nlohmann::json& document, const SolverSummary& summary) {
  const nlohmann::json solve = report::solve_json(summary);
  for (const auto& [key, value] : solve.items()) {
    CAPTURE(key);
    REQUIRE(document.contains(key));
    CHECK(document.at(key) == value);
  }
}

}  // namespace

TEST_CASE("summary json: result.json's solver and cfw bench's results say the same of a solve") {
  const OptimizationRequest request = test::paper_request("sevenpoint", "rms", "ipopt");
  const OptimizationResult result = optimize(PluginRegistry(), request);
  REQUIRE(is_success(result.summary.status));
  const nlohmann::json run = nlohmann::json::parse(report::run_json(request, result));
  check_holds_solve(run.at("solver"), result.summary);
  CHECK(run.at("solver").at("name") == "ipopt");
  CHECK(run.at("solver").at("jacobian_evaluations") == result.summary.evaluations.jacobian);

  bench::Plan plan;
  plan.file = "cases.yaml";
  plan.cases.resize(1);
  plan.cases[0].name = "paper";
  plan.cases[0].request = request;
  plan.solvers = {{"ipopt", "ipopt", ""}};
  plan.jobs = {{0, 0, {{"tol", "1e-9"}}}};
  bench::JobResult job;
  job.summary = result.summary;
  job.summary.message = "bell\x07";  // a back-end's text, escaped in both documents
  job.objective = result.optimized_objective;
  job.seconds = job.setup_seconds = {0.1};
  const std::vector<bench::JobResult> results = {job};
  const nlohmann::json bench =
      nlohmann::json::parse(bench::bench_json(plan, results, bench::analyse(plan, results), {}));
  const nlohmann::json& row = bench.at("results").at(0);
  check_holds_solve(row, job.summary);
  CHECK(row.at("message") == "bell\\x07");
  CHECK(row.at("options") == nlohmann::json{{"tol", "1e-9"}});
}

TEST_CASE("commands: the command line fills each command's arguments") {
  CLI::App app;
  cli::Arguments arguments;
  const cli::Commands commands = cli::add_commands(app, arguments);
  SUBCASE("run") {
    app.parse("run --model sevenpoint --objective rms --solver nlopt --solver-opt algorithm=mma --solver-opt "
              "maxeval=9 --time-limit 5 --quiet --plot figures --plot-size 20x10",
              false);
    CHECK(*commands.run);
    CHECK_FALSE(*commands.bench);
    CHECK(arguments.run.model == "sevenpoint");
    CHECK(arguments.run.solver == "nlopt");
    CHECK(arguments.run.solver_options == std::vector<std::string>{"algorithm=mma", "maxeval=9"});
    CHECK(arguments.run.time_limit == 5);
    CHECK(arguments.run.display.quiet);
    CHECK(arguments.run.plot.directory == "figures");
    CHECK(arguments.run.plot.size == "20x10");
    CHECK(arguments.run.evaluation == "regressor");
  }
  SUBCASE("bench") {
    app.parse("bench cases.yaml --solvers ipopt,nlopt:mma --repetitions 2 --plot out --plot-format svg", false);
    CHECK(*commands.bench);
    CHECK(arguments.bench.case_file == "cases.yaml");
    CHECK(arguments.bench.solvers == "ipopt,nlopt:mma");
    CHECK(arguments.bench.repetitions == 2);
    CHECK(arguments.bench.plot.directory == "out");
    CHECK(arguments.bench.plot.format == "svg");
  }
  SUBCASE("help of an unknown command") {
    app.parse("help nosuch", false);
    CHECK_THROWS_WITH_AS(cli::run_chosen(app, commands, arguments),
                         "unknown command 'nosuch'; commands: run, analyze, plot, bench, plugins, describe, help",
                         InputError);
  }
}

TEST_CASE("bench plan: --solvers and --solver-opt") {
  CHECK(bench::split_solver_list(" ipopt ,nlopt:mma\t") == std::vector<std::string>{"ipopt", "nlopt:mma"});
  CHECK_THROWS_WITH_AS(bench::split_solver_list("ipopt,,nlopt"),
                       "--solvers: 'ipopt,,nlopt' has an empty entry; expected e.g. ipopt,nlopt:slsqp", InputError);
  bench::SpecPlaces places;
  const bench::SolverSettings options = bench::command_line_solver_options({"nlopt:mma:maxeval=5", "ipopt:tol=1"}, places);
  REQUIRE(options.size() == 2);
  CHECK(options[0].first == "nlopt:mma");
  CHECK(options[0].second.front().key == "maxeval");
  CHECK(options[0].second.front().value == "5");
  CHECK(places.at("ipopt") == "--solver-opt ipopt:tol=1");
  CHECK_THROWS_AS(bench::command_line_solver_options({"maxeval=5"}, places), OptionError);
  CHECK_THROWS_AS(bench::command_line_solver_options({"nlopt:=5"}, places), OptionError);
  CHECK(bench::plain_name("puma-paper_2.0+x", false));
  CHECK_FALSE(bench::plain_name("a:b", false));
  CHECK(bench::plain_name("a:b", true));
  CHECK_FALSE(bench::plain_name("a b", true));
}

TEST_CASE("bench plan: solver options merge by layer, bare name before spec, later replacing earlier") {
  const bench::SolverSpec mma{"nlopt:mma", "nlopt", "mma"};
  const bench::SolverSettings file = {{"nlopt:mma", {{"maxeval", "30", "file mma"}}},
                                      {"nlopt", {{"maxeval", "300", "file nlopt"}, {"ftol_rel", "1e-9", "file"}}}};
  const bench::SolverSettings case_options = {{"nlopt", {{"xtol_rel", "1e-8", "case"}}}};
  const bench::SolverSettings command_line = {{"nlopt", {{"ftol_rel", "1e-7", "command line"}}}};
  const bench::OptionList merged = bench::merged_solver_options(mma, {&file, &case_options, &command_line});
  // Within the file, nlopt:mma's maxeval beats nlopt's although listed first; the command line's
  // ftol_rel replaces the file's and moves to the end.
  REQUIRE(merged.size() == 4);
  CHECK(merged[0].key == "algorithm");
  CHECK(merged[0].value == "mma");
  CHECK(merged[1].key == "maxeval");
  CHECK(merged[1].value == "30");
  CHECK(merged[2].key == "xtol_rel");
  CHECK(merged[3].key == "ftol_rel");
  CHECK(merged[3].value == "1e-7");
  CHECK(merged[3].where == "command line");
  // Another solver sees none of them.
  CHECK(bench::merged_solver_options({"ipopt", "ipopt", ""}, {&file, &case_options, &command_line}).empty());
}

TEST_CASE("bench plan: a case file read into cases and jobs") {
  bench::Settings settings;
  settings.case_file = test::source_path("bench/cases/small.yaml");
  settings.solvers = "ipopt,nlopt:mma";
  settings.repetitions = 1;
  SUBCASE("the file's options") {
    const bench::Plan plan = bench::read_plan(settings, PluginRegistry());
    CHECK(plan.repetitions == 1);
    CHECK(plan.tolerance == bench::kDefaultTolerance);
    REQUIRE(plan.cases.size() == 3);
    CHECK(plan.cases[2].name == "planar2r-nonnegative");
    CHECK(plan.cases[2].request.robot.joint_count() == 2);
    REQUIRE(plan.jobs.size() == 6);
    CHECK(plan.jobs[1].case_index == 0);
    CHECK(plan.jobs[1].solver_index == 1);
    CHECK(plan.jobs[0].solver_options.empty());  // ipopt
    CHECK(plan.jobs[1].solver_options == OptionAssignments{{"algorithm", "mma"}, {"maxeval", "30"}});   // the case's
    CHECK(plan.jobs[3].solver_options == OptionAssignments{{"algorithm", "mma"}, {"maxeval", "300"}});  // the file's
  }
  SUBCASE("--solver-opt over the file and the case") {
    settings.solver_options = {"nlopt:maxeval=50"};
    const bench::Plan plan = bench::read_plan(settings, PluginRegistry());
    CHECK(plan.jobs[1].solver_options == OptionAssignments{{"algorithm", "mma"}, {"maxeval", "50"}});
  }
  SUBCASE("an algorithm the solver does not have") {
    settings.solvers = "nlopt:mmx";
    CHECK_THROWS_WITH_AS(bench::read_plan(settings, PluginRegistry()),
                         doctest::Contains("--solvers: solver nlopt has no algorithm 'mmx'"),
                         InputError);
  }
}

TEST_CASE("bench jobs: a result travels between ranks bit for bit") {
  bench::JobResult result;
  result.error_code = 3;
  result.error = "cases[0]: failed";
  result.summary.status = SolverStatus::uncertified;
  result.summary.backend_status = "Solve_Succeeded";
  result.summary.message = "m";
  result.summary.iterations = 4;
  result.summary.evaluations = {1, 2, 3, 4, 5};
  result.summary.constraint_violation = std::numeric_limits<double>::quiet_NaN();
  result.repeatable = false;
  result.objective = 0.1 + 0.2;
  result.original_objective = -std::numeric_limits<double>::infinity();
  result.variables = 42;
  result.seconds = {1e-300, 0.5};
  const bench::JobResult back = bench::from_wire(nlohmann::json::parse(bench::to_wire(result).dump()));
  CHECK(back.error_code == 3);
  CHECK(back.error == result.error);
  CHECK(back.summary.status == SolverStatus::uncertified);
  CHECK_FALSE(back.converged());
  CHECK(back.summary.backend_status == "Solve_Succeeded");
  CHECK(back.summary.evaluations.jacobian == 5);
  CHECK(back.summary.iterations == 4);
  CHECK(std::isnan(back.summary.constraint_violation));
  CHECK_FALSE(back.repeatable);
  CHECK(back.objective == result.objective);
  CHECK(back.original_objective == result.original_objective);
  CHECK(back.variables == 42);
  CHECK(back.seconds == result.seconds);
  CHECK(back.setup_seconds.empty());
}

TEST_CASE("bench profiles: timings, gaps, solved results and the profiles") {
  const bench::Timing t = bench::timing({3, 1, 2, 4});
  CHECK(t.all == std::vector<double>{3, 1, 2, 4});
  CHECK(t.min == 1);
  CHECK(t.max == 4);
  CHECK(t.median == doctest::Approx(2.5).epsilon(1e-15));
  CHECK(t.q1 == doctest::Approx(1.75).epsilon(1e-15));
  CHECK(t.q3 == doctest::Approx(3.25).epsilon(1e-15));
  CHECK(bench::relative_gap(3, 2) == doctest::Approx(0.5).epsilon(1e-15));
  CHECK(bench::relative_gap(1e-3, 0) == doctest::Approx(1e-3).epsilon(1e-15));

  // Two cases x two solvers: on the first only solver 0 is within the tolerance; on the second both
  // are, solver 1 four times faster and solver 0 with half the evaluations.
  bench::Plan plan;
  plan.cases.resize(2);
  plan.solvers = {{"a", "a", ""}, {"b", "b", ""}};
  const auto result = [](double objective, double seconds, long evaluations) {
    bench::JobResult r;
    r.summary.status = SolverStatus::converged;
    r.summary.evaluations.objective = evaluations;
    r.objective = objective;
    r.seconds = r.setup_seconds = {seconds};
    return r;
  };
  const std::vector<bench::JobResult> results = {result(1.0, 0.2, 10), result(1.001, 0.1, 10), result(2.0, 0.4, 20),
                                                 result(2.0, 0.1, 40)};
  const bench::Analysis a = bench::analyse(plan, results);
  CHECK(a.cases[0].best == 1.0);
  CHECK(a.cases[0].best_solver == "a");
  CHECK(a.cases[0].any_feasible);
  CHECK(a.outcomes[0].solved);
  CHECK_FALSE(a.outcomes[1].solved);
  CHECK(a.outcomes[1].gap == doctest::Approx(1e-3).epsilon(1e-12));
  CHECK(std::isinf(a.outcomes[1].ratio_time));
  CHECK(a.outcomes[2].ratio_time == doctest::Approx(4).epsilon(1e-12));
  CHECK(a.outcomes[3].ratio_time == 1);
  CHECK(a.outcomes[2].ratio_evaluations == 1);
  CHECK(a.outcomes[3].ratio_evaluations == 2);

  const auto time_a = bench::profile(plan, a, 0, true);
  REQUIRE(time_a.size() == 2);
  CHECK(time_a[0] == std::pair<double, double>{1, 0.5});
  CHECK(time_a[1].first == doctest::Approx(4).epsilon(1e-12));
  CHECK(time_a[1].second == 1);
  CHECK(bench::rho_at(time_a, 2) == 0.5);
  CHECK(bench::rho_at(time_a, 10) == 1);
  const auto time_b = bench::profile(plan, a, 1, true);
  CHECK(time_b == std::vector<std::pair<double, double>>{{1, 0.5}});
  CHECK(bench::rho_at(bench::profile(plan, a, 1, false), 2) == 0.5);
}
