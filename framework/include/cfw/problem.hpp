// The assembled optimisation problem: the one value type that every solver sees. It joins a
// model's parametrisation and an objective, checks sizes and finiteness once, and counts
// evaluations, so that plugins hold only their own mathematics.
//
//   minimise f(x)  subject to  lower <= x <= upper,
//                              linear_lower <= A x <= linear_upper,
//                              nonlinear_lower <= c(x) <= nonlinear_upper.
#pragma once

#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/types.hpp>

#include <optional>
#include <string>
#include <vector>

namespace cfw {

struct EvaluationCounts {
  long objective = 0, gradient = 0, hessian = 0, constraints = 0, jacobian = 0;
};

// Checks a model's parametrisation: sizes (PluginError), NaN, and bounds or constraint limits
// with min > max (InputError naming the variable or constraint).
void validate(const Parametrisation& parametrisation);

class Problem {
 public:
  // Throws InputError when bounds or constraints are inconsistent (min > max, NaN, sizes).
  // Solvers start at start_point(model_start), by default at the model's start point.
  Problem(const Parametrisation& parametrisation, const Objective& objective,
          const std::optional<Vector>& model_start = std::nullopt);

  // model_x projected onto the model's bounds, followed by the objective's auxiliary start there.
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
  Index nonlinear_jacobian_nonzeros() const { return jacobian_nonzeros_; }

  // Largest violation of any bound or constraint at x (0 when feasible).
  double constraint_violation(const VectorRef& x) const;
  EvaluationCounts counts() const { return counts_; }
  void reset_counts() const { counts_ = {}; }

 private:
  const Objective& objective_;
  Index model_variables_ = 0;
  Vector lower_, upper_, start_;
  Matrix linear_;
  Vector linear_lower_, linear_upper_;
  Vector nonlinear_lower_, nonlinear_upper_;
  Index jacobian_nonzeros_ = 0;
  std::vector<int> jacobian_rows_, jacobian_columns_;  // the pattern fixed at the start point
  mutable EvaluationCounts counts_;
};

}  // namespace cfw
