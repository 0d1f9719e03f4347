// The assembled optimisation problem: the one value type that every solver sees. It joins a
// model's parametrisation and an objective, checks sizes and finiteness once, and counts
// evaluations, so that plugins hold only their own mathematics. It is also the kernel's boundary
// with the objective (cfw/boundary.hpp): every call into it is made here, and whatever it throws,
// a NaN or infinite entry and a result of the wrong size become a PluginError naming the objective,
// the call and the entry (variable or constraint).
//
//   minimise f(x)  subject to  lower <= x <= upper,
//                              linear_lower <= A x <= linear_upper,
//                              nonlinear_lower <= c(x) <= nonlinear_upper.
#pragma once

#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/types.hpp>

#include <chrono>
#include <exception>
#include <optional>
#include <string>
#include <vector>

namespace cfw {

struct EvaluationCounts {
  long objective = 0, gradient = 0, hessian = 0, constraints = 0, jacobian = 0;
};

// Checks a model's parametrisation: sizes (PluginError), NaN, and bounds or constraint limits
// with min > max (InputError naming the variable or constraint). `model` (a plugin_label) starts
// each message.
void validate(const Parametrisation& parametrisation, const std::string& model = "model");

class Problem {
 public:
  // Throws InputError when bounds or constraints are inconsistent (min > max, NaN), PluginError
  // for sizes. `objective_plugin` (a plugin_label) names the objective in error messages.
  // Solvers start at `model_start` (a warm start; by default the model's start point),
  // projected onto the bounds, with the objective's auxiliary start there.
  Problem(const Parametrisation& parametrisation, const Objective& objective,
          std::string objective_plugin = "objective", const std::optional<Vector>& model_start = std::nullopt);

  // The same start point, for use before a Problem exists (constraint screening chooses its
  // first working set there); unchecked: the Problem built next checks its own.
  static Vector start_point(const Parametrisation& parametrisation, const Objective& objective,
                            const VectorRef& model_x);

  Index variable_count() const { return lower_.size(); }
  Index model_variable_count() const { return model_variables_; }
  const Vector& lower() const { return lower_; }
  const Vector& upper() const { return upper_; }
  const Vector& start() const { return start_; }

  const Matrix& linear_matrix() const { return linear_; }
  const Vector& linear_lower() const { return linear_lower_; }
  const Vector& linear_upper() const { return linear_upper_; }
  Index linear_count() const { return linear_.rows(); }

  Index nonlinear_count() const { return nonlinear_lower_.size(); }
  const Vector& nonlinear_lower() const { return nonlinear_lower_; }
  const Vector& nonlinear_upper() const { return nonlinear_upper_; }

  double objective(const VectorRef& x) const;
  Vector gradient(const VectorRef& x) const;
  bool has_hessian() const { return objective_.has_hessian(); }
  // Hessian of the Lagrangian  sigma * f + sum lambda_k c_k (dense, symmetric).
  Matrix hessian(const VectorRef& x, double sigma, const VectorRef& nonlinear_multipliers) const;
  Vector nonlinear(const VectorRef& x) const;
  Matrix nonlinear_jacobian(const VectorRef& x) const;
  // The same as a sparse matrix with a pattern fixed at the start point (PluginError if the
  // objective's pattern changes); dense objectives give every entry.
  SparseRowMatrix nonlinear_jacobian_sparse(const VectorRef& x) const;
  Index nonlinear_jacobian_nonzeros() const;
  // That pattern (compressed rows: nonlinear_count() + 1 row starts, then the column indices),
  // for solvers that ask for the structure apart from the values.
  const std::vector<int>& nonlinear_jacobian_row_starts() const;
  const std::vector<int>& nonlinear_jacobian_columns() const;

  // The lifted form, when the objective is a ComposedObjective (as in every optimize()): the
  // variables [x; phi; auxiliaries] with the linear equalities phi = map x + offset, and the
  // objective and its constraints as functions of v = [phi; auxiliaries] alone. Its Hessian has
  // the size of v and its Jacobians the map's sparsity, however many variables the model has.
  // prefers_lifted(): the model has more variables than phi, so the lifted form is the smaller
  // one (then the x-space Jacobian pattern above is only built when asked for).
  bool liftable() const { return composed_ != nullptr; }
  bool prefers_lifted() const;
  Index parameter_count() const;      // phi's size; 0 when not liftable
  const SparseMatrix& map() const;    // parameter_count() x model_variable_count()
  const Vector& offset() const;
  Vector lift(const VectorRef& x) const;  // v at x = [model variables; auxiliaries]
  double lifted_objective(const VectorRef& v) const;
  Vector lifted_gradient(const VectorRef& v) const;
  // Hessian of sigma * f + sum lambda_k c_k over v (dense, symmetric, (phi + auxiliaries)^2).
  Matrix lifted_hessian(const VectorRef& v, double sigma, const VectorRef& nonlinear_multipliers) const;
  Vector lifted_nonlinear(const VectorRef& v) const;
  // Sparse over v, with a pattern fixed at lift(start()) (PluginError if it changes).
  SparseRowMatrix lifted_jacobian_sparse(const VectorRef& v) const;
  const std::vector<int>& lifted_jacobian_row_starts() const { return lifted_rows_; }
  const std::vector<int>& lifted_jacobian_columns() const { return lifted_columns_; }

  // Largest violation of any bound or constraint at x (0 when feasible).
  double constraint_violation(const VectorRef& x) const;
  EvaluationCounts counts() const { return counts_; }
  void reset_counts() const { counts_ = {}; }

  // The model variables followed by the objective's auxiliary start at them.
  Vector with_auxiliary_start(const VectorRef& model_x) const;

  // The time limit of a solve. Solvers read seconds_left() (until `limit`) to stop by
  // themselves; past `stop` (a little later, for solvers that do not) every evaluation throws
  // TimeLimitReached. Meanwhile the best point evaluated is kept (best_point). Both
  // time_point::max() lift the limit.
  void set_time_limit(std::chrono::steady_clock::time_point limit, std::chrono::steady_clock::time_point stop) const;
  double seconds_left() const;  // infinity without a limit
  bool time_limit_reached() const { return time_limit_reached_; }
  // Evaluated while a time limit was set: the feasible point (violation <= kFeasible) of lowest objective evaluated,
  // or the least infeasible one when none was feasible; empty when nothing was evaluated.
  const Vector& best_point() const { return best_x_; }
  double best_objective() const { return best_objective_; }
  static constexpr double kFeasible = 1e-6;
  // Rethrows the first PluginError an evaluation raised (every later evaluation rethrows it
  // too), so that a solver that catches it cannot hide it from the kernel.
  void rethrow_fault() const;

 private:
  const Objective& objective_;
  Index model_variables_ = 0;
  Vector lower_, upper_, start_;
  Matrix linear_;
  Vector linear_lower_, linear_upper_;
  Vector nonlinear_lower_, nonlinear_upper_;
  mutable Index jacobian_nonzeros_ = 0;
  mutable std::vector<int> jacobian_rows_, jacobian_columns_;  // the pattern fixed at the start point
  mutable EvaluationCounts counts_;
  // Appended after the members above, which solver plugins read through the inline accessors.
  std::string objective_plugin_;
  std::vector<std::string> variable_names_;  // the model's, then "auxiliary k"
  mutable std::exception_ptr fault_;
  mutable std::chrono::steady_clock::time_point limit_ = std::chrono::steady_clock::time_point::max();
  mutable std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();  // stop
  mutable bool time_limit_reached_ = false;
  mutable Vector best_x_;
  mutable double best_objective_ = 0, best_violation_ = 0;
  const ComposedObjective* composed_ = nullptr;  // the objective, when it is one
  mutable bool pattern_known_ = false;           // jacobian_rows_ and _columns_ are set
  std::vector<int> lifted_rows_, lifted_columns_;  // the lifted Jacobian's pattern at lift(start_)

  template <class Body>
  auto evaluate(const char* call, Body&& body) const;
  void check_point(const VectorRef& x, const char* call) const;
  void check_result(const char* call, const Eigen::Ref<const Matrix>& value, Index rows, Index cols, bool constraint_rows) const;
  void check_finite(const char* call, const SparseRowMatrix& jacobian) const;
  void require_pattern() const;
  void check_lifted_point(const VectorRef& v, const char* call) const;

  void keep_if_best(const VectorRef& x, double value) const;
  Vector constraint_values(const VectorRef& x) const;
};

}  // namespace cfw
