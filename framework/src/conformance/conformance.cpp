// Conformance checks for plugins (cfw/conformance.hpp).
#include "composed_objective.hpp"
#include <cfw/certificate.hpp>
#include <cfw/conformance.hpp>
#include <cfw/dynamics.hpp>
#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/problem.hpp>
#include <cfw/registry_objectives.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace cfw::conformance {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// The sparse constraint Jacobian must equal the dense one up to round-off (relative, per row).
constexpr double kSparseTolerance = 1e-10;

std::string label(PluginKind kind, const std::string& name) { return to_string(kind) + " " + name; }

// Runs `body`; an exception becomes a finding of `check`. Returns whether `body` completed.
template <class Body>
bool guarded(Report& report, const std::string& plugin, const std::string& check, const std::string& what,
             Body&& body) {
  try {
    body();
    return true;
  } catch (const std::exception& e) {
    report.add(plugin, check, fmt::format("{} threw: {}", what, e.what()));
  } catch (...) {
    report.add(plugin, check, fmt::format("{} threw an exception not derived from std::exception", what));
  }
  return false;
}

double max_abs(const Matrix& m) { return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff(); }

// The worst entry of analytic - numeric, relative to the larger of the two matrices (or `floor`).
struct Comparison {
  double error = 0;
  Index row = 0, col = 0;
  double analytic = 0, numeric = 0;
};

Comparison compare(const Matrix& analytic, const Matrix& numeric, double floor) {
  Comparison c;
  if (analytic.size() == 0) return c;
  const double scale = std::max({max_abs(analytic), max_abs(numeric), floor});
  const Matrix difference = (analytic - numeric).cwiseAbs();
  difference.maxCoeff(&c.row, &c.col);
  c.error = difference(c.row, c.col) / scale;
  c.analytic = analytic(c.row, c.col);
  c.numeric = numeric(c.row, c.col);
  return c;
}

// The same, each row relative to itself (constraint rows may carry different units).
Comparison compare_rows(const Matrix& analytic, const Matrix& numeric, double floor) {
  Comparison worst;
  for (Index r = 0; r < analytic.rows(); ++r) {
    Comparison c = compare(analytic.row(r), numeric.row(r), floor);
    if (c.error > worst.error || r == 0) {
      c.row = r;
      worst = c;
    }
  }
  return worst;
}

// The scale of each variable (DerivativeSettings).
Vector scales(const Vector& x, const DerivativeSettings& settings) {
  return x.cwiseAbs().cwiseMax(settings.minimum_scale);
}

// Column j is (F(x + h_j e_j) - F(x - h_j e_j)) / (2 h_j), h_j = step * scale_j.
Matrix central_differences(const std::function<Vector(const Vector&)>& f, const Vector& x,
                           const DerivativeSettings& settings) {
  Matrix jacobian;
  const Vector scale = scales(x, settings);
  for (Index j = 0; j < x.size(); ++j) {
    const double h = settings.step * scale[j];
    Vector plus = x, minus = x;
    plus[j] += h;
    minus[j] -= h;
    const Vector column = (f(plus) - f(minus)) / (plus[j] - minus[j]);
    if (j == 0) jacobian.resize(column.size(), x.size());
    jacobian.col(j) = column;
  }
  return jacobian;
}

// The worst comparison of one derivative over the points.
struct Worst {
  Comparison comparison;
  Index point = -1;
  Index points = 0;
  void update(const Comparison& c, Index at) {
    ++points;
    if (point < 0 || c.error > comparison.error || std::isnan(c.error)) comparison = c, point = at;
  }
};

std::string point_name(Index k) { return k == 0 ? "the start point" : fmt::format("point {}", k); }

void record(Report& report, const std::string& plugin, const std::string& quantity, const Worst& worst,
            const DerivativeSettings& settings) {
  if (worst.points == 0) return;
  const Comparison& c = worst.comparison;
  report.measurements.push_back({plugin, quantity, c.error, settings.tolerance, worst.points});
  if (!(c.error <= settings.tolerance))
    report.add(plugin, quantity,
               fmt::format("max relative error {:.3g} > tolerance {:.3g} at {}, entry ({}, {}): analytic {:.10g}, "
                           "central difference {:.10g}",
                           c.error, settings.tolerance, point_name(worst.point), c.row, c.col, c.analytic, c.numeric));
}

std::string describe(const OptionAssignments& options) {
  if (options.empty()) return "the default options";
  std::vector<std::string> parts;
  for (const auto& [key, value] : options) parts.push_back(key + "=" + value);
  return fmt::format("options {}", fmt::join(parts, ","));
}

// Lower <= upper, no NaN; `what` names the vector pair.
void check_ordered(Report& report, const std::string& plugin, const Vector& lower, const Vector& upper,
                   const std::string& what) {
  for (Index i = 0; i < std::min(lower.size(), upper.size()); ++i)
    if (!(lower[i] <= upper[i])) {
      report.add(plugin, "values", fmt::format("{} {}: lower {} is not <= upper {}", what, i, lower[i], upper[i]));
      return;
    }
}

// The solver reference problems: f(x) = |x - target|^2 / 2 over six variables, each constraint
// type acting on variables of its own so that the solution is known in closed form:
//   bounds               -1 <= x0 <= 1                 target 2        x0* = 1
//   linear inequality    x1 + x2 <= 1                  targets 1.5     x1* = x2* = 0.5
//   linear equality      x3 - x4 = 1                   targets 0       x3* = 0.5, x4* = -0.5
//   nonlinear inequality x5^2 <= 0.25                  target 2        x5* = 0.5
// Without a constraint its variables sit at their targets.
constexpr Index kReferenceVariables = 6;

class ReferenceObjective final : public Objective {
 public:
  explicit ReferenceObjective(bool nonlinear) : nonlinear_(nonlinear) { target_ << 2, 1.5, 1.5, 0, 0, 2; }
  void prepare(const ReactionModel&) override {}
  double value(const VectorRef& x) const override { return 0.5 * (x - target_).squaredNorm(); }
  Vector gradient(const VectorRef& x) const override { return x - target_; }
  bool has_hessian() const override { return true; }
  Matrix hessian(const VectorRef& x) const override { return Matrix::Identity(x.size(), x.size()); }
  NonlinearConstraintBounds constraint_bounds() const override {
    if (!nonlinear_) return {};
    return {Vector::Constant(1, -kInfinity), Vector::Constant(1, 0.25)};
  }
  Vector constraints(const VectorRef& x) const override {
    return nonlinear_ ? Vector::Constant(1, x[5] * x[5]) : Vector();
  }
  Matrix constraint_jacobian(const VectorRef& x) const override {
    Matrix j = Matrix::Zero(nonlinear_ ? 1 : 0, x.size());
    if (nonlinear_) j(0, 5) = 2 * x[5];
    return j;
  }
  Matrix constraint_hessian(const VectorRef& x, const VectorRef& multipliers) const override {
    Matrix h = Matrix::Zero(x.size(), x.size());
    if (nonlinear_) h(5, 5) = 2 * multipliers[0];
    return h;
  }
  const Vector& target() const { return target_; }

 private:
  bool nonlinear_;
  Vector target_ = Vector(kReferenceVariables);
};

struct ReferenceProblem {
  std::string name;
  bool bounds = false, linear = false, equality = false, nonlinear = false;
};

Report solve_reference(const std::string& plugin, Solver& solver, const ReferenceProblem& spec,
                       const Settings& settings) {
  Report report;
  const ReferenceObjective objective(spec.nonlinear);
  Parametrisation p;
  p.map = SparseMatrix(0, kReferenceVariables);
  p.offset = Vector(0);
  p.lower = Vector::Constant(kReferenceVariables, -kInfinity);
  p.upper = Vector::Constant(kReferenceVariables, kInfinity);
  p.start = Vector::Zero(kReferenceVariables);
  Vector solution = objective.target();
  if (spec.bounds) {
    p.lower[0] = -1;
    p.upper[0] = 1;
    solution[0] = 1;
  }
  std::vector<Vector> rows;
  std::vector<double> lower, upper;
  if (spec.linear) {
    Vector row = Vector::Zero(kReferenceVariables);
    row[1] = row[2] = 1;
    rows.push_back(row), lower.push_back(-kInfinity), upper.push_back(1);
    p.linear.names.push_back("x1 + x2 <= 1");
    solution[1] = solution[2] = 0.5;
  }
  if (spec.equality) {
    Vector row = Vector::Zero(kReferenceVariables);
    row[3] = 1, row[4] = -1;
    rows.push_back(row), lower.push_back(1), upper.push_back(1);
    p.linear.names.push_back("x3 - x4 = 1");
    solution[3] = 0.5, solution[4] = -0.5;
  }
  if (spec.nonlinear) solution[5] = 0.5;
  p.linear.matrix = Matrix::Zero(static_cast<Index>(rows.size()), kReferenceVariables);
  for (std::size_t r = 0; r < rows.size(); ++r) p.linear.matrix.row(static_cast<Index>(r)) = rows[r].transpose();
  p.linear.lower = Eigen::Map<const Vector>(lower.data(), static_cast<Index>(lower.size()));
  p.linear.upper = Eigen::Map<const Vector>(upper.data(), static_cast<Index>(upper.size()));
  const Problem problem(p, objective);

  const std::string what = fmt::format("reference problem '{}'", spec.name);
  SolverResult summary;
  if (!guarded(report, plugin, "solve", fmt::format("solve() on the {}", what), [&] { summary = solver.solve(problem); }))
    return report;
  if (summary.x.size() != problem.variable_count()) {
    report.add(plugin, "dimensions",
               fmt::format("solve() on the {} returned x of size {}, expected {}", what, summary.x.size(),
                           problem.variable_count()));
    return report;
  }
  if (!summary.x.allFinite()) {
    report.add(plugin, "solve", fmt::format("solve() on the {} returned a non-finite x", what));
    return report;
  }
  if (!is_success(summary.status)) {
    report.add(plugin, "solve",
               fmt::format("the {} was not solved: status {} ({}){}", what, to_string(summary.status),
                           summary.backend_status, summary.message.empty() ? "" : ": " + summary.message));
    return report;
  }
  const double violation = problem.constraint_violation(summary.x);
  if (!(violation <= settings.feasibility_tolerance))
    report.add(plugin, "solve",
               fmt::format("on the {} the solver reports {} at a point violating the constraints by {:.3g}", what,
                           to_string(summary.status), violation));
  const double distance = (summary.x - solution).cwiseAbs().maxCoeff();
  if (!(distance <= settings.solver_tolerance))
    report.add(plugin, "solve",
               fmt::format("on the {} the solver reports {} at x = [{:.6g}], {:.3g} from the solution [{:.6g}]", what,
                           to_string(summary.status), fmt::join(summary.x, ", "), distance, fmt::join(solution, ", ")));
  return report;
}

Trajectory trajectory_for(const Settings& settings) {
  if (settings.trajectory.sample_count() > 0) return settings.trajectory;
  const std::vector<CycloidalJoint> joints(static_cast<std::size_t>(settings.robot.joint_count()),
                                           CycloidalJoint{0, std::numbers::pi, 10});
  return cycloidal_trajectory(joints, settings.samples);
}

}  // namespace

void Report::add(const std::string& plugin, const std::string& check, const std::string& message) {
  findings.push_back({plugin, check, message});
}

void Report::append(const Report& other) {
  findings.insert(findings.end(), other.findings.begin(), other.findings.end());
  measurements.insert(measurements.end(), other.measurements.begin(), other.measurements.end());
}

std::vector<Finding> Report::find(const std::string& check) const {
  std::vector<Finding> found;
  for (const Finding& f : findings)
    if (f.check == check) found.push_back(f);
  return found;
}

std::string Report::text() const {
  std::string out;
  for (const Finding& f : findings) out += fmt::format("FAIL {} [{}]: {}\n", f.plugin, f.check, f.message);
  for (const Measurement& m : measurements)
    out += fmt::format("{} {}: {} max relative error {:.2g} (tolerance {:.2g}, {} points)\n",
                       m.max_relative_error <= m.tolerance ? "ok  " : "FAIL", m.plugin, m.quantity,
                       m.max_relative_error, m.tolerance, m.points);
  return out;
}

bool valid_name(const std::string& name) {
  if (name.empty() || !(name[0] >= 'a' && name[0] <= 'z')) return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

Report check_info(const PluginInfo& info, PluginKind expected_kind, const std::string& file) {
  Report report;
  const std::string plugin = label(expected_kind, info.name.empty() ? "<unnamed>" : info.name);
  if (info.kind != expected_kind)
    report.add(plugin, "info", fmt::format("info() declares kind {}, expected {}", to_string(info.kind),
                                           to_string(expected_kind)));
  if (!valid_name(info.name))
    report.add(plugin, "info", fmt::format("name '{}' is not valid: a lower-case letter, then lower-case letters, "
                                           "digits and '_'",
                                           info.name));
  if (info.version.empty()) report.add(plugin, "info", "no version");
  if (info.summary.empty()) report.add(plugin, "info", "no summary");
  if (!file.empty()) {
    const std::string expected = fmt::format("cfw_{}_{}.so", to_string(expected_kind), info.name);
    const std::string actual = std::filesystem::path(file).filename().string();
    if (actual != expected)
      report.add(plugin, "info", fmt::format("file {} declares the name '{}': the file should be named {}", file,
                                             info.name, expected));
  }
  if (!info.native_option_prefix.empty() && !valid_name(info.native_option_prefix))
    report.add(plugin, "options", fmt::format("native option prefix '{}' is not a valid name", info.native_option_prefix));

  std::set<std::string> seen;
  for (const OptionSpec& spec : info.options) {
    const std::string option = fmt::format("option '{}'", spec.name);
    if (!valid_name(spec.name)) report.add(plugin, "options", option + ": the name is not valid");
    if (!seen.insert(spec.name).second) report.add(plugin, "options", option + " is declared twice");
    if (spec.help.empty()) report.add(plugin, "options", option + " has no help text");
    if (spec.type == OptionType::choice) {
      if (spec.choices.empty()) report.add(plugin, "options", option + " is a choice but lists no choices");
      if (std::set<std::string>(spec.choices.begin(), spec.choices.end()).size() != spec.choices.size())
        report.add(plugin, "options", option + " lists a choice twice");
      if (std::find(spec.choices.begin(), spec.choices.end(), spec.default_value) == spec.choices.end())
        report.add(plugin, "options", fmt::format("{}: default '{}' is not one of its choices ({})", option,
                                                  spec.default_value, fmt::join(spec.choices, ", ")));
      continue;
    }
    if (!spec.choices.empty())
      report.add(plugin, "options", fmt::format("{} is a {} but lists choices", option, to_string(spec.type)));
    if (spec.default_value.empty()) {
      if (spec.type == OptionType::boolean)
        report.add(plugin, "options", option + " is a bool without a default (only text, int, real and real-list "
                                               "options may be required)");
      continue;
    }
    try {
      (void)Options::parse(plugin, {spec}, {{spec.name, spec.default_value}});
    } catch (const std::exception& e) {
      report.add(plugin, "options", fmt::format("{}: default '{}' does not parse as {}: {}", option, spec.default_value,
                                                to_string(spec.type), e.what()));
    }
  }
  return report;
}

Report check_descriptor(const PluginDescriptor& d, PluginKind expected_kind) {
  Report report;
  std::string plugin = label(expected_kind, "<descriptor>");
  if (d.api_version != kPluginApiVersion)
    report.add(plugin, "descriptor", fmt::format("API version {}, expected {}", d.api_version, kPluginApiVersion));
  if (d.descriptor_size != sizeof(PluginDescriptor) || d.descriptor_alignment != alignof(PluginDescriptor))
    report.add(plugin, "descriptor",
               fmt::format("size {} and alignment {}, expected {} and {}", d.descriptor_size, d.descriptor_alignment,
                           sizeof(PluginDescriptor), alignof(PluginDescriptor)));
  if (d.kind != expected_kind)
    report.add(plugin, "descriptor", fmt::format("kind {}, expected {}", to_string(d.kind), to_string(expected_kind)));
  const bool model = d.create_model != nullptr, objective = d.create_objective != nullptr,
             solver = d.create_solver != nullptr;
  const bool factories = expected_kind == PluginKind::model       ? model && !objective && !solver
                         : expected_kind == PluginKind::objective ? objective && !model && !solver
                                                                  : solver && !model && !objective;
  if (!factories)
    report.add(plugin, "descriptor", fmt::format("must set exactly the {} factory (model {}, objective {}, solver {})",
                                                 to_string(expected_kind), model, objective, solver));
  if (d.info == nullptr) {
    report.add(plugin, "descriptor", "no info function");
    return report;
  }
  PluginInfo info;
  if (!guarded(report, plugin, "descriptor", "info()", [&] { info = d.info(); })) return report;
  if (info.kind != d.kind)
    report.add(label(expected_kind, info.name), "descriptor",
               fmt::format("info() says kind {} but the descriptor says {}", to_string(info.kind), to_string(d.kind)));
  report.append(check_info(info, expected_kind));
  return report;
}

Report check_model(const std::string& plugin, Model& model, const Robot& robot, Parametrisation* out) {
  Report report;
  Parametrisation p;
  if (!guarded(report, plugin, "parametrise", "parametrise()", [&] { p = model.parametrise(robot); })) return report;
  const Index n = robot.joint_count(), nx = p.variable_count();
  const auto size = [&](const std::string& what, Index got, Index expected) {
    if (got != expected) report.add(plugin, "dimensions", fmt::format("{} has size {}, expected {}", what, got, expected));
  };
  if (nx == 0) report.add(plugin, "dimensions", "the parametrisation has no design variables (map has no columns)");
  size("map rows (10 per link)", p.map.rows(), n * kLinkParameters);
  size("offset", p.offset.size(), n * kLinkParameters);
  size("lower", p.lower.size(), nx);
  size("upper", p.upper.size(), nx);
  size("start", p.start.size(), nx);
  size("linear.matrix columns (use Matrix(0, variables) for no constraints)", p.linear.matrix.cols(), nx);
  size("linear.lower", p.linear.lower.size(), p.linear.count());
  size("linear.upper", p.linear.upper.size(), p.linear.count());
  if (!p.variable_names.empty()) size("variable_names", static_cast<Index>(p.variable_names.size()), nx);
  if (!p.linear.names.empty()) size("linear.names", static_cast<Index>(p.linear.names.size()), p.linear.count());
  if (!report.passed()) return report;

  guarded(report, plugin, "values", "the kernel's validate()", [&] { validate(p); });
  if (!report.passed()) return report;
  // The start point is the original robot: map * start + offset reproduces its parameters. A
  // density model starts from a uniform density instead (docs/density.md), within its bounds; the
  // kernel evaluates the original's z on its own parameters then.
  const Vector original = robot.inertial_parameters();
  const Vector at_start = p.map * p.start + p.offset;
  std::optional<DensityField> field;
  guarded(report, plugin, "values", "density_field(start, 0)", [&] { field = model.density_field(p.start, 0); });
  if (field) {
    if ((p.start.array() < p.lower.array()).any() || (p.start.array() > p.upper.array()).any())
      report.add(plugin, "values", "a density model's start point must lie within its bounds");
  }
  for (Index i = 0; i < n && !field; ++i) {
    const auto a = at_start.segment<kLinkParameters>(i * kLinkParameters);
    const auto b = original.segment<kLinkParameters>(i * kLinkParameters);
    const double error = (a - b).norm() / std::max(b.norm(), 1e-300);
    if (!(error <= 1e-8)) {
      report.add(plugin, "values",
                 fmt::format("map * start + offset differs from link {}'s inertial parameters by {:.3g} (relative): "
                             "the start point must be equimomental to the robot",
                             i + 1, error));
      break;
    }
  }
  for (Index i = 0; i < n; ++i) {
    std::vector<PointMass> points;
    if (!guarded(report, plugin, "values", fmt::format("point_masses(start, {})", i),
                 [&] { points = model.point_masses(p.start, i); }))
      break;
    for (const PointMass& point : points)
      if (!std::isfinite(point.mass) || !point.position.allFinite()) {
        report.add(plugin, "values", fmt::format("point_masses(start, {}) gives a non-finite mass or position", i));
        break;
      }
  }
  if (out != nullptr) *out = p;
  return report;
}

Report check_derivatives(const std::string& plugin, const Objective& objective, const std::vector<Vector>& points,
                         const DerivativeSettings& settings) {
  Report report;
  Worst gradient, hessian, jacobian, constraint_hessian;
  std::mt19937 rng(settings.seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  const bool has_hessian = objective.has_hessian();
  std::pair<std::vector<int>, std::vector<int>> pattern;  // of the sparse Jacobian at the first point
  Index constraints = 0;
  if (!guarded(report, plugin, "dimensions", "constraint_bounds()",
               [&] { constraints = objective.constraint_bounds().count(); }))
    return report;

  for (std::size_t k = 0; k < points.size(); ++k) {
    const Vector& x = points[k];
    const Index n = x.size(), at = static_cast<Index>(k);
    const std::string where = point_name(at);
    const bool completed = guarded(report, plugin, "values", fmt::format("evaluating at {}", where), [&] {
      const double f = objective.value(x);
      const Vector g = objective.gradient(x);
      if (!std::isfinite(f)) return report.add(plugin, "values", fmt::format("value() is {} at {}", f, where));
      if (g.size() != n)
        return report.add(plugin, "dimensions", fmt::format("gradient() has size {}, expected {}", g.size(), n));
      if (!g.allFinite()) return report.add(plugin, "values", fmt::format("gradient() is not finite at {}", where));
      const Matrix fd = central_differences([&](const Vector& y) { return Vector::Constant(1, objective.value(y)); }, x,
                                            settings);
      gradient.update(compare(g, fd.transpose(), settings.floor), at);

      if (has_hessian) {
        const Matrix h = objective.hessian(x);
        if (h.rows() != n || h.cols() != n)
          return report.add(plugin, "dimensions", fmt::format("hessian() is {}x{}, expected {}x{}", h.rows(), h.cols(), n, n));
        if (!h.allFinite()) return report.add(plugin, "values", fmt::format("hessian() is not finite at {}", where));
        const Comparison symmetry = compare(h, h.transpose(), settings.floor);
        if (!(symmetry.error <= settings.tolerance))
          report.add(plugin, "hessian", fmt::format("hessian() is not symmetric at {}: entries ({}, {}) and ({}, {}) "
                                                    "differ by {:.3g} (relative)",
                                                    where, symmetry.row, symmetry.col, symmetry.col, symmetry.row,
                                                    symmetry.error));
        const Matrix fdh = central_differences([&](const Vector& y) { return objective.gradient(y); }, x, settings);
        hessian.update(compare(h, fdh, settings.floor), at);
      }
      if (constraints == 0) return;
      const Vector c = objective.constraints(x);
      const Matrix j = objective.constraint_jacobian(x);
      if (c.size() != constraints)
        return report.add(plugin, "dimensions", fmt::format("constraints() has size {}, but constraint_bounds() has {} rows",
                                                            c.size(), constraints));
      if (j.rows() != constraints || j.cols() != n)
        return report.add(plugin, "dimensions", fmt::format("constraint_jacobian() is {}x{}, expected {}x{}", j.rows(),
                                                            j.cols(), constraints, n));
      if (!c.allFinite() || !j.allFinite())
        return report.add(plugin, "values", fmt::format("constraints or their Jacobian are not finite at {}", where));
      const Matrix fdj = central_differences([&](const Vector& y) { return objective.constraints(y); }, x, settings);
      jacobian.update(compare_rows(j, fdj, settings.floor), at);
      if (objective.has_sparse_jacobian()) {
        SparseRowMatrix sparse = objective.sparse_constraint_jacobian(x);
        if (sparse.rows() != constraints || sparse.cols() != n)
          return report.add(plugin, "dimensions", fmt::format("sparse_constraint_jacobian() is {}x{}, expected {}x{}",
                                                              sparse.rows(), sparse.cols(), constraints, n));
        sparse.makeCompressed();
        const Comparison same = compare_rows(Matrix(sparse), j, settings.floor);
        if (!(same.error <= kSparseTolerance))
          report.add(plugin, "constraint jacobian",
                     fmt::format("sparse_constraint_jacobian() differs from constraint_jacobian() at {}, entry ({}, {}): "
                                 "{:.10g} and {:.10g}",
                                 where, same.row, same.col, same.analytic, same.numeric));
        const auto outer = std::vector<int>(sparse.outerIndexPtr(), sparse.outerIndexPtr() + sparse.outerSize() + 1);
        const auto inner = std::vector<int>(sparse.innerIndexPtr(), sparse.innerIndexPtr() + sparse.nonZeros());
        if (k == 0) {
          pattern = {outer, inner};
        } else if (pattern != std::pair{outer, inner}) {
          report.add(plugin, "constraint jacobian",
                     fmt::format("the pattern of sparse_constraint_jacobian() at {} differs from the start point's "
                                 "({} and {} entries): it must be the same at every x",
                                 where, sparse.nonZeros(), pattern.second.size()));
        }
      }
      if (!has_hessian) return;
      const Vector lambda = Vector::NullaryExpr(constraints, [&] { return uniform(rng); });
      const Matrix hc = objective.constraint_hessian(x, lambda);
      if (hc.rows() != n || hc.cols() != n)
        return report.add(plugin, "dimensions", fmt::format("constraint_hessian() is {}x{}, expected {}x{}", hc.rows(),
                                                            hc.cols(), n, n));
      const Matrix fdc = central_differences(
          [&](const Vector& y) { return Vector(objective.constraint_jacobian(y).transpose() * lambda); }, x, settings);
      constraint_hessian.update(compare(hc, fdc, settings.floor), at);
    });
    if (!completed || !report.passed()) break;
  }
  record(report, plugin, "gradient", gradient, settings);
  record(report, plugin, "hessian", hessian, settings);
  record(report, plugin, "constraint jacobian", jacobian, settings);
  record(report, plugin, "constraint hessian", constraint_hessian, settings);
  return report;
}

// The model part of x with the objective's auxiliary start there: the design the kernel evaluates.
Vector tight(const Objective& objective, const Vector& x, Index nx) {
  Vector y(x.size());
  y << x.head(nx), objective.auxiliary_start(x.head(nx));
  return y;
}

// Objective::certificate_terms: a minorant of f (checked at every point) that equals f at the
// point it is given for (each point in turn).
Report check_certificate_terms(const std::string& plugin, const Objective& objective, const std::vector<Vector>& points,
                               Index nx) {
  Report report;
  guarded(report, plugin, "certificate", "certificate_terms() or value()", [&] {
    std::vector<Vector> designs;
    std::vector<double> values;
    for (const Vector& x : points) {
      designs.push_back(tight(objective, x, nx));
      values.push_back(objective.value(designs.back()));
    }
    for (std::size_t at = 0; at < designs.size(); ++at) {
      const std::vector<NormTerm> terms = objective.certificate_terms(designs[at]);
      if (terms.empty()) return;  // no certificate offered
      for (const NormTerm& term : terms)
        for (const Matrix& block : term.blocks)
          if (block.cols() != nx + 1)
            return report.add(plugin, "certificate",
                              fmt::format("a certificate term has a block of {} columns, expected {}", block.cols(), nx + 1));
      for (std::size_t k = 0; k < designs.size(); ++k) {
        const double minorant = minorant_value(terms, designs[k].head(nx));
        const double tolerance = contract_tolerance(terms, designs[k].head(nx), values[k]);
        if (k == at && !(std::abs(minorant - values[k]) <= tolerance))
          return report.add(plugin, "certificate",
                            fmt::format("certificate_terms at point {} sum to {:.12g} there, but the objective is {:.12g}: "
                                        "they must be equal at the point they are given for",
                                        at, minorant, values[k]));
        if (!(minorant <= values[k] + tolerance))
          return report.add(plugin, "certificate",
                            fmt::format("certificate_terms given at point {} sum to {:.12g} at point {}, above the "
                                        "objective {:.12g} there: they are no minorant",
                                        at, minorant, k, values[k]));
      }
    }
  });
  return report;
}

// Objective::auxiliary_start gives the smallest feasible auxiliaries: feasible, and lowering any
// one of them a little breaks its lower bound or a constraint row.
Report check_auxiliary_start(const std::string& plugin, const Objective& objective, const std::vector<Vector>& points,
                             Index nx) {
  Report report;
  const Index na = objective.auxiliary_count();
  if (na == 0) return report;
  guarded(report, plugin, "auxiliary start", "auxiliary_start() or constraints()", [&] {
    const Vector lower = objective.auxiliary_lower();
    const NonlinearConstraintBounds bounds = objective.constraint_bounds();
    // The largest violation of the auxiliary lower bounds and the constraint rows at x.
    const auto violation = [&](const Vector& x) {
      double worst = (lower - x.tail(na)).cwiseMax(0.0).maxCoeff();
      if (bounds.count() > 0) {
        const Vector c = objective.constraints(x);
        worst = std::max({worst, (bounds.lower - c).cwiseMax(0.0).maxCoeff(), (c - bounds.upper).cwiseMax(0.0).maxCoeff()});
      }
      return worst;
    };
    for (std::size_t at = 0; at < points.size(); ++at) {
      const Vector x = tight(objective, points[at], nx);
      const double scale = std::max(1.0, x.tail(na).cwiseAbs().maxCoeff());
      if (!(violation(x) <= 1e-9 * scale))
        return report.add(plugin, "auxiliary start",
                          fmt::format("auxiliary_start at point {} is infeasible (violation {:.3g})", at, violation(x)));
      for (Index k = 0; k < na; ++k) {
        Vector lowered = x;
        const double step = 1e-6 * std::max(1.0, std::abs(x[nx + k]));
        lowered[nx + k] -= step;
        if (!(violation(lowered) > 1e-3 * step))
          return report.add(plugin, "auxiliary start",
                            fmt::format("auxiliary_start at point {} is not the smallest feasible value: auxiliary {} "
                                        "lowered from {:.12g} by {:.3g} stays feasible",
                                        at, k, x[nx + k], step));
      }
    }
  });
  return report;
}

// Objective::update_working_set settles: at a fixed design, repeated calls stop changing the
// working set within the kernel's round limit.
Report check_working_set(const std::string& plugin, Objective& objective, const std::vector<Vector>& points, Index nx) {
  Report report;
  guarded(report, plugin, "working set", "update_working_set()", [&] {
    for (std::size_t at = 0; at < points.size(); ++at) {
      std::size_t rounds = 0;
      while (objective.update_working_set(tight(objective, points[at], nx)))
        if (++rounds == kMaxScreeningRounds)
          return report.add(plugin, "working set",
                            fmt::format("update_working_set at point {} still changes the working set after {} calls at "
                                        "the same point: it must settle",
                                        at, rounds));
    }
  });
  return report;
}

Report check_objective(const std::string& plugin, Objective& phi_objective, const ReactionModel& reactions,
                       const Parametrisation& p, const Settings& settings) {
  Report report;
  if (!guarded(report, plugin, "prepare", "prepare()", [&] { phi_objective.prepare(reactions); })) return report;
  // Declarations and the kernel's Problem are checked as the kernel solves it: composed with the
  // model's map. Values and derivatives are checked in the objective's own variables
  // [phi; auxiliaries], at points of the model's variables lifted there: a defect is named by the
  // entry the plugin computes, not by a mixture of them through the map.
  ComposedObjective objective(phi_objective, p);
  const Index nx = p.variable_count();
  Index na = 0;
  Vector aux_lower, aux_upper;
  NonlinearConstraintBounds bounds;
  if (!guarded(report, plugin, "dimensions", "the auxiliary-variable and constraint declarations", [&] {
        na = objective.auxiliary_count();
        aux_lower = objective.auxiliary_lower();
        aux_upper = objective.auxiliary_upper();
        bounds = objective.constraint_bounds();
      }))
    return report;
  const auto size = [&](const std::string& what, Index got, Index expected) {
    if (got != expected) report.add(plugin, "dimensions", fmt::format("{} has size {}, expected {}", what, got, expected));
  };
  if (na < 0) report.add(plugin, "dimensions", fmt::format("auxiliary_count() is {}", na));
  size("auxiliary_lower() (auxiliary_count())", aux_lower.size(), na);
  size("auxiliary_upper() (auxiliary_count())", aux_upper.size(), na);
  size("constraint_bounds().upper (its lower)", bounds.upper.size(), bounds.lower.size());
  if (!report.passed()) return report;
  check_ordered(report, plugin, aux_lower, aux_upper, "auxiliary bound");
  check_ordered(report, plugin, bounds.lower, bounds.upper, "constraint bound");

  Vector lower(nx + na), upper(nx + na), start(nx + na);
  lower << p.lower, aux_lower;
  upper << p.upper, aux_upper;
  start.head(nx) = p.start.cwiseMax(p.lower).cwiseMin(p.upper);
  if (na > 0) {
    Vector aux;
    if (!guarded(report, plugin, "values", "auxiliary_start()", [&] { aux = objective.auxiliary_start(start.head(nx)); }))
      return report;
    size("auxiliary_start()", aux.size(), na);
    if (aux.size() == na) start.tail(na) = aux;
  }
  if (!report.passed()) return report;
  if (!start.allFinite()) report.add(plugin, "values", "the auxiliary start point is not finite");
  // What the kernel checks when it assembles the problem.
  guarded(report, plugin, "dimensions", "the kernel's Problem", [&] { const Problem problem(p, objective); });
  if (!report.passed()) return report;

  // The start and random points around it, two steps inside the bounds where there is room.
  const DerivativeSettings& ds = settings.derivatives;
  std::mt19937 rng(ds.seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  const auto inside = [&](Vector x) {
    const Vector scale = scales(x, ds);
    for (Index i = 0; i < x.size(); ++i) {
      const double margin = 2 * ds.step * scale[i];
      x[i] = upper[i] - lower[i] > 2 * margin ? std::clamp(x[i], lower[i] + margin, upper[i] - margin)
                                              : std::clamp(x[i], lower[i], upper[i]);
    }
    return x;
  };
  std::vector<Vector> points{inside(start)};
  for (Index k = 0; k < ds.random_points; ++k)
    points.push_back(inside(start + ds.spread * scales(start, ds).cwiseProduct(
                                                    Vector::NullaryExpr(start.size(), [&] { return uniform(rng); }))));
  for (const Vector& x : settings.points) {
    size("a point of Settings::points", x.size(), nx + na);
    points.push_back(x);
  }
  if (!report.passed()) return report;
  for (Vector& x : points) x = objective.lift(x);
  const Index np = objective.parameter_count();

  // Evaluations must not depend on what was evaluated before.
  if (points.size() > 1)
    guarded(report, plugin, "values", "evaluating", [&] {
      const double first = phi_objective.value(points[0]);
      const Vector first_gradient = phi_objective.gradient(points[0]);
      (void)phi_objective.value(points[1]);
      (void)phi_objective.gradient(points[1]);
      const double again = phi_objective.value(points[0]);
      const Vector again_gradient = phi_objective.gradient(points[0]);
      if (!(std::abs(again - first) <= 1e-12 * std::max(1.0, std::abs(first))) ||
          first_gradient.size() != again_gradient.size() ||
          !((again_gradient - first_gradient).cwiseAbs().maxCoeff() <=
            1e-12 * std::max(1.0, first_gradient.cwiseAbs().maxCoeff())))
        report.add(plugin, "values",
                   fmt::format("value or gradient at the start point changed (value {:.17g} then {:.17g}) after "
                               "evaluating at another point: evaluations must not depend on history",
                               first, again));
    });
  report.append(check_derivatives(plugin, phi_objective, points, ds));
  report.append(check_certificate_terms(plugin, phi_objective, points, np));
  report.append(check_auxiliary_start(plugin, phi_objective, points, np));
  report.append(check_working_set(plugin, phi_objective, points, np));  // last: it may change the constraint rows
  return report;
}

Report check_solver(const std::string& plugin, Solver& solver, const Settings& settings) {
  Report report;
  SolverCapabilities can;
  if (!guarded(report, plugin, "capabilities", "capabilities()", [&] { can = solver.capabilities(); })) return report;
  std::vector<ReferenceProblem> problems{{"no constraints"}};
  if (can.bounds) problems.push_back({"bounds", true});
  if (can.linear_inequalities) problems.push_back({"bounds, linear inequality", can.bounds, true});
  if (can.equalities) problems.push_back({"bounds, linear equality", can.bounds, false, true});
  if (can.nonlinear_inequalities) problems.push_back({"bounds, nonlinear inequality", can.bounds, false, false, true});
  if (problems.size() > 2) {
    ReferenceProblem all{"everything it takes", can.bounds, can.linear_inequalities, can.equalities,
                         can.nonlinear_inequalities};
    problems.push_back(all);
  }
  for (const ReferenceProblem& problem : problems) report.append(solve_reference(plugin, solver, problem, settings));
  return report;
}

Report check_plugin(const PluginRegistry& registry, PluginKind kind, const std::string& name,
                    const OptionAssignments& options, const Settings& settings) {
  Report report;
  const std::string plugin = label(kind, name);
  PluginEntry entry;
  if (!guarded(report, plugin, "info", "finding the plugin", [&] { entry = registry.find(kind, name); })) return report;
  report.append(check_info(entry.info, kind, entry.file));
  const std::string creating = "creating it with " + describe(options);
  switch (kind) {
    case PluginKind::model: {
      std::shared_ptr<Model> model;
      if (guarded(report, plugin, "create", creating, [&] { model = registry.create_model(name, options); }))
        report.append(check_model(plugin, *model, settings.robot));
      break;
    }
    case PluginKind::objective: {
      std::shared_ptr<Objective> objective;
      if (!guarded(report, plugin, "create", creating, [&] { objective = registry.create_objective(name, options); }))
        break;
      // The objective is checked on settings.model's parametrisation of settings.robot.
      std::shared_ptr<Model> model;
      Parametrisation parametrisation;
      std::optional<ReactionModel> reactions;
      if (!guarded(report, plugin, "setup", "setting up model " + settings.model, [&] {
            model = registry.create_model(settings.model, settings.model_options);
            parametrisation = parametrise(*model, label(PluginKind::model, settings.model), settings.robot);
            reactions.emplace(settings.robot, trajectory_for(settings));
          }))
        break;
      const RegistryObjectives factory(registry);  // valid until prepare() returns
      if (!guarded(report, plugin, "create", "use_factory()", [&] { objective->use_factory(factory); })) break;
      report.append(check_objective(plugin, *objective, *reactions, parametrisation, settings));
      break;
    }
    case PluginKind::solver: {
      std::shared_ptr<Solver> solver;
      if (guarded(report, plugin, "create", creating, [&] { solver = registry.create_solver(name, options); }))
        report.append(check_solver(plugin, *solver, settings));
      break;
    }
  }
  return report;
}

}  // namespace cfw::conformance
