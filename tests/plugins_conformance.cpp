// The SDK's conformance checks (cfw/conformance.hpp): every in-tree plugin passes them, and the
// defects of deliberately broken plugins are reported, each naming the plugin and the check.
#include "support.hpp"

#include <cfw/conformance.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <random>

using namespace cfw;
namespace conformance = cfw::conformance;

namespace {

std::string fixture(const char* dir) { return std::string(CFW_FIXTURE_DIR) + "/" + dir; }

bool mentions(const std::vector<conformance::Finding>& findings, const std::string& text) {
  return std::any_of(findings.begin(), findings.end(),
                     [&](const conformance::Finding& f) { return f.message.find(text) != std::string::npos; });
}

// Points for the cloud model: the vertices of a box around each link's COM and six random points
// (rank 10, so every link is representable).
std::string cloud_points(const Robot& robot) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::string text = "links:\n";
  for (const Link& link : robot.links) {
    text += "  - points:\n";
    for (int v = 0; v < 14; ++v) {
      const Vector3 p = v < 8 ? Vector3(link.com + 0.3 * Vector3(v & 1 ? 1 : -1, v & 2 ? 1.2 : -1.2, v & 4 ? 0.8 : -0.8))
                              : Vector3(link.com + Vector3(u(rng), u(rng), u(rng)));
      text += fmt::format("      - [{:.17g}, {:.17g}, {:.17g}]\n", p.x(), p.y(), p.z());
    }
  }
  const auto path = test::fresh_directory("conformance") / "points.yaml";
  test::write_file(path, text);
  return path.string();
}

struct Case {
  PluginKind kind;
  std::string name;
  OptionAssignments options;
};

// Every plugin found beside libcfw, with the options it needs, and some variants.
std::vector<Case> in_tree_cases(const PluginRegistry& registry) {
  std::vector<std::string> objectives;
  for (const auto& entry : registry.list(PluginKind::objective)) objectives.push_back(entry.info.name);
  const auto has = [&](const std::string& name) {
    return std::find(objectives.begin(), objectives.end(), name) != objectives.end();
  };
  std::vector<Case> cases;
  for (const auto& entry : registry.list_all()) {
    Case c{entry.info.kind, entry.info.name, {}};
    if (c.name == "cloud") c.options = {{"points", cloud_points(default_robot())}};
    if (c.name == "counterweight")
      c.options = {{"mounts", test::source_path("plugins/models/counterweight/puma560_mounts.yaml")}, {"budget", "2"}};
    if (c.name == "density") c.options = {{"region", "paper_box"}, {"resolution", "0.25"}};
    if (c.name == "sum") c.options = {{"terms", has("max") ? "rms:1,max:0.5" : "rms:1"}};
    cases.push_back(c);
  }
  cases.push_back({PluginKind::model, "sevenpoint", {{"nonnegative", "true"}}});
  cases.push_back({PluginKind::objective, "rms", {{"moment", "constraint"}}});
  for (const char* algorithm : {"mma", "ccsaq", "cobyla", "auglag"})
    cases.push_back({PluginKind::solver, "nlopt", {{"algorithm", algorithm}}});
  return cases;
}

// A model whose start point is 10 % off the robot, and which forgets the columns of its empty
// linear-constraint matrix when asked to.
class OffStartModel final : public Model {
 public:
  explicit OffStartModel(bool forget_columns) : forget_columns_(forget_columns) {}
  Parametrisation parametrise(const Robot& robot) override {
    const Index rows = robot.joint_count() * kLinkParameters;
    Parametrisation p;
    p.map = Matrix::Identity(rows, rows).sparseView();
    p.offset = Vector::Zero(rows);
    p.lower = Vector::Constant(rows, -1e4);
    p.upper = Vector::Constant(rows, 1e4);
    p.linear.matrix = forget_columns_ ? Matrix() : Matrix(0, rows);
    p.start = 1.1 * robot.inertial_parameters();
    return p;
  }
  std::vector<PointMass> point_masses(const VectorRef&, Index) const override { return {}; }

 private:
  bool forget_columns_;
};

// f(x) = |x|^2 / 2, right derivatives, but each evaluation adds to what the next one returns.
class ForgetfulObjective final : public Objective {
 public:
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override { return 0.5 * x.squaredNorm() + 1e-6 * calls_++; }
  Vector gradient(const VectorRef& x) const override { return x; }

 private:
  mutable int calls_ = 0;
};

// Constraints c = (x_0^2, x_1) with a sparse Jacobian that is off by 1e-3 in (0, 0), or whose
// pattern gains an explicit zero at every x_0 but the first one it was asked about.
class SparseObjective final : public Objective {
 public:
  explicit SparseObjective(bool wrong_value) : wrong_value_(wrong_value) {}
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override { return 0.5 * x.squaredNorm(); }
  Vector gradient(const VectorRef& x) const override { return x; }
  NonlinearConstraintBounds constraint_bounds() const override {
    return {Vector::Constant(2, -1e9), Vector::Constant(2, 1e9)};
  }
  Vector constraints(const VectorRef& x) const override { return Eigen::Vector2d(x[0] * x[0], x[1]); }
  Matrix constraint_jacobian(const VectorRef& x) const override {
    Matrix j = Matrix::Zero(2, x.size());
    j(0, 0) = 2 * x[0];
    j(1, 1) = 1;
    return j;
  }
  bool has_sparse_jacobian() const override { return true; }
  SparseRowMatrix sparse_constraint_jacobian(const VectorRef& x) const override {
    SparseRowMatrix j(2, x.size());
    j.insert(0, 0) = 2 * x[0] + (wrong_value_ ? 1e-3 : 0);
    if (!first_) first_ = x[0];
    if (!wrong_value_ && x[0] != *first_) j.insert(0, 1) = 0;
    j.insert(1, 1) = 1;
    j.makeCompressed();
    return j;
  }

 private:
  bool wrong_value_;
  mutable std::optional<double> first_;
};

// Declares every capability, but only minimises the objective over the bounds: one step
// x = clamp(start - gradient), exact for the reference problems' f = |x - c|^2 / 2.
class IgnoresConstraints final : public Solver {
 public:
  SolverResult solve(const Problem& problem) override {
    SolverResult summary;
    summary.status = SolverStatus::converged;
    summary.x = (problem.start() - problem.gradient(problem.start())).cwiseMax(problem.lower()).cwiseMin(problem.upper());
    return summary;
  }
};

class Silent final : public Solver {
 public:
  explicit Silent(const Options&) {}
  static PluginInfo info() { return {PluginKind::solver, "silent", "1.0.0", "a solver that does nothing", {}, ""}; }
  SolverResult solve(const Problem&) override { return {}; }
};

// min s subject to |x|^2 - s <= 0: an epigraph whose auxiliary_start is `slack` above the
// smallest feasible s (0: the contract).
class LooseEpigraph final : public Objective {
 public:
  explicit LooseEpigraph(double slack) : slack_(slack) {}
  void prepare(const ReactionModel& reactions) override { nx_ = reactions.variable_count(); }
  Index auxiliary_count() const override { return 1; }
  Vector auxiliary_lower() const override { return Vector::Zero(1); }
  Vector auxiliary_upper() const override { return Vector::Constant(1, 1e300); }
  Vector auxiliary_start(const VectorRef& x) const override { return Vector::Constant(1, x.squaredNorm() + slack_); }
  double value(const VectorRef& x) const override { return x[nx_]; }
  Vector gradient(const VectorRef& x) const override { return Vector::Unit(x.size(), nx_); }
  NonlinearConstraintBounds constraint_bounds() const override {
    return {Vector::Constant(1, -1e300), Vector::Zero(1)};
  }
  Vector constraints(const VectorRef& x) const override {
    return Vector::Constant(1, x.head(nx_).squaredNorm() - x[nx_]);
  }
  Matrix constraint_jacobian(const VectorRef& x) const override {
    Matrix j(1, x.size());
    j << 2 * x.head(nx_).transpose(), -1;
    return j;
  }

 private:
  double slack_;
  Index nx_ = 0;
};

}  // namespace

TEST_CASE("conformance: every in-tree plugin passes, with its derivatives measured") {
  const PluginRegistry registry;
  const auto cases = in_tree_cases(registry);
  std::vector<std::string> names;
  for (const Case& c : cases) names.push_back(to_string(c.kind) + "/" + c.name);
  for (const char* core : {"model/sevenpoint", "objective/rms", "solver/ipopt", "solver/nlopt"})
    CHECK(std::find(names.begin(), names.end(), core) != names.end());

  for (const Case& c : cases) {
    const conformance::Report report = conformance::check_plugin(registry, c.kind, c.name, c.options);
    INFO(to_string(c.kind), " ", c.name, " ", c.options.size(), " options\n", report.text());
    CHECK(report.passed());
    if (c.kind == PluginKind::objective) {
      // The gradient was compared at the start and three random points, within the tolerance.
      const auto gradient = std::find_if(report.measurements.begin(), report.measurements.end(),
                                         [](const conformance::Measurement& m) { return m.quantity == "gradient"; });
      REQUIRE(gradient != report.measurements.end());
      CHECK(gradient->points == 4);
      CHECK(gradient->max_relative_error <= gradient->tolerance);
    }
  }
}

TEST_CASE("conformance: a wrong gradient, wrong sizes and a short solution are reported by name") {
  // The registry loads these fixtures without complaint: only the conformance checks see the defects.
  const PluginRegistry registry({fixture("broken")});

  const conformance::Report objective = conformance::check_plugin(registry, PluginKind::objective, "wrong_gradient");
  INFO(objective.text());
  CHECK_FALSE(objective.passed());
  const auto gradient = objective.find("gradient");
  REQUIRE(gradient.size() == 1);
  CHECK(gradient[0].plugin == "objective wrong_gradient");
  CHECK(gradient[0].message.find("entry (0, 0)") != std::string::npos);  // the 5 % error is in x_0
  const auto jacobian = objective.find("constraint jacobian");
  REQUIRE(jacobian.size() == 1);
  CHECK(jacobian[0].message.find("entry (0, 1)") != std::string::npos);
  CHECK(objective.find("constraint hessian").empty());  // right, and measured
  for (const auto& m : objective.measurements)
    if (m.quantity == "gradient") CHECK(m.max_relative_error > 1e-3);
  const auto options = objective.find("options");
  CHECK(mentions(options, "option 'mode' has no help text"));
  CHECK(mentions(options, "option 'mode': default 'fast' is not one of its choices (slow, exact)"));
  CHECK(mentions(options, "option 'flag': default 'maybe' does not parse as bool"));
  CHECK(mentions(options, "option 'Bad-Name': the name is not valid"));
  CHECK(options.size() == 4);

  const conformance::Report model = conformance::check_plugin(registry, PluginKind::model, "wrong_sizes");
  INFO(model.text());
  CHECK(mentions(model.find("dimensions"), "map rows (10 per link) has size 59, expected 60"));
  CHECK(mentions(model.find("dimensions"), "variable_names has size 61, expected 60"));

  const conformance::Report solver = conformance::check_plugin(registry, PluginKind::solver, "short_x");
  INFO(solver.text());
  const auto sizes = solver.find("dimensions");
  REQUIRE_FALSE(sizes.empty());
  CHECK(sizes.size() == solver.findings.size());
  CHECK(mentions(sizes, "solve() on the reference problem 'bounds' returned x of size 5, expected 6"));

  // An objective the host model cannot be set up for is reported, not thrown.
  conformance::Settings settings;
  settings.model = "no_such_model";
  const auto setup = conformance::check_plugin(PluginRegistry(), PluginKind::objective, "rms", {}, settings);
  CHECK(mentions(setup.find("setup"), "unknown model 'no_such_model'"));
  CHECK(mentions(conformance::check_plugin(PluginRegistry(), PluginKind::solver, "snopt").find("info"),
                 "unknown solver 'snopt'"));
}

TEST_CASE("conformance: names, info, option tables and descriptors") {
  CHECK(conformance::valid_name("sevenpoint"));
  CHECK(conformance::valid_name("peak_moment2"));
  for (const char* bad : {"", "Rms", "2point", "peak-moment", "a b", "_x", "x.y"}) CHECK_FALSE(conformance::valid_name(bad));

  PluginInfo info{PluginKind::model, "Bad Name", "", "", {}, ""};
  auto report = conformance::check_info(info, PluginKind::objective, "/x/cfw_objective_other.so");
  INFO(report.text());
  CHECK(mentions(report.find("info"), "declares kind model, expected objective"));
  CHECK(mentions(report.find("info"), "name 'Bad Name' is not valid"));
  CHECK(mentions(report.find("info"), "no version"));
  CHECK(mentions(report.find("info"), "no summary"));
  CHECK(mentions(report.find("info"), "the file should be named cfw_objective_Bad Name.so"));

  info = {PluginKind::solver, "fine", "1.0.0", "a solver", {}, "fine"};
  info.options = {{"empty_choice", OptionType::choice, "", "a choice of nothing", {}},
                  {"twice", OptionType::choice, "a", "a choice listed twice", {"a", "a"}},
                  {"real", OptionType::real, "1e", "not a number", {}},
                  {"list", OptionType::real_list, "1,,2", "not a list", {}},
                  {"count", OptionType::integer, "1.5", "not an integer", {}},
                  {"required_bool", OptionType::boolean, "", "no default", {}},
                  {"required_list", OptionType::real_list, "", "required: allowed", {}},
                  {"text", OptionType::text, "x", "with choices", {"x"}},
                  {"twice", OptionType::text, "", "declared twice", {}}};
  report = conformance::check_info(info, PluginKind::solver, "/x/cfw_solver_fine.so");
  INFO(report.text());
  const auto options = report.find("options");
  CHECK(report.find("info").empty());
  CHECK(mentions(options, "option 'empty_choice' is a choice but lists no choices"));
  CHECK(mentions(options, "option 'twice' lists a choice twice"));
  CHECK(mentions(options, "option 'real': default '1e' does not parse as real"));
  CHECK(mentions(options, "option 'list': default '1,,2' does not parse as real list"));
  CHECK(mentions(options, "option 'count': default '1.5' does not parse as int"));
  CHECK(mentions(options, "option 'required_bool' is a bool without a default"));
  CHECK_FALSE(mentions(options, "required_list"));
  CHECK(mentions(options, "option 'text' is a string but lists choices"));
  CHECK(mentions(options, "option 'twice' is declared twice"));
  CHECK(options.size() == 9);  // empty_choice also has its default outside its (no) choices

  PluginDescriptor descriptor = detail::make_descriptor<PluginKind::solver, Silent>();
  CHECK(conformance::check_descriptor(descriptor, PluginKind::solver).passed());
  descriptor.api_version = kPluginApiVersion + 1;
  descriptor.create_model = [](const Options&) -> Model* { return nullptr; };
  report = conformance::check_descriptor(descriptor, PluginKind::solver);
  INFO(report.text());
  CHECK(mentions(report.find("descriptor"), fmt::format("API version {}, expected {}", kPluginApiVersion + 1, kPluginApiVersion)));
  CHECK(mentions(report.find("descriptor"), "must set exactly the solver factory (model true, objective false, solver true)"));
  CHECK(mentions(conformance::check_descriptor(descriptor, PluginKind::model).find("descriptor"), "kind solver, expected model"));
}

TEST_CASE("conformance: model start points, history-dependent objectives, sparse Jacobians, solvers ignoring constraints") {
  const Robot robot = default_robot();
  OffStartModel off(false);
  auto report = conformance::check_model("model off", off, robot);
  INFO(report.text());
  CHECK(mentions(report.find("values"), "differs from link 1's inertial parameters by 0.1 (relative)"));
  OffStartModel forgetful_model(true);
  CHECK(mentions(conformance::check_model("model off", forgetful_model, robot).find("dimensions"),
                 "linear.matrix columns (use Matrix(0, variables) for no constraints) has size 0, expected 60"));

  // Objectives checked directly, on the sevenpoint parametrisation of the PUMA.
  const PluginRegistry registry;
  const auto model = registry.create_model("sevenpoint", {});
  Parametrisation p;
  REQUIRE(conformance::check_model("model sevenpoint", *model, robot, &p).passed());
  const Regressor regressor(robot, default_trajectory(6));
  const ReactionModel reactions(regressor);
  ForgetfulObjective forgetful;
  report = conformance::check_objective("objective forgetful", forgetful, reactions, p);
  INFO(report.text());
  CHECK(mentions(report.find("values"), "evaluations must not depend on history"));

  SparseObjective sparse_value(true), sparse_pattern(false);
  CHECK(mentions(conformance::check_objective("objective sparse", sparse_value, reactions, p).find("constraint jacobian"),
                 "sparse_constraint_jacobian() differs from constraint_jacobian() at the start point, entry (0, 0)"));
  CHECK(mentions(conformance::check_objective("objective sparse", sparse_pattern, reactions, p).find("constraint jacobian"),
                 "the pattern of sparse_constraint_jacobian() at point 1 differs from the start point's (3 and 2 "
                 "entries)"));

  // Derivatives alone, at given points, with the measured error reported.
  const auto rms = test::composed(registry.create_objective("rms", {}), regressor, p);
  report = conformance::check_derivatives("objective rms", *rms, {p.start, 1.1 * p.start});
  INFO(report.text());
  CHECK(report.passed());
  REQUIRE(report.measurements.size() == 2);  // gradient and Hessian
  for (const auto& m : report.measurements) {
    CHECK(m.points == 2);
    CHECK(m.max_relative_error < 1e-6);
  }

  IgnoresConstraints ignores;
  report = conformance::check_solver("solver ignores", ignores);
  INFO(report.text());
  CHECK(mentions(report.find("solve"), "on the reference problem 'bounds, linear inequality' the solver reports converged at "
                                       "a point violating the constraints by 2"));
  CHECK(mentions(report.find("solve"), "reference problem 'bounds, nonlinear inequality'"));
  CHECK_FALSE(mentions(report.findings, "'bounds' "));  // bounds it does handle

  // A solver that declares bounds only is given no constrained problem; one that throws is reported.
  const auto bounds_only = PluginRegistry({fixture("bounds_only")}).create_solver("bounds_only", {});
  report = conformance::check_solver("solver bounds_only", *bounds_only);
  INFO(report.text());
  CHECK(report.findings.size() == 2);
  CHECK(mentions(report.find("solve"), "solve() on the reference problem 'no constraints' threw: fixture solver bounds_only was called"));
  CHECK(mentions(report.find("solve"), "reference problem 'bounds' threw"));
}

TEST_CASE("conformance: certificate terms, auxiliary starts and working sets are held to their contracts") {
  // rms with certificate weights x1.5: above f at every point, and not equal at its own.
  const conformance::Report wrong = conformance::check_plugin(PluginRegistry({fixture("wrong_certificate")}),
                                                              PluginKind::objective, "wrong_certificate");
  INFO(wrong.text());
  const auto certificate = wrong.find("certificate");
  REQUIRE(certificate.size() == 1);
  CHECK(certificate[0].plugin == "objective wrong_certificate");
  CHECK(mentions(certificate, "must be equal at the point they are given for"));
  CHECK(wrong.findings.size() == 1);  // its value and derivatives are rms's

  // A working set that grows at every call never settles.
  const conformance::Report settles = conformance::check_plugin(PluginRegistry({fixture("never_settles")}),
                                                                PluginKind::objective, "never_settles");
  INFO(settles.text());
  CHECK(mentions(settles.find("working set"), "still changes the working set after 30 calls at the same point"));

  // An auxiliary start above the smallest feasible value.
  const Robot robot = default_robot();
  const auto model = PluginRegistry().create_model("sevenpoint", {});
  Parametrisation p;
  REQUIRE(conformance::check_model("model sevenpoint", *model, robot, &p).passed());
  const Regressor regressor(robot, cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, 3.14, 10}), 11));
  const ReactionModel reactions(regressor);
  LooseEpigraph tight(0), loose(0.5);
  CHECK(conformance::check_objective("objective tight", tight, reactions, p).find("auxiliary start").empty());
  const conformance::Report report = conformance::check_objective("objective loose", loose, reactions, p);
  INFO(report.text());
  CHECK(mentions(report.find("auxiliary start"), "is not the smallest feasible value: auxiliary 0 lowered"));
}
