#include <cfw/error.hpp>
#include <cfw/problem.hpp>

#include <fmt/format.h>

#include <algorithm>

#include <limits>

namespace cfw {

namespace {
void require_not_nan(const Vector& v, const char* what) {
  for (Index i = 0; i < v.size(); ++i)
    if (std::isnan(v[i])) throw InputError(fmt::format("{}[{}] is NaN", what, i));
}
void require_ordered(const Vector& lower, const Vector& upper, const std::vector<std::string>& names, const char* what) {
  for (Index i = 0; i < lower.size(); ++i) {
    const std::string name = i < static_cast<Index>(names.size()) ? " (" + names[i] + ")" : "";
    if (lower[i] > upper[i])
      throw InputError(fmt::format("{} {}{}: lower bound {:.10g} is greater than upper bound {:.10g}", what, i, name,
                                   lower[i], upper[i]));
    // Both sides at the same infinity: no point satisfies it.
    if (lower[i] == std::numeric_limits<double>::infinity() || upper[i] == -std::numeric_limits<double>::infinity())
      throw InputError(fmt::format("{} {}{}: bounds [{}, {}] admit no value", what, i, name, lower[i], upper[i]));
  }
}
// A plugin's result of the wrong size is the plugin's fault: PluginError.
void check_size(const char* what, Index got, Index expected) {
  if (got != expected) throw PluginError(fmt::format("{} has size {}, expected {}", what, got, expected));
}
double violation(const Vector& value, const Vector& lower, const Vector& upper) {
  if (value.size() == 0) return 0;
  return std::max({0.0, (lower - value).maxCoeff(), (value - upper).maxCoeff()});
}
}  // namespace

void validate(const Parametrisation& p) {
  const Index nx = p.variable_count();
  check_size("model lower bounds", p.lower.size(), nx);
  check_size("model upper bounds", p.upper.size(), nx);
  check_size("model start point", p.start.size(), nx);
  check_size("model parameter offset", p.offset.size(), p.map.rows());
  check_size("model linear constraint columns", p.linear.matrix.cols(), nx);
  check_size("model linear constraint lower bounds", p.linear.lower.size(), p.linear.count());
  check_size("model linear constraint upper bounds", p.linear.upper.size(), p.linear.count());
  require_not_nan(p.lower, "variable lower bound");
  require_not_nan(p.upper, "variable upper bound");
  require_ordered(p.lower, p.upper, p.variable_names, "variable");
  require_not_nan(p.linear.lower, "linear constraint lower bound");
  require_not_nan(p.linear.upper, "linear constraint upper bound");
  if (!p.linear.matrix.allFinite()) throw InputError("linear constraint matrix has a non-finite entry");
  require_ordered(p.linear.lower, p.linear.upper, p.linear.names, "linear constraint");
  if (!p.map.allFinite() || !p.offset.allFinite() || !p.start.allFinite())
    throw PluginError("model map, offset or start point has a non-finite entry");
}

Vector Problem::start_point(const Parametrisation& p, const Objective& objective, const VectorRef& model_x) {
  const Index nx = p.variable_count(), na = objective.auxiliary_count();
  check_size("model start point", model_x.size(), nx);
  // Projected onto the bounds: solvers such as NLopt refuse a start outside them.
  Vector start(nx + na);
  start.head(nx) = model_x.cwiseMax(p.lower).cwiseMin(p.upper);
  if (na > 0) {
    const Vector aux = objective.auxiliary_start(start.head(nx));
    check_size("objective auxiliary start", aux.size(), na);
    start.tail(na) = aux;
  }
  if (!start.allFinite()) throw PluginError("objective auxiliary start has a non-finite entry");
  return start;
}

Problem::Problem(const Parametrisation& p, const Objective& objective, const std::optional<Vector>& model_start)
    : objective_(objective) {
  validate(p);
  const Index nx = p.variable_count();
  model_variables_ = nx;
  const Index na = objective.auxiliary_count();
  check_size("objective auxiliary lower bounds", objective.auxiliary_lower().size(), na);
  check_size("objective auxiliary upper bounds", objective.auxiliary_upper().size(), na);

  lower_.resize(nx + na);
  upper_.resize(nx + na);
  lower_ << p.lower, objective.auxiliary_lower();
  upper_ << p.upper, objective.auxiliary_upper();
  require_not_nan(lower_, "variable lower bound");
  require_not_nan(upper_, "variable upper bound");
  require_ordered(lower_, upper_, {}, "variable");

  linear_ = Matrix::Zero(p.linear.count(), nx + na);
  linear_.leftCols(nx) = p.linear.matrix;
  linear_lower_ = p.linear.lower;
  linear_upper_ = p.linear.upper;

  const NonlinearConstraintBounds nonlinear = objective.constraint_bounds();
  check_size("objective constraint upper bounds", nonlinear.upper.size(), nonlinear.count());
  nonlinear_lower_ = nonlinear.lower;
  nonlinear_upper_ = nonlinear.upper;
  require_ordered(nonlinear_lower_, nonlinear_upper_, {}, "objective constraint");

  // By default the model's equimomental point.
  start_ = start_point(p, objective, model_start ? *model_start : p.start);
  if (nonlinear_count() > 0) {
    SparseRowMatrix pattern = objective.sparse_constraint_jacobian(start_);
    pattern.makeCompressed();
    jacobian_nonzeros_ = pattern.nonZeros();
    jacobian_rows_.assign(pattern.outerIndexPtr(), pattern.outerIndexPtr() + pattern.outerSize() + 1);
    jacobian_columns_.assign(pattern.innerIndexPtr(), pattern.innerIndexPtr() + pattern.nonZeros());
  }
}

double Problem::objective(const VectorRef& x) const {
  check_size("objective argument", x.size(), variable_count());
  ++counts_.objective;
  return objective_.value(x);
}

Vector Problem::gradient(const VectorRef& x) const {
  check_size("gradient argument", x.size(), variable_count());
  ++counts_.gradient;
  Vector g = objective_.gradient(x);
  check_size("objective gradient", g.size(), variable_count());
  return g;
}

Matrix Problem::hessian(const VectorRef& x, double sigma, const VectorRef& multipliers) const {
  check_size("hessian argument", x.size(), variable_count());
  check_size("constraint multipliers", multipliers.size(), nonlinear_count());
  ++counts_.hessian;
  Matrix h = sigma * objective_.hessian(x);
  if (nonlinear_count() > 0) h += objective_.constraint_hessian(x, multipliers);
  if (h.rows() != variable_count() || h.cols() != variable_count())
    throw PluginError(fmt::format("objective Hessian is {}x{}, expected {}x{}", h.rows(), h.cols(),
                                  variable_count(), variable_count()));
  return h;
}

Vector Problem::nonlinear(const VectorRef& x) const {
  ++counts_.constraints;
  Vector c = objective_.constraints(x);
  check_size("objective constraints", c.size(), nonlinear_count());
  return c;
}

Matrix Problem::nonlinear_jacobian(const VectorRef& x) const {
  ++counts_.jacobian;
  Matrix j = objective_.constraint_jacobian(x);
  check_size("objective constraint Jacobian rows", j.rows(), nonlinear_count());
  check_size("objective constraint Jacobian columns", j.cols(), variable_count());
  return j;
}

SparseRowMatrix Problem::nonlinear_jacobian_sparse(const VectorRef& x) const {
  ++counts_.jacobian;
  SparseRowMatrix j = objective_.sparse_constraint_jacobian(x);
  j.makeCompressed();
  check_size("objective constraint Jacobian rows", j.rows(), nonlinear_count());
  check_size("objective constraint Jacobian columns", j.cols(), variable_count());
  const bool same = j.nonZeros() == jacobian_nonzeros_ &&
                    std::equal(jacobian_rows_.begin(), jacobian_rows_.end(), j.outerIndexPtr()) &&
                    std::equal(jacobian_columns_.begin(), jacobian_columns_.end(), j.innerIndexPtr());
  if (!same)
    throw PluginError(fmt::format("objective constraint Jacobian ({} stored entries here, {} at the start) changed "
                                  "its sparsity pattern: it must not depend on x", j.nonZeros(), jacobian_nonzeros_));
  return j;
}

double Problem::constraint_violation(const VectorRef& x) const {
  double worst = violation(x, lower_, upper_);
  if (linear_count() > 0) worst = std::max(worst, violation(linear_ * x, linear_lower_, linear_upper_));
  if (nonlinear_count() > 0) worst = std::max(worst, violation(objective_.constraints(x), nonlinear_lower_, nonlinear_upper_));
  return worst;
}

}  // namespace cfw
