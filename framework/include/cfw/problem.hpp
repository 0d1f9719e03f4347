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
#include <functional>
#include <memory>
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

// Opaque: one pointer to state that only libcfw sees, every member out of line, so that what a
// Problem keeps (counts, fault, time limit, best point, Jacobian patterns) can change without
// changing what a solver compiled against it relies on. Solvers get a const Problem: its
// evaluations are const (they count and keep the best point inside); only the kernel, which owns
// the Problem, sets the time limit, the observer and the counts.
class Problem {
 public:
  // Throws InputError when bounds or constraints are inconsistent (min > max, NaN), PluginError
  // for sizes. `objective_plugin` (a plugin_label) names the objective in error messages.
  // Solvers start at `model_start` (a warm start; by default the model's start point),
  // projected onto the bounds, with the objective's auxiliary start there.
  Problem(const Parametrisation& parametrisation, const Objective& objective,
          std::string objective_plugin = "objective", const std::optional<Vector>& model_start = std::nullopt);
  ~Problem();
  Problem(Problem&&) noexcept;
  Problem& operator=(Problem&&) noexcept;

  // The same start point, for use before a Problem exists (constraint screening chooses its
  // first working set there); unchecked: the Problem built next checks its own.
  static Vector start_point(const Parametrisation& parametrisation, const Objective& objective,
                            const VectorRef& model_x);

  Index variable_count() const;
  Index model_variable_count() const;
  const Vector& lower() const;
  const Vector& upper() const;
  const Vector& start() const;

  const Matrix& linear_matrix() const;
  const Vector& linear_lower() const;
  const Vector& linear_upper() const;
  Index linear_count() const;

  Index nonlinear_count() const;
  const Vector& nonlinear_lower() const;
  const Vector& nonlinear_upper() const;

  double objective(const VectorRef& x) const;
  Vector gradient(const VectorRef& x) const;
  bool has_hessian() const;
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
  bool liftable() const;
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
  const std::vector<int>& lifted_jacobian_row_starts() const;
  const std::vector<int>& lifted_jacobian_columns() const;

  // Largest violation of any bound or constraint at x (0 when feasible).
  double constraint_violation(const VectorRef& x) const;
  EvaluationCounts counts() const;
  void reset_counts();

  // The model variables followed by the objective's auxiliary start at them.
  Vector with_auxiliary_start(const VectorRef& model_x) const;

  // Called after each objective value (objective() or lifted_objective()) with the number of
  // values since it was set, from 1, and the value: how a solve's progress is reported
  // (OptimizationRequest::on_evaluation). An empty function (the default) observes nothing.
  using Observer = std::function<void(long evaluation, double value)>;
  void set_observer(Observer observer);

  // The time limit of a solve. Solvers read seconds_left() (until `limit`) to stop by
  // themselves; past `stop` (a little later, for solvers that do not) every evaluation throws
  // TimeLimitReached. Meanwhile the best point evaluated is kept (best_point). Both
  // time_point::max() lift the limit.
  void set_time_limit(std::chrono::steady_clock::time_point limit, std::chrono::steady_clock::time_point stop);
  double seconds_left() const;  // infinity without a limit
  bool time_limit_reached() const;
  // Evaluated while a time limit was set: the feasible point (violation <= kFeasible) of lowest objective evaluated,
  // or the least infeasible one when none was feasible; empty when nothing was evaluated.
  const Vector& best_point() const;
  double best_objective() const;
  static constexpr double kFeasible = 1e-6;
  // Rethrows the first PluginError an evaluation raised (every later evaluation rethrows it
  // too), so that a solver that catches it cannot hide it from the kernel.
  void rethrow_fault() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace cfw
