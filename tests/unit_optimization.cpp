#include "design_space.hpp"  // the kernel's private DesignSpace (cfw::internal)
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/optimization.hpp>

#include <doctest/doctest.h>

#include <numbers>

using namespace cfw;

namespace {

OptimizationResult solve(const std::string& solver, const OptionAssignments& solver_options,
                         const OptionAssignments& model_options = {}) {
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", solver);
  request.model_options = model_options;
  request.solver_options = solver_options;
  return optimize(PluginRegistry(), request);
}

// z from the optimized robot's reactions by direct Newton-Euler, with the default weights.
double direct_z(const OptimizationResult& r) {
  return 0.5 * (r.optimized_rms.force.sum() + r.optimized_rms.moment.sum());
}

}  // namespace

TEST_CASE("optimization: the paper's problem solves below its z = 395.23 with ipopt and nlopt slsqp") {
  const OptimizationResult ipopt = solve("ipopt", {});
  const OptimizationResult slsqp = solve("nlopt", {{"algorithm", "slsqp"}});
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    INFO(r->summary.brief());
    REQUIRE(is_success(r->summary.status));
    CHECK(r->optimized_objective < test::kPaperOptimizedZ);
    CHECK(r->original_objective == doctest::Approx(476.5806).epsilon(1e-6));
    CHECK(direct_z(*r) == doctest::Approx(r->optimized_objective).epsilon(1e-9));
    CHECK(r->summary.constraint_violation < 1e-7);
    // The reactions the paper cannot lower stay: the forces are mostly the supported weights.
    CHECK(r->optimized_rms.force[0] == doctest::Approx(367.9).epsilon(1e-3));
    CHECK(r->optimized_rms.moment[1] < 5.0);
  }
  CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
  // docs/conventions.md: this optimum is not physically realizable; the model says how to get one.
  CHECK_FALSE(ipopt.all_realizable());
  REQUIRE(ipopt.realizable_variant.has_value());
  CHECK(ipopt.realizable_variant->option == "nonnegative");
  CHECK(ipopt.moment_mode == MomentMode::full);
}

TEST_CASE("optimization: with non-negative point masses every link is realizable and the solvers agree") {
  const OptionAssignments nonnegative{{"nonnegative", "true"}};
  const OptimizationResult ipopt = solve("ipopt", {}, nonnegative);
  const OptimizationResult slsqp = solve("nlopt", {{"algorithm", "slsqp"}}, nonnegative);
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    INFO(r->summary.brief());
    REQUIRE(is_success(r->summary.status));
    CHECK(r->all_realizable());
    CHECK(r->summary.x.minCoeff() > -1e-9);
    CHECK(direct_z(*r) == doctest::Approx(r->optimized_objective).epsilon(1e-9));
    for (const LinkDesign& link : r->links) CHECK(link.realizability.pseudo_inertia_psd);
  }
  CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
  CHECK(ipopt.optimized_objective > 395.23);  // realizable designs pay on the moments
  CHECK_FALSE(ipopt.realizable_variant.has_value());  // it is the realizable variant already
}

TEST_CASE("optimization: the report's moment mode is the objective's, the verbose switch the solver's") {
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", "ipopt");
  request.objective_options = {{"moment", "constraint"}};
  CHECK(optimize(PluginRegistry(), request).moment_mode == MomentMode::constraint);
  const PluginRegistry registry;
  CHECK(registry.create_solver("ipopt", {})->capabilities().log_option ==
        std::pair<std::string, std::string>{"print_level", "5"});
  CHECK(registry.create_solver("nlopt", {})->capabilities().log_option.first.empty());
}

TEST_CASE("optimization: every NLopt algorithm runs the job") {
  // The realizable problem (bounded masses): the first-order CCSA methods and derivative-free
  // COBYLA converge slowly on it, so each gets the tolerance it reaches in well under a second.
  const OptionAssignments nonnegative{{"nonnegative", "true"}};
  const double reference = solve("ipopt", {}, nonnegative).optimized_objective;
  struct Case {
    const char* algorithm;
    OptionAssignments options;
    double tolerance;
  };
  for (const Case& c : {Case{"auglag", {}, 1e-6}, Case{"mma", {{"ftol_rel", "1e-10"}}, 1e-4},
                        Case{"ccsaq", {{"ftol_rel", "1e-10"}}, 1e-4}, Case{"cobyla", {{"xtol_rel", "1e-4"}}, 3e-3}}) {
    OptionAssignments options = c.options;
    options.emplace_back("algorithm", c.algorithm);
    const OptimizationResult r = solve("nlopt", options, nonnegative);
    INFO(r.summary.brief());
    CHECK(is_success(r.solver_status));
    CHECK(r.summary.constraint_violation < 1e-6);
    CHECK(r.all_realizable());
    CHECK(r.optimized_objective >= reference * (1 - 1e-9));
    CHECK(r.optimized_objective == doctest::Approx(reference).epsilon(c.tolerance));
  }
}

TEST_CASE("optimization: on the paper's signed problem the scaled reduction lets COBYLA and AUGLAG agree") {
  const double reference = solve("ipopt", {}).optimized_objective;
  for (const char* algorithm : {"auglag", "cobyla"}) {
    const OptimizationResult r = solve("nlopt", {{"algorithm", algorithm}});
    INFO(r.summary.brief());
    REQUIRE(is_success(r.summary.status));
    CHECK(r.optimized_objective == doctest::Approx(reference).epsilon(1e-7));
  }
}

TEST_CASE("optimization: a solver that stops early reports its status and best point") {
  const OptimizationResult r = solve("ipopt", {{"max_iter", "2"}});
  CHECK(r.summary.status == SolverStatus::iteration_limit);
  CHECK(r.summary.backend_status == "Maximum_Iterations_Exceeded");
  CHECK(r.summary.x.size() == 42);
  CHECK(r.summary.x.allFinite());
  CHECK(r.summary.iterations == 2);
}

TEST_CASE("optimization: the kernel refuses a problem the solver cannot take, naming what it has") {
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", "bounds_only");
  // The paper's mass limits (eq. 29b) are one two-sided linear row per link.
  CHECK_THROWS_WITH_AS(optimize(PluginRegistry({std::string(CFW_FIXTURE_DIR) + "/bounds_only"}), request),
                       "solver bounds_only cannot take linear inequality constraints: this problem has 6; it is a "
                       "test fixture",
                       OptionError);
}

namespace {

// min t  s.t.  |(x1,x2) - a_j|^2 <= t  and  |(x3,x4) - b_j|^2 <= t: two smallest enclosing
// circles sharing the bound t (the larger one decides it). Each constraint row touches three of
// the five variables, so the sparse Jacobian has 3 entries per row. With `shifting`, the
// pattern changes with x (an error the kernel must catch).
class EnclosingCircles final : public Objective {
 public:
  explicit EnclosingCircles(bool shifting = false) : shifting_(shifting) {}
  void prepare(const ReactionModel&) override {}
  Index auxiliary_count() const override { return 1; }
  Vector auxiliary_lower() const override { return Vector::Constant(1, 0.0); }
  Vector auxiliary_upper() const override { return Vector::Constant(1, 1e3); }
  Vector auxiliary_start(const VectorRef&) const override { return Vector::Constant(1, 100.0); }
  double value(const VectorRef& x) const override { return x[4]; }
  Vector gradient(const VectorRef&) const override { return Vector::Unit(5, 4); }
  bool has_hessian() const override { return true; }
  Matrix hessian(const VectorRef&) const override { return Matrix::Zero(5, 5); }
  NonlinearConstraintBounds constraint_bounds() const override {
    return {Vector::Constant(6, -1e20), Vector::Zero(6)};
  }
  Vector constraints(const VectorRef& x) const override {
    Vector c(6);
    for (Index j = 0; j < 3; ++j) {
      c[j] = (x.head<2>() - a_[j]).squaredNorm() - x[4];
      c[3 + j] = (x.segment<2>(2) - b_[j]).squaredNorm() - x[4];
    }
    return c;
  }
  Matrix constraint_jacobian(const VectorRef& x) const override { return Matrix(sparse_constraint_jacobian(x)); }
  bool has_sparse_jacobian() const override { return true; }
  SparseRowMatrix sparse_constraint_jacobian(const VectorRef& x) const override {
    std::vector<Eigen::Triplet<double>> entries;
    for (Index j = 0; j < 3; ++j) {
      const Eigen::Vector2d da = 2 * (x.head<2>() - a_[j]), db = 2 * (x.segment<2>(2) - b_[j]);
      entries.emplace_back(j, 0, da.x()), entries.emplace_back(j, 1, da.y()), entries.emplace_back(j, 4, -1.0);
      entries.emplace_back(3 + j, 2, db.x()), entries.emplace_back(3 + j, 3, db.y()), entries.emplace_back(3 + j, 4, -1.0);
    }
    if (shifting_ && x[0] != 0) entries.emplace_back(0, 3, 0.0);  // a stored zero that comes and goes
    SparseRowMatrix j(6, 5);
    j.setFromTriplets(entries.begin(), entries.end());
    return j;
  }
  Matrix constraint_hessian(const VectorRef&, const VectorRef& multipliers) const override {
    Matrix h = Matrix::Zero(5, 5);
    for (Index j = 0; j < 3; ++j) {
      h.topLeftCorner<2, 2>().diagonal().array() += 2 * multipliers[j];
      h.block<2, 2>(2, 2).diagonal().array() += 2 * multipliers[3 + j];
    }
    return h;
  }

 private:
  bool shifting_;
  std::array<Eigen::Vector2d, 3> a_{Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 0), Eigen::Vector2d(1, 1.5)};
  std::array<Eigen::Vector2d, 3> b_{Eigen::Vector2d(5, 5), Eigen::Vector2d(6, 5), Eigen::Vector2d(5.5, 5.2)};
};

Parametrisation free_variables(Index n) {
  Parametrisation p;
  p.map = SparseMatrix(kLinkParameters, n);
  p.offset = Vector::Zero(kLinkParameters);
  p.lower = Vector::Constant(n, -1e20);
  p.upper = Vector::Constant(n, 1e20);
  p.linear.matrix = Matrix(0, n);
  p.start = Vector::Zero(n);
  for (Index i = 0; i < n; ++i) p.variable_names.push_back("x" + std::to_string(i));
  return p;
}

}  // namespace

TEST_CASE("optimization: ipopt takes a sparse constraint Jacobian, and a pattern that changes is an error") {
  const EnclosingCircles objective;
  const Problem problem(free_variables(4), objective);
  CHECK(problem.nonlinear_jacobian_nonzeros() == 18);  // 3 per row, not 5
  const auto ipopt = PluginRegistry().create_solver("ipopt", {});
  const SolverResult summary = ipopt->solve(problem);
  REQUIRE(is_success(summary.status));
  // The larger circle is the first triangle's circumcircle: centre (1, 0.41667), R^2 = 1.17361.
  const double centre_y = (1.5 * 1.5 - 1) / (2 * 1.5);
  CHECK(summary.x[4] == doctest::Approx(1 + centre_y * centre_y).epsilon(1e-8));
  CHECK(summary.x[0] == doctest::Approx(1).epsilon(1e-7));
  CHECK(summary.x[1] == doctest::Approx(centre_y).epsilon(1e-7));

  const EnclosingCircles shifting(true);
  const Problem bad(free_variables(4), shifting);
  CHECK_THROWS_WITH_AS(PluginRegistry().create_solver("ipopt", {})->solve(bad),
                       doctest::Contains("changed its sparsity pattern: it must not depend on x"), PluginError);
}

TEST_CASE("optimization: the kernel's status: converged only when certified, stalled without progress") {
  Certificate certified, open;
  certified.available = certified.terms_given = true;
  certified.gap = 1e-9;
  open = certified;
  open.gap = 0.4;
  Certificate none;  // an objective without certificate terms
  CHECK(judged_status(SolverStatus::acceptable, certified, 10, 5) == SolverStatus::converged);
  CHECK(judged_status(SolverStatus::converged, open, 10, 5) == SolverStatus::uncertified);
  CHECK(judged_status(SolverStatus::converged, open, 10, 10) == SolverStatus::stalled);
  CHECK(judged_status(SolverStatus::converged, open, 10, 11) == SolverStatus::stalled);
  CHECK(judged_status(SolverStatus::converged, none, 10, 5) == SolverStatus::converged);
  CHECK(judged_status(SolverStatus::acceptable, none, 10, 10) == SolverStatus::stalled);
  CHECK(judged_status(SolverStatus::iteration_limit, certified, 10, 5) == SolverStatus::iteration_limit);

  // Each solver claims convergence; none is certified. max/slsqp is the reproduction
  // (it stops at its start); the other two (harmonic/ccsaq, torque/mma) take 20 to 200 s,
  // so rms/mma at 101 samples stands in for them (uncertified, gap 2e-3).
  struct Case {
    const char* objective;
    const char* algorithm;
    Index samples;
  };
  for (const Case& c : {Case{"max", "slsqp", 1001}, Case{"rms", "mma", 101}}) {
    OptimizationRequest request = test::paper_request("sevenpoint", c.objective, "nlopt");
    request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), c.samples);
    request.solver_options = {{"algorithm", c.algorithm}};
    request.model_options = {{"nonnegative", "true"}};
    const OptimizationResult r = optimize(PluginRegistry(), request);
    INFO(c.objective, " ", c.algorithm, ": ", r.summary.brief(), " | ", r.certificate.describe());
    CHECK(is_success(r.solver_status));
    CHECK_FALSE(is_success(r.summary.status));
    CHECK((r.summary.status == SolverStatus::uncertified || r.summary.status == SolverStatus::stalled));
    CHECK((r.summary.status == SolverStatus::stalled) == !(r.optimized_objective < r.start.objective));
    CHECK(r.summary.message.find("cfw: not converged") != std::string::npos);
  }
}

TEST_CASE("optimization: the start is the robot as given, or the nearest non-negative design") {
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", "ipopt");
  request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), 101);
  request.solver_options = {{"max_iter", "0"}};  // the start is what is checked here
  const OptimizationResult signed_masses = optimize(PluginRegistry(), request);
  CHECK(signed_masses.start.original_in_design_space);
  CHECK(signed_masses.start.objective == doctest::Approx(signed_masses.original_objective).epsilon(1e-12));
  for (double d : signed_masses.start.link_distance) CHECK(d <= 1e-12);

  request.model_options = {{"nonnegative", "true"}};
  const OptimizationResult nonnegative = optimize(PluginRegistry(), request);
  const StartPoint& start = nonnegative.start;
  CHECK_FALSE(start.original_in_design_space);
  REQUIRE(start.link_distance.size() == 6);
  for (double d : start.link_distance) CHECK((d > 1e-6 && d < 1));  // every PUMA link needs a negative mass
  CHECK(start.x.minCoeff() >= 0);
  const auto model = PluginRegistry().create_model("sevenpoint", request.model_options);
  const Parametrisation p = model->parametrise(request.robot);
  const Vector original = request.robot.inertial_parameters();
  CHECK(start.objective == doctest::Approx(nonnegative.summary.initial_objective).epsilon(1e-12));  // where ipopt began
  // The total mass of every link is the original's (the model's linear rows, held by the fit).
  const Vector masses = p.linear.matrix * start.x;
  for (Index i = 0; i < 6; ++i) CHECK(masses[i] == doctest::Approx(request.robot.links[i].mass).epsilon(1e-9));
  // The fit depends on the parametrisation and the original alone.
  const StartPoint again = nearest_design(p, original);
  CHECK((again.x - start.x).norm() <= 1e-12 * start.x.norm());
}

TEST_CASE("optimization steps: load_plugins loads the evaluated objective; design_space and link_designs round-trip") {
  const PluginRegistry registry;
  OptimizationRequest request = test::paper_request("sevenpoint", "rms", "ipopt");
  request.evaluation = Evaluation::direct;
  const LoadedPlugins direct = load_plugins(registry, request);
  REQUIRE(direct.entries.size() == 3);
  CHECK(direct.entries[1].info.name == "rms_direct");
  CHECK(direct.objective_plugin.rfind("objective rms_direct (", 0) == 0);
  CHECK(direct.model_plugin.rfind("model sevenpoint (", 0) == 0);

  const Regressor regressor(request.robot, request.trajectory);
  const ReactionModel reactions(regressor);
  const auto model = registry.create_model("sevenpoint", {});
  const DesignSpace space =
      design_space(parametrise(*model, "model sevenpoint", request.robot), reactions, request.robot.inertial_parameters());
  // The paper's signed problem has flat directions (the scaled reduction); the start maps back.
  REQUIRE(space.reduction.has_value());
  CHECK(space.pinned_directions() > 0);
  CHECK(space.solved.variable_count() + space.pinned_directions() == space.model.variable_count());
  Vector with_auxiliary(space.solver_start.size() + 2);
  with_auxiliary << space.solver_start, 3.5, -1;
  const Vector point = space.model_point(with_auxiliary);
  REQUIRE(point.size() == space.model.variable_count() + 2);
  CHECK((point.head(space.model.variable_count()) - space.start.x).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(point.tail(2) == Vector(with_auxiliary.tail(2)));
  // At the start (equimomental) every link is the robot's own.
  const std::vector<LinkDesign> links = link_designs(*model, "model sevenpoint", request.robot, space.model, space.start.x);
  REQUIRE(links.size() == 6);
  const Vector original = request.robot.inertial_parameters();
  for (Index i = 0; i < 6; ++i) {
    CHECK((links[i].parameters - original.segment<10>(i * kLinkParameters)).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(links[i].point_masses.size() == 7);
  }
}

TEST_CASE("optimization steps: solve_once measures what the kernel reports; judge overrules a claim at the start") {
  const PluginRegistry registry;
  const OptimizationRequest request = test::paper_request("sevenpoint", "rms", "ipopt");
  const Regressor regressor(request.robot, request.trajectory);
  const Parametrisation parametrisation = registry.create_model("sevenpoint", {{"nonnegative", "true"}})->parametrise(request.robot);
  const auto objective = test::composed(registry.create_objective("rms", {}), regressor, parametrisation);
  Problem problem(parametrisation, *objective, "objective rms", parametrisation.start);
  const auto solver = registry.create_solver("ipopt", {});
  problem.objective(problem.start());  // before the solve: not observed
  long observed = 0;
  double last = 0;
  SolveLimits limits;
  limits.on_evaluation = [&](long evaluation, double value) {
    CHECK(evaluation == ++observed);
    last = value;
  };
  SolverSummary summary = solve_once(*solver, "solver ipopt", problem, limits);
  REQUIRE(is_success(summary.status));
  // Every objective value of the solve (the lifted ones too), numbered from 1; none after it.
  CHECK(observed == summary.evaluations.objective);
  CHECK(last > 0);
  problem.objective(problem.start());
  CHECK(observed == summary.evaluations.objective);
  CHECK(summary.solver == "ipopt");
  CHECK(summary.evaluations.objective > 0);
  CHECK(summary.evaluations.gradient > 0);
  CHECK(summary.seconds > 0);
  CHECK(summary.x.size() == problem.variable_count());
  // The kernel's verdict: the solver's optimum certifies; the start claimed as converged does not.
  summary.initial_objective = problem.objective(problem.start());
  Certificate certificate;
  CHECK(judge(summary, certificate, problem, *objective, "objective rms") == SolverStatus::converged);
  CHECK(summary.status == SolverStatus::converged);
  CHECK(certificate.certified());
  CHECK(summary.objective == doctest::Approx(problem.objective(summary.x)).epsilon(1e-15));
  SolverSummary at_start;
  at_start.status = SolverStatus::converged;
  at_start.x = problem.start();
  at_start.initial_objective = summary.initial_objective;
  CHECK(judge(at_start, certificate, problem, *objective, "objective rms") == SolverStatus::converged);
  CHECK(at_start.status == SolverStatus::stalled);
  CHECK(at_start.message.find("is not below the start's") != std::string::npos);
}

namespace {

// f(phi) = 1/2 phi^T Q phi + c^T phi over the inertial parameters: a stand-in objective plugin
// whose value and gradient at any phi are known in closed form.
class QuadraticInPhi final : public Objective {
 public:
  QuadraticInPhi(Matrix q, Vector c) : q_(std::move(q)), c_(std::move(c)) {}
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& phi) const override { return 0.5 * phi.dot(q_ * phi) + c_.dot(phi); }
  Vector gradient(const VectorRef& phi) const override { return q_ * phi + c_; }

 private:
  Matrix q_;
  Vector c_;
};

}  // namespace

TEST_CASE("composed objective: dense link runs, the sparse map and the explicit product agree; a new point gets its own phi") {
  // Two links; variables 0-3 move link 0, 4-8 link 1, and column 2 is empty (it joins its run).
  const Index links = 2, variables = 9, np = links * kLinkParameters;
  Matrix dense = Matrix::Zero(np, variables);
  for (Index c = 0; c < variables; ++c) {
    if (c == 2) continue;
    const Index link = c < 4 ? 0 : 1;
    for (Index r = 0; r < kLinkParameters; ++r)
      dense(link * kLinkParameters + r, c) = std::sin(1.0 + 3.0 * static_cast<double>(r) + 7.0 * static_cast<double>(c));
  }
  const Matrix a = Matrix::Random(np, np), q = a.transpose() * a + Matrix::Identity(np, np);
  const Vector c = Vector::LinSpaced(np, -1.0, 2.0);
  const QuadraticInPhi inner(q, c);
  const auto expected_value = [&](const Matrix& map, const Vector& offset, const Vector& x) {
    return inner.value(map * x + offset);
  };
  const auto expected_gradient = [&](const Matrix& map, const Vector& offset, const Vector& x) {
    return Vector(map.transpose() * inner.gradient(map * x + offset));
  };
  // The runs path (every column in one link) and the sparse path (column 5 also moves link 0).
  Matrix spanning = dense;
  spanning(3, 5) = 0.25;
  for (const Matrix& map : {dense, spanning}) {
    CAPTURE(map(3, 5));
    Parametrisation p;
    p.map = map.sparseView();
    p.offset = Vector::LinSpaced(np, 0.5, 1.5);
    QuadraticInPhi plugin(q, c);
    const ComposedObjective composed(plugin, p);
    const Vector x1 = Vector::LinSpaced(variables, -2.0, 3.0), x2 = 1.5 * x1 + Vector::Ones(variables);
    // value at x1, then gradient and value at x2, then gradient at x1: each is its own point's.
    CHECK(composed.value(x1) == doctest::Approx(expected_value(map, p.offset, x1)).epsilon(1e-13));
    const Vector g2 = composed.gradient(x2);
    CHECK((g2 - expected_gradient(map, p.offset, x2)).norm() <= 1e-12 * g2.norm());
    CHECK(composed.value(x2) == doctest::Approx(expected_value(map, p.offset, x2)).epsilon(1e-13));
    const Vector g1 = composed.gradient(x1);
    CHECK((g1 - expected_gradient(map, p.offset, x1)).norm() <= 1e-12 * g1.norm());
    CHECK((composed.lift(x2) - (map * x2 + p.offset)).norm() <= 1e-13 * x2.norm());
    CHECK(std::abs(g1[2]) == 0.0);  // the empty column
  }
}

TEST_CASE("optimization: ipopt's working set solves over all the variables when a restricted round fails") {
  // A warm start (Problem's model_start) with link 1's seven masses at 0, their lower bound: the
  // working set holds them there, so the first round cannot meet link 1's total-mass row (>= its
  // original mass) and fails; the solve must then start again over all the variables.
  const PluginRegistry registry;
  const Robot robot = default_robot();
  const Trajectory trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, 3.14159, 10}), 101);
  const Regressor regressor(robot, trajectory);
  const Parametrisation p = registry.create_model("sevenpoint", {{"nonnegative", "true"}})->parametrise(robot);
  const auto objective = test::composed(registry.create_objective("rms", {}), regressor, p);
  Vector start = p.start.cwiseMax(p.lower);
  start.head(7).setZero();
  REQUIRE(p.linear.matrix.row(0).head(7).sum() == 7);  // the row is link 1's total mass ...
  REQUIRE(p.linear.lower[0] > 0);                      // ... and 0 is below its limit
  Problem problem(p, *objective, "objective rms", start);  // solve_once sets its time limit
  const auto solve = [&](const std::string& working_set) {
    const auto solver = registry.create_solver("ipopt", {{"formulation", "lifted"}, {"working_set", working_set}});
    SolverSummary summary = solve_once(*solver, "solver ipopt", problem, SolveLimits{});
    summary.initial_objective = problem.objective(problem.start());
    Certificate certificate;
    judge(summary, certificate, problem, *objective, "objective rms");
    INFO("working_set=" << working_set << ": " << summary.brief() << "; " << certificate.describe());
    CHECK(summary.status == SolverStatus::converged);
    CHECK(certificate.certified());
    CHECK(summary.constraint_violation < 1e-7);
    return summary;
  };
  const SolverSummary rounds = solve("on"), full = solve("off");
  CHECK(rounds.message.find("Working set: round 1 ended ") != std::string::npos);
  CHECK(rounds.message.find("; solved over all the variables instead.") != std::string::npos);
  CHECK(rounds.objective == doctest::Approx(full.objective).epsilon(1e-8));
}
