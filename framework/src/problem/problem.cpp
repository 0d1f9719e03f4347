#include "composed_objective.hpp"
#include <cfw/boundary.hpp>
#include <cfw/error.hpp>
#include <cfw/problem.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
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
void check_size(const std::string& plugin, const char* what, Index got, Index expected) {
  if (got != expected) throw PluginError(fmt::format("{}: {} has size {}, expected {}", plugin, what, got, expected));
}
std::string non_finite(double value) { return std::isnan(value) ? "NaN" : value > 0 ? "inf" : "-inf"; }
double violation(const Vector& value, const Vector& lower, const Vector& upper) {
  if (value.size() == 0) return 0;
  return std::max({0.0, (lower - value).maxCoeff(), (value - upper).maxCoeff()});
}
}  // namespace

void validate(const Parametrisation& p, const std::string& model) {
  const Index nx = p.variable_count();
  check_size(model, "parametrise: lower bounds", p.lower.size(), nx);
  check_size(model, "parametrise: upper bounds", p.upper.size(), nx);
  check_size(model, "parametrise: start point", p.start.size(), nx);
  check_size(model, "parametrise: parameter offset", p.offset.size(), p.map.rows());
  check_size(model, "parametrise: linear constraint columns", p.linear.matrix.cols(), nx);
  check_size(model, "parametrise: linear constraint lower bounds", p.linear.lower.size(), p.linear.count());
  check_size(model, "parametrise: linear constraint upper bounds", p.linear.upper.size(), p.linear.count());
  require_not_nan(p.lower, "variable lower bound");
  require_not_nan(p.upper, "variable upper bound");
  require_ordered(p.lower, p.upper, p.variable_names, "variable");
  require_not_nan(p.linear.lower, "linear constraint lower bound");
  require_not_nan(p.linear.upper, "linear constraint upper bound");
  if (!p.linear.matrix.allFinite()) throw InputError("linear constraint matrix has a non-finite entry");
  require_ordered(p.linear.lower, p.linear.upper, p.linear.names, "linear constraint");
  const auto require_finite = [&](const Matrix& m, const char* what) {
    for (Index c = 0; c < m.cols(); ++c)
      for (Index r = 0; r < m.rows(); ++r)
        if (!std::isfinite(m(r, c)))
          throw PluginError(fmt::format("{}: parametrise returned {} in the {} at entry ({}, {})", model,
                                        non_finite(m(r, c)), what, r, c));
  };
  for (Index c = 0; c < p.map.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(p.map, c); it; ++it)
      if (!std::isfinite(it.value()))
        throw PluginError(fmt::format("{}: parametrise returned {} in the map at entry ({}, {})", model,
                                      non_finite(it.value()), it.row(), c));
  require_finite(p.offset, "offset");
  require_finite(p.start, "start point");
}

// What a Problem keeps: the problem as checked at construction, and what its evaluations
// change (counts, fault, time limit, best point, the Jacobian pattern taken when first needed).
// Its members are those of Problem, which forwards to them.
struct Problem::State {
  State(const Parametrisation& p, const Objective& objective, std::string objective_plugin,
        const std::optional<Vector>& model_start);

  const Objective& objective_;
  Index model_variables_ = 0;
  Vector lower_, upper_, start_;
  Matrix linear_;
  Vector linear_lower_, linear_upper_;
  Vector nonlinear_lower_, nonlinear_upper_;
  Index jacobian_nonzeros_ = 0;
  std::vector<int> jacobian_rows_, jacobian_columns_;  // the pattern fixed at the start point
  bool pattern_known_ = false;                         // jacobian_rows_ and _columns_ are set
  EvaluationCounts counts_;
  std::string objective_plugin_;
  std::vector<std::string> variable_names_;  // the model's, then "auxiliary k"
  std::exception_ptr fault_;
  std::chrono::steady_clock::time_point limit_ = std::chrono::steady_clock::time_point::max();
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();  // stop
  bool time_limit_reached_ = false;
  Vector best_x_;
  double best_objective_ = 0, best_violation_ = 0;
  const ComposedObjective* composed_ = nullptr;    // the objective, when it is one
  std::vector<int> lifted_rows_, lifted_columns_;  // the lifted Jacobian's pattern at lift(start_)
  Observer observer_;
  long observed_ = 0;  // values since the observer was set

  Index variable_count() const { return lower_.size(); }
  Index nonlinear_count() const { return nonlinear_lower_.size(); }
  Index linear_count() const { return linear_.rows(); }
  bool liftable() const { return composed_ != nullptr; }
  bool prefers_lifted() const;
  Index parameter_count() const;

  template <class Body>
  auto evaluate(const char* call, Body&& body);
  void check_point(const VectorRef& x, const char* call) const;
  void check_result(const char* call, const Eigen::Ref<const Matrix>& value, Index rows, Index cols, bool constraint_rows) const;
  void check_finite(const char* call, const SparseRowMatrix& jacobian) const;
  void require_pattern();
  void check_lifted_point(const VectorRef& v, const char* call) const;
  void keep_if_best(const VectorRef& x, double value);
  void observe(double value);
  Vector constraint_values(const VectorRef& x);

  Vector with_auxiliary_start(const VectorRef& model_x);
  double objective(const VectorRef& x);
  Vector gradient(const VectorRef& x);
  Matrix hessian(const VectorRef& x, double sigma, const VectorRef& multipliers);
  Vector nonlinear(const VectorRef& x);
  Matrix nonlinear_jacobian(const VectorRef& x);
  SparseRowMatrix nonlinear_jacobian_sparse(const VectorRef& x);
  double constraint_violation(const VectorRef& x);
  Vector lift(const VectorRef& x) const;
  double lifted_objective(const VectorRef& v);
  Vector lifted_gradient(const VectorRef& v);
  Matrix lifted_hessian(const VectorRef& v, double sigma, const VectorRef& multipliers);
  Vector lifted_nonlinear(const VectorRef& v);
  SparseRowMatrix lifted_jacobian_sparse(const VectorRef& v);
};

// Every call into the objective: a fault (PluginError) is kept and rethrown by every later
// evaluation; past the deadline nothing more is evaluated.
template <class Body>
auto Problem::State::evaluate(const char* call, Body&& body) {
  if (fault_) std::rethrow_exception(fault_);
  if (deadline_ != std::chrono::steady_clock::time_point::max() && std::chrono::steady_clock::now() >= deadline_) {
    time_limit_reached_ = true;
    throw TimeLimitReached(fmt::format("the time limit passed; {} was not called for its {}", objective_plugin_, call));
  }
  try {
    return call_plugin(objective_plugin_, call, std::forward<Body>(body));
  } catch (const PluginError&) {
    fault_ = std::current_exception();
    throw;
  }
}

// A point from a solver with NaN or infinite entries is the solver's fault, not the objective's.
void Problem::State::check_point(const VectorRef& x, const char* call) const {
  if (x.size() != variable_count())
    throw PluginError(fmt::format("{}: {} was asked for a point of size {}, expected {}: the solver's fault",
                                  objective_plugin_, call, x.size(), variable_count()));
  for (Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw PluginError(fmt::format("{}: {} was asked for a point with {} at entry {} (variable {}): the solver's "
                                    "fault", objective_plugin_, call, non_finite(x[i]), i, variable_names_[i]));
}

// `rows` x `cols` expected, every entry finite. Rows count constraints or variables; columns are
// variables.
void Problem::State::check_result(const char* call, const Eigen::Ref<const Matrix>& value, Index rows, Index cols, bool constraint_rows) const {
  if (value.rows() != rows || value.cols() != cols)
    throw PluginError(cols == 1 ? fmt::format("{}: {} returned {} entries, expected {}", objective_plugin_, call,
                                              value.rows() * value.cols(), rows)
                                : fmt::format("{}: {} returned a {}x{} matrix, expected {}x{}", objective_plugin_, call,
                                              value.rows(), value.cols(), rows, cols));
  for (Index c = 0; c < cols; ++c)
    for (Index r = 0; r < rows; ++r) {
      if (std::isfinite(value(r, c))) continue;
      const std::string row = constraint_rows ? fmt::format("constraint {}", r) : "variable " + variable_names_[r];
      throw PluginError(cols == 1 ? fmt::format("{}: {} returned {} at entry {} ({})", objective_plugin_, call,
                                                non_finite(value(r, c)), r, row)
                                  : fmt::format("{}: {} returned {} at entry ({}, {}) ({}, variable {})",
                                                objective_plugin_, call, non_finite(value(r, c)), r, c, row,
                                                variable_names_[c]));
    }
}

Vector Problem::start_point(const Parametrisation& p, const Objective& objective, const VectorRef& model_x) {
  Vector start(p.variable_count() + objective.auxiliary_count());
  start.head(p.variable_count()) = model_x.cwiseMax(p.lower).cwiseMin(p.upper);
  start.tail(objective.auxiliary_count()) = objective.auxiliary_start(start.head(p.variable_count()));
  return start;
}

Problem::State::State(const Parametrisation& p, const Objective& objective, std::string objective_plugin,
                      const std::optional<Vector>& model_start)
    : objective_(objective), objective_plugin_(std::move(objective_plugin)) {
  validate(p);
  const Index nx = p.variable_count();
  model_variables_ = nx;
  const Index na = evaluate("auxiliary_count", [&] { return objective.auxiliary_count(); });
  if (na < 0) throw PluginError(fmt::format("{}: auxiliary_count returned {}", objective_plugin_, na));
  for (Index i = 0; i < nx + na; ++i)
    variable_names_.push_back(i < nx && i < static_cast<Index>(p.variable_names.size())
                                  ? p.variable_names[static_cast<std::size_t>(i)]
                                  : i < nx ? fmt::format("{}", i) : fmt::format("auxiliary {}", i - nx));
  const Vector aux_lower = evaluate("auxiliary_lower", [&] { return objective.auxiliary_lower(); });
  const Vector aux_upper = evaluate("auxiliary_upper", [&] { return objective.auxiliary_upper(); });
  check_size(objective_plugin_, "auxiliary_lower", aux_lower.size(), na);
  check_size(objective_plugin_, "auxiliary_upper", aux_upper.size(), na);
  if (aux_lower.hasNaN() || aux_upper.hasNaN())
    throw PluginError(objective_plugin_ + ": auxiliary_lower or auxiliary_upper returned NaN");

  lower_.resize(nx + na);
  upper_.resize(nx + na);
  lower_ << p.lower, aux_lower;
  upper_ << p.upper, aux_upper;
  require_ordered(lower_, upper_, variable_names_, "variable");

  linear_ = Matrix::Zero(p.linear.count(), nx + na);
  linear_.leftCols(nx) = p.linear.matrix;
  linear_lower_ = p.linear.lower;
  linear_upper_ = p.linear.upper;

  const NonlinearConstraintBounds nonlinear = evaluate("constraint_bounds", [&] { return objective.constraint_bounds(); });
  check_size(objective_plugin_, "constraint_bounds: upper bounds", nonlinear.upper.size(), nonlinear.count());
  if (nonlinear.lower.hasNaN() || nonlinear.upper.hasNaN())
    throw PluginError(objective_plugin_ + ": constraint_bounds returned NaN");
  nonlinear_lower_ = nonlinear.lower;
  nonlinear_upper_ = nonlinear.upper;
  require_ordered(nonlinear_lower_, nonlinear_upper_, {}, "objective constraint");

  // Start from the model's equimomental point (or the warm start), projected onto the bounds
  // (solvers such as NLopt refuse a start outside them).
  const Vector& model_x = model_start ? *model_start : p.start;
  if (model_x.size() != nx) throw InputError(fmt::format("warm start has size {}, expected {}", model_x.size(), nx));
  start_ = with_auxiliary_start(model_x.cwiseMax(p.lower).cwiseMin(p.upper));
  // Solvers see the lifted form through the same guards (a dynamic_cast: the objective's type
  // decides, so that every Problem of a composed objective offers it).
  composed_ = dynamic_cast<const ComposedObjective*>(&objective);
  if (!prefers_lifted()) require_pattern();
  if (liftable() && nonlinear_count() > 0) {
    const SparseRowMatrix pattern =
        evaluate("sparse_constraint_jacobian", [&] { return composed_->lifted_sparse_jacobian(lift(start_)); });
    if (pattern.rows() != nonlinear_count())
      throw PluginError(fmt::format("{}: sparse_constraint_jacobian returned {} rows, expected {}", objective_plugin_,
                                    pattern.rows(), nonlinear_count()));
    lifted_rows_.assign(pattern.outerIndexPtr(), pattern.outerIndexPtr() + pattern.outerSize() + 1);
    lifted_columns_.assign(pattern.innerIndexPtr(), pattern.innerIndexPtr() + pattern.nonZeros());
  }
}

// The x-space Jacobian's pattern, at the start point: at construction, or (for a problem that
// prefers the lifted form, where it can be large) when first asked for.
void Problem::State::require_pattern() {
  if (pattern_known_ || nonlinear_count() == 0) return;
  const SparseRowMatrix pattern = evaluate("sparse_constraint_jacobian", [&] {
    SparseRowMatrix j = objective_.sparse_constraint_jacobian(start_);
    j.makeCompressed();
    check_finite("sparse_constraint_jacobian", j);
    return j;
  });
  jacobian_nonzeros_ = pattern.nonZeros();
  jacobian_rows_.assign(pattern.outerIndexPtr(), pattern.outerIndexPtr() + pattern.outerSize() + 1);
  jacobian_columns_.assign(pattern.innerIndexPtr(), pattern.innerIndexPtr() + pattern.nonZeros());
  pattern_known_ = true;
}

Vector Problem::State::with_auxiliary_start(const VectorRef& model_x) {
  check_size(objective_plugin_, "auxiliary_start argument", model_x.size(), model_variables_);
  const Index na = variable_count() - model_variables_;
  Vector x(variable_count());
  x.head(model_variables_) = model_x;
  if (na == 0) return x;
  x.tail(na) = evaluate("auxiliary_start", [&] { return objective_.auxiliary_start(model_x); });
  // Checked as a whole point: the auxiliary entries' names follow the model's.
  const Vector aux = x.tail(na);
  for (Index k = 0; k < na; ++k)
    if (!std::isfinite(aux[k]))
      throw PluginError(fmt::format("{}: auxiliary_start returned {} at entry {} (variable {})", objective_plugin_,
                                    non_finite(aux[k]), k, variable_names_[model_variables_ + k]));
  return x;
}

// Feasible beats infeasible; then the lower objective, or among infeasible points the smaller
// violation. Only while a time limit is set: the point reported when it passes.
void Problem::State::keep_if_best(const VectorRef& x, double value) {
  if (limit_ == std::chrono::steady_clock::time_point::max()) return;
  const bool best_feasible = best_x_.size() > 0 && best_violation_ <= kFeasible;
  if (best_feasible && value >= best_objective_) return;  // spares the violation
  const double violation = constraint_violation(x);
  const bool feasible = violation <= kFeasible;
  if (best_x_.size() > 0 && !(feasible && (!best_feasible || value < best_objective_)) &&
      !(!feasible && !best_feasible && violation < best_violation_))
    return;
  best_x_ = x;
  best_objective_ = value;
  best_violation_ = violation;
}

double Problem::State::objective(const VectorRef& x) {
  check_point(x, "value");
  ++counts_.objective;
  const double value = evaluate("value", [&] {
    const double v = objective_.value(x);
    if (!std::isfinite(v)) throw PluginError(fmt::format("{}: value returned {}", objective_plugin_, non_finite(v)));
    return v;
  });
  keep_if_best(x, value);
  observe(value);
  return value;
}

void Problem::State::observe(double value) {
  if (observer_) observer_(++observed_, value);
}

Vector Problem::State::gradient(const VectorRef& x) {
  check_point(x, "gradient");
  ++counts_.gradient;
  return evaluate("gradient", [&] {
    Vector g = objective_.gradient(x);
    check_result("gradient", g, variable_count(), 1, false);
    return g;
  });
}

Matrix Problem::State::hessian(const VectorRef& x, double sigma, const VectorRef& multipliers) {
  check_point(x, "hessian");
  check_size(objective_plugin_, "hessian: constraint multipliers", multipliers.size(), nonlinear_count());
  ++counts_.hessian;
  const Index n = variable_count();
  Matrix h = sigma * evaluate("hessian", [&] {
    Matrix f = objective_.hessian(x);
    check_result("hessian", f, n, n, false);
    return f;
  });
  if (nonlinear_count() > 0)
    h += evaluate("constraint_hessian", [&] {
      Matrix c = objective_.constraint_hessian(x, multipliers);
      check_result("constraint_hessian", c, n, n, false);
      return c;
    });
  return h;
}

Vector Problem::State::constraint_values(const VectorRef& x) {
  return evaluate("constraints", [&] {
    Vector c = objective_.constraints(x);
    check_result("constraints", c, nonlinear_count(), 1, true);
    return c;
  });
}

Vector Problem::State::nonlinear(const VectorRef& x) {
  check_point(x, "constraints");
  ++counts_.constraints;
  return constraint_values(x);
}

Matrix Problem::State::nonlinear_jacobian(const VectorRef& x) {
  check_point(x, "constraint_jacobian");
  ++counts_.jacobian;
  return evaluate("constraint_jacobian", [&] {
    Matrix j = objective_.constraint_jacobian(x);
    check_result("constraint_jacobian", j, nonlinear_count(), variable_count(), true);
    return j;
  });
}

SparseRowMatrix Problem::State::nonlinear_jacobian_sparse(const VectorRef& x) {
  check_point(x, "sparse_constraint_jacobian");
  require_pattern();
  ++counts_.jacobian;
  return evaluate("sparse_constraint_jacobian", [&] {
    SparseRowMatrix j = objective_.sparse_constraint_jacobian(x);
    j.makeCompressed();
    if (j.rows() != nonlinear_count() || j.cols() != variable_count())
      throw PluginError(fmt::format("{}: sparse_constraint_jacobian returned a {}x{} matrix, expected {}x{}",
                                    objective_plugin_, j.rows(), j.cols(), nonlinear_count(), variable_count()));
    const bool same = j.nonZeros() == jacobian_nonzeros_ &&
                      std::equal(jacobian_rows_.begin(), jacobian_rows_.end(), j.outerIndexPtr()) &&
                      std::equal(jacobian_columns_.begin(), jacobian_columns_.end(), j.innerIndexPtr());
    if (!same)
      throw PluginError(fmt::format("{}: sparse_constraint_jacobian ({} stored entries here, {} at the start) changed "
                                    "its sparsity pattern: it must not depend on x",
                                    objective_plugin_, j.nonZeros(), jacobian_nonzeros_));
    check_finite("sparse_constraint_jacobian", j);
    return j;
  });
}

void Problem::State::check_finite(const char* call, const SparseRowMatrix& jacobian) const {
  for (Index r = 0; r < jacobian.outerSize(); ++r)
    for (SparseRowMatrix::InnerIterator it(jacobian, r); it; ++it)
      if (!std::isfinite(it.value()))
        throw PluginError(fmt::format("{}: {} returned {} at entry ({}, {}) (constraint {}, variable {})",
                                      objective_plugin_, call, non_finite(it.value()), r, it.col(), r,
                                      variable_names_[it.col()]));
}

double Problem::State::constraint_violation(const VectorRef& x) {
  check_point(x, "constraints");
  double worst = violation(x, lower_, upper_);
  if (linear_count() > 0) worst = std::max(worst, violation(linear_ * x, linear_lower_, linear_upper_));
  if (nonlinear_count() > 0) worst = std::max(worst, violation(constraint_values(x), nonlinear_lower_, nonlinear_upper_));
  return worst;
}

// The lifted form (problem.hpp). v = [phi; auxiliaries]; its entries are named by position.
namespace {
const SparseMatrix kNoMap;
const Vector kNoOffset;
}  // namespace

bool Problem::State::prefers_lifted() const { return liftable() && model_variables_ > composed_->parameter_count(); }
Index Problem::State::parameter_count() const { return liftable() ? composed_->parameter_count() : 0; }

Vector Problem::State::lift(const VectorRef& x) const {
  check_point(x, "lift");
  if (!liftable()) throw Error("Problem::lift: the objective is not composed with a model's map");
  return composed_->lift(x);
}

void Problem::State::check_lifted_point(const VectorRef& v, const char* call) const {
  if (!liftable()) throw Error(fmt::format("Problem: {} of the lifted form, but the objective is not composed", call));
  const Index expected = parameter_count() + variable_count() - model_variables_;
  if (v.size() != expected)
    throw PluginError(fmt::format("{}: {} was asked for a lifted point of size {}, expected {}: the solver's fault",
                                  objective_plugin_, call, v.size(), expected));
  for (Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw PluginError(fmt::format("{}: {} was asked for a lifted point with {} at entry {}: the solver's fault",
                                    objective_plugin_, call, non_finite(v[i]), i));
}

double Problem::State::lifted_objective(const VectorRef& v) {
  check_lifted_point(v, "value");
  ++counts_.objective;
  const double value = evaluate("value", [&] {
    const double f = composed_->inner().value(v);
    if (!std::isfinite(f)) throw PluginError(fmt::format("{}: value returned {}", objective_plugin_, non_finite(f)));
    return f;
  });
  observe(value);
  return value;
}

Vector Problem::State::lifted_gradient(const VectorRef& v) {
  check_lifted_point(v, "gradient");
  ++counts_.gradient;
  return evaluate("gradient", [&] { return composed_->lifted_gradient(v); });
}

Matrix Problem::State::lifted_hessian(const VectorRef& v, double sigma, const VectorRef& multipliers) {
  check_lifted_point(v, "hessian");
  check_size(objective_plugin_, "hessian: constraint multipliers", multipliers.size(), nonlinear_count());
  ++counts_.hessian;
  Matrix h = sigma * evaluate("hessian", [&] { return composed_->lifted_hessian(v); });
  if (nonlinear_count() > 0)
    h += evaluate("constraint_hessian", [&] { return composed_->lifted_constraint_hessian(v, multipliers); });
  return h;
}

Vector Problem::State::lifted_nonlinear(const VectorRef& v) {
  check_lifted_point(v, "constraints");
  ++counts_.constraints;
  return evaluate("constraints", [&] {
    Vector c = composed_->inner().constraints(v);
    check_result("constraints", c, nonlinear_count(), 1, true);
    return c;
  });
}

SparseRowMatrix Problem::State::lifted_jacobian_sparse(const VectorRef& v) {
  check_lifted_point(v, "sparse_constraint_jacobian");
  ++counts_.jacobian;
  return evaluate("sparse_constraint_jacobian", [&] {
    const SparseRowMatrix j = composed_->lifted_sparse_jacobian(v);
    const bool same = j.rows() == nonlinear_count() &&
                      j.nonZeros() == static_cast<Index>(lifted_columns_.size()) &&
                      std::equal(lifted_rows_.begin(), lifted_rows_.end(), j.outerIndexPtr()) &&
                      std::equal(lifted_columns_.begin(), lifted_columns_.end(), j.innerIndexPtr());
    if (!same)
      throw PluginError(fmt::format("{}: sparse_constraint_jacobian ({}x{}, {} stored entries here, {} at the start) "
                                    "changed its size or sparsity pattern: it must not depend on the point",
                                    objective_plugin_, j.rows(), j.cols(), j.nonZeros(), lifted_columns_.size()));
    return j;
  });
}

// Problem: the state above, behind one pointer (problem.hpp: the layout plugins see).
Problem::Problem(const Parametrisation& p, const Objective& objective, std::string objective_plugin,
                 const std::optional<Vector>& model_start)
    : state_(std::make_unique<State>(p, objective, std::move(objective_plugin), model_start)) {}
Problem::~Problem() = default;
Problem::Problem(Problem&&) noexcept = default;
Problem& Problem::operator=(Problem&&) noexcept = default;

Index Problem::variable_count() const { return state_->variable_count(); }
Index Problem::model_variable_count() const { return state_->model_variables_; }
const Vector& Problem::lower() const { return state_->lower_; }
const Vector& Problem::upper() const { return state_->upper_; }
const Vector& Problem::start() const { return state_->start_; }
const Matrix& Problem::linear_matrix() const { return state_->linear_; }
const Vector& Problem::linear_lower() const { return state_->linear_lower_; }
const Vector& Problem::linear_upper() const { return state_->linear_upper_; }
Index Problem::linear_count() const { return state_->linear_count(); }
Index Problem::nonlinear_count() const { return state_->nonlinear_count(); }
const Vector& Problem::nonlinear_lower() const { return state_->nonlinear_lower_; }
const Vector& Problem::nonlinear_upper() const { return state_->nonlinear_upper_; }

double Problem::objective(const VectorRef& x) const { return state_->objective(x); }
Vector Problem::gradient(const VectorRef& x) const { return state_->gradient(x); }
bool Problem::has_hessian() const { return state_->objective_.has_hessian(); }
Matrix Problem::hessian(const VectorRef& x, double sigma, const VectorRef& multipliers) const {
  return state_->hessian(x, sigma, multipliers);
}
Vector Problem::nonlinear(const VectorRef& x) const { return state_->nonlinear(x); }
Matrix Problem::nonlinear_jacobian(const VectorRef& x) const { return state_->nonlinear_jacobian(x); }
SparseRowMatrix Problem::nonlinear_jacobian_sparse(const VectorRef& x) const { return state_->nonlinear_jacobian_sparse(x); }
Index Problem::nonlinear_jacobian_nonzeros() const {
  state_->require_pattern();
  return state_->jacobian_nonzeros_;
}
const std::vector<int>& Problem::nonlinear_jacobian_row_starts() const {
  state_->require_pattern();
  return state_->jacobian_rows_;
}
const std::vector<int>& Problem::nonlinear_jacobian_columns() const {
  state_->require_pattern();
  return state_->jacobian_columns_;
}

bool Problem::liftable() const { return state_->liftable(); }
bool Problem::prefers_lifted() const { return state_->prefers_lifted(); }
Index Problem::parameter_count() const { return state_->parameter_count(); }
const SparseMatrix& Problem::map() const { return liftable() ? state_->composed_->map() : kNoMap; }
const Vector& Problem::offset() const { return liftable() ? state_->composed_->offset() : kNoOffset; }
Vector Problem::lift(const VectorRef& x) const { return state_->lift(x); }
double Problem::lifted_objective(const VectorRef& v) const { return state_->lifted_objective(v); }
Vector Problem::lifted_gradient(const VectorRef& v) const { return state_->lifted_gradient(v); }
Matrix Problem::lifted_hessian(const VectorRef& v, double sigma, const VectorRef& multipliers) const {
  return state_->lifted_hessian(v, sigma, multipliers);
}
Vector Problem::lifted_nonlinear(const VectorRef& v) const { return state_->lifted_nonlinear(v); }
SparseRowMatrix Problem::lifted_jacobian_sparse(const VectorRef& v) const { return state_->lifted_jacobian_sparse(v); }
const std::vector<int>& Problem::lifted_jacobian_row_starts() const { return state_->lifted_rows_; }
const std::vector<int>& Problem::lifted_jacobian_columns() const { return state_->lifted_columns_; }

double Problem::constraint_violation(const VectorRef& x) const { return state_->constraint_violation(x); }
EvaluationCounts Problem::counts() const { return state_->counts_; }
void Problem::reset_counts() { state_->counts_ = {}; }
Vector Problem::with_auxiliary_start(const VectorRef& model_x) const { return state_->with_auxiliary_start(model_x); }

void Problem::set_observer(Observer observer) {
  state_->observer_ = std::move(observer);
  state_->observed_ = 0;
}

void Problem::set_time_limit(std::chrono::steady_clock::time_point limit, std::chrono::steady_clock::time_point stop) {
  state_->limit_ = limit;
  state_->deadline_ = stop;
}
double Problem::seconds_left() const {
  if (state_->limit_ == std::chrono::steady_clock::time_point::max()) return std::numeric_limits<double>::infinity();
  return std::max(0.0, std::chrono::duration<double>(state_->limit_ - std::chrono::steady_clock::now()).count());
}
bool Problem::time_limit_reached() const { return state_->time_limit_reached_; }
const Vector& Problem::best_point() const { return state_->best_x_; }
double Problem::best_objective() const { return state_->best_objective_; }
void Problem::rethrow_fault() const {
  if (state_->fault_) std::rethrow_exception(state_->fault_);
}

}  // namespace cfw
