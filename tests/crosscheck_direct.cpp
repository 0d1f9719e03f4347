// Evaluation::direct, the rms_direct plugin: the rms objective recomputed by direct Newton-Euler
// over every sample, with central finite-difference gradients, against the regressor path (the
// rms plugin on the Gram matrices), both composed with the model's map as optimize() does it.
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/reactions.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>

using namespace cfw;

namespace {

struct Paths {
  OptimizationRequest request;
  Parametrisation parametrisation;
  std::unique_ptr<Regressor> regressor;
  std::shared_ptr<Objective> regressor_objective, direct;
};

Paths make(const Robot& robot, const Trajectory& trajectory, const OptionAssignments& objective_options) {
  const PluginRegistry registry;
  Paths p;
  p.request.robot = robot;
  p.request.trajectory = trajectory;
  p.request.model = "sevenpoint";
  p.request.objective = "rms";
  p.request.objective_options = objective_options;
  p.request.evaluation = Evaluation::direct;
  p.parametrisation = registry.create_model("sevenpoint", {})->parametrise(robot);
  p.regressor = std::make_unique<Regressor>(robot, trajectory);
  p.regressor_objective = registry.create_objective("rms", objective_options);
  p.regressor_objective = test::composed(p.regressor_objective, *p.regressor, p.parametrisation);
  p.direct = test::composed(registry.create_objective(evaluated_objective(registry, p.request), objective_options),
                            *p.regressor, p.parametrisation);
  return p;
}

// The start (equimomental to the robot) with each point mass moved by up to 30% of its link's
// mean point mass: link masses stay well away from zero.
Vector random_point(const Robot& robot, const Vector& start, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector x = start;
  const Index per_link = start.size() / robot.joint_count();
  for (Index k = 0; k < x.size(); ++k) x[k] += 0.3 * robot.links[k / per_link].mass / per_link * u(rng);
  return x;
}

// The PUMA on eq. (28), and a random 7-link arm with prismatic joints on random states in two
// tasks of unequal duty-cycle shares (so the sample weights differ).
std::vector<std::pair<Robot, Trajectory>> problems() {
  const Robot arm = test::random_robot(7, 21, true);
  const Trajectory combined = combine_tasks(
      {{"a", test::random_states(7, 150, 5), 1.0}, {"b", test::random_states(7, 90, 6), 3.0}}, "<random tasks>");
  return {{default_robot(), default_trajectory(6)}, {arm, combined}};
}

const std::vector<OptionAssignments> kOptionSets{
    {},
    {{"moment", "constraint"}},
    {{"force_weight", "0.2,0.4,0,1,0.5,0.3"}, {"moment_weight", "1"}},
};

OptimizationResult solve(const std::string& solver, const OptionAssignments& solver_options, Evaluation evaluation) {
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", solver);
  // Eq. (28) at 101 samples: direct mode reruns Newton-Euler over every sample at each of its
  // thousands of evaluations, and the agreement does not depend on the sample count.
  request.trajectory = load_trajectory(test::source_path("bench/cases/inputs/cycloidal_101.yaml"), 6);
  request.solver_options = solver_options;
  request.evaluation = evaluation;
  return optimize(PluginRegistry(), request);
}

}  // namespace

TEST_CASE("direct: the objective value equals the regressor path's at random points") {
  double worst = 0;
  for (const auto& [robot, trajectory] : problems()) {
    for (const OptionAssignments& options : kOptionSets) {
      if (robot.joint_count() != 6 && options.size() == 2) continue;  // the weight list is the PUMA's
      const Paths p = make(robot, trajectory, options);
      for (const unsigned seed : {1u, 2u, 3u}) {
        const Vector x = random_point(robot, p.parametrisation.start, seed);
        const double direct = p.direct->value(x), regressor = p.regressor_objective->value(x);
        INFO(robot.name << ", " << options.size() << " options, seed " << seed << ": direct " << direct
                        << ", regressor " << regressor);
        CHECK(std::abs(direct - regressor) <= 1e-12 * std::abs(regressor));
        worst = std::max(worst, std::abs(direct - regressor) / std::abs(regressor));
      }
      // At the start the design robot is the robot itself: the direct value is reaction_history's.
      if (options.empty()) {
        const RmsTable rms = rms_table(reaction_history(robot, trajectory));
        CHECK(p.direct->value(p.parametrisation.start) ==
              doctest::Approx(0.5 * (rms.force.sum() + rms.moment.sum())).epsilon(1e-12));
      }
    }
  }
  MESSAGE("largest relative difference direct vs regressor value: " << worst);
}

TEST_CASE("direct: the central-difference gradient matches the rms plugin's analytic gradient") {
  // Step h = eps^(1/3) max(1, |x_i|): truncation h^2 |f'''| / 6 plus round-off ~ eps |f| / h,
  // about eps^(2/3) ~ 4e-11 relative to the scale of f. Allowed: 1e-8 of the gradient's size.
  const double tolerance = 1e-8;  // measured: 8e-10
  double worst = 0;
  for (const auto& [robot, trajectory] : problems()) {
    for (const OptionAssignments& options : kOptionSets) {
      if (robot.joint_count() != 6 && options.size() == 2) continue;
      const Paths p = make(robot, trajectory, options);
      const Vector x = random_point(robot, p.parametrisation.start, 7);
      const Vector fd = p.direct->gradient(x), exact = p.regressor_objective->gradient(x);
      const double error = (fd - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff();
      INFO(robot.name << ", " << options.size() << " options: max |fd - exact| / |exact|_inf = " << error);
      CHECK(error < tolerance);
      CHECK_FALSE(p.direct->has_hessian());
      worst = std::max(worst, error);
    }
  }
  MESSAGE("largest relative error of the central-difference gradient: " << worst);
}

TEST_CASE("direct: a direct-mode solve reaches the regressor optimum (ipopt limited-memory, nlopt slsqp)") {
  for (const auto& [solver, options] : std::vector<std::pair<std::string, OptionAssignments>>{
           {"ipopt", {}}, {"nlopt", {{"algorithm", "slsqp"}}}}) {
    const OptimizationResult regressor = solve(solver, options, Evaluation::regressor);
    const OptimizationResult direct = solve(solver, options, Evaluation::direct);
    INFO(solver << ": regressor " << regressor.summary.brief() << "; direct " << direct.summary.brief());
    REQUIRE(is_success(regressor.summary.status));
    REQUIRE(is_success(direct.summary.status));
    MESSAGE(solver << ": z regressor " << regressor.optimized_objective << ", direct " << direct.optimized_objective
                   << ", relative difference "
                   << std::abs(direct.optimized_objective - regressor.optimized_objective) / regressor.optimized_objective);
    CHECK(direct.original_objective == doctest::Approx(regressor.original_objective).epsilon(1e-12));
    CHECK(std::abs(direct.optimized_objective - regressor.optimized_objective) <=
          1e-6 * regressor.optimized_objective);
    CHECK(direct.summary.evaluations.hessian == 0);  // ipopt: hessian_approximation=limited-memory
    CHECK(direct.summary.constraint_violation < 1e-7);
    // The reported design is re-evaluated by direct Newton-Euler in both modes.
    CHECK(0.5 * (direct.optimized_rms.force.sum() + direct.optimized_rms.moment.sum()) ==
          doctest::Approx(direct.optimized_objective).epsilon(1e-9));
    CHECK_FALSE(direct.certificate.available);  // the direct objective gives no convex form
  }
}

TEST_CASE("direct: objectives other than rms, and unimplemented options, are refused by name") {
  const PluginRegistry registry;
  OptimizationRequest request = test::paper_request("sevenpoint", "torque", "ipopt");
  request.evaluation = Evaluation::direct;
  CHECK_THROWS_WITH_AS(optimize(registry, request),
                       doctest::Contains("evaluation direct: objective 'torque' has no direct evaluation"),
                       OptionError);
  CHECK_THROWS_AS(check_direct_evaluation(registry, request), OptionError);
  request.objective = "rms";
  CHECK_NOTHROW(check_direct_evaluation(registry, request));
  CHECK(evaluated_objective(registry, request) == "rms_direct");
  request.evaluation = Evaluation::regressor;
  CHECK(evaluated_objective(registry, request) == "rms");
  request.evaluation = Evaluation::direct;
  request.objective_options = {{"force_weight", "1,2"}};
  const Regressor regressor(request.robot, request.trajectory);
  CHECK_THROWS_WITH_AS(test::composed(registry.create_objective("rms_direct", request.objective_options), regressor,
                                      registry.create_model("sevenpoint", {})->parametrise(request.robot)),
                       doctest::Contains("objective rms_direct: option force_weight=1,2 is invalid: expected one value or one per joint (6), got 2"), OptionError);
  request.objective_options = {{"momnet", "full"}};
  CHECK_THROWS_AS(check_direct_evaluation(registry, request), OptionError);  // unknown option, as rms says

  CHECK(parse_evaluation("direct", "x") == Evaluation::direct);
  CHECK(parse_evaluation("regressor", "x") == Evaluation::regressor);
  CHECK(to_string(Evaluation::direct) == "direct");
  CHECK_THROWS_WITH_AS(parse_evaluation("drect", "cases.yaml:3: cases[0].evaluation"),
                       doctest::Contains("cases.yaml:3: cases[0].evaluation: unknown evaluation 'drect' (did you mean 'direct'?)"),
                       OptionError);
}

TEST_CASE("direct: cfw run --evaluation and the case files' evaluation field") {
  const auto run = test::run_cli("run --model sevenpoint --objective torque --solver ipopt --evaluation direct");
  CHECK(run.exit_code == 2);
  CHECK(run.output.find("objective 'torque' has no direct evaluation") != std::string::npos);

  const auto dir = test::fresh_directory("direct");
  const auto file = dir / "cases.yaml";
  const std::string robot = "    robot: " + test::source_path("data/robots/planar2r.yaml") + "\n";  // cheap to evaluate
  test::write_file(file,
                   "repetitions: 1\nsolvers: [\"nlopt:slsqp\"]\ncases:\n"
                   "  - name: regressor\n" + robot + "    model: sevenpoint\n    model_options: {nonnegative: true}\n"
                   "    objective: rms\n    evaluation: regressor\n"
                   "  - name: direct\n" + robot + "    model: sevenpoint\n    model_options: {nonnegative: true}\n"
                   "    objective: rms\n    evaluation: direct\n");
  const auto bench = test::run_cli("bench '" + file.string() + "' --quiet --output '" + (dir / "out.json").string() + "'");
  INFO(bench.output);
  REQUIRE(bench.exit_code == 0);
  const auto json = test::read_json(dir / "out.json");
  REQUIRE(json["results"].size() == 2);
  CHECK(json["cases"][0]["evaluation"] == "regressor");
  CHECK(json["cases"][1]["evaluation"] == "direct");
  const double regressor = json["results"][0]["objective"], direct = json["results"][1]["objective"];
  CHECK(std::abs(direct - regressor) <= 1e-6 * regressor);
  CHECK(json["results"][1]["solved"] == true);

  test::write_file(file,
                   "cases:\n  - name: a\n    model: sevenpoint\n    objective: torque\n    evaluation: direct\n");
  const auto refused = test::run_cli("bench '" + file.string() + "' --quiet");
  CHECK(refused.exit_code == 2);
  CHECK(refused.output.find("cases.yaml:5: cases[0].evaluation: evaluation direct: objective 'torque'") !=
        std::string::npos);
  test::write_file(file, "cases:\n  - name: a\n    model: sevenpoint\n    objective: rms\n    evaluation: fast\n");
  const auto unknown = test::run_cli("bench '" + file.string() + "' --quiet");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.find("cases[0].evaluation: unknown evaluation 'fast'") != std::string::npos);
  std::filesystem::remove_all(dir);
}
