// Objective: a scalar measure of the reactions to minimise over the design variables.
#pragma once

#include <cfw/reactions.hpp>
#include <cfw/types.hpp>

namespace cfw {

// Constraints an objective adds (e.g. epigraph rows): lower <= c(x) <= upper.
struct NonlinearConstraintBounds {
  Vector lower, upper;
  Index count() const { return lower.size(); }
};

class Objective {
 public:
  virtual ~Objective();
  // Precomputes from the reactions; called once. Throws OptionError if an option does not fit
  // the robot (e.g. a weight list of the wrong length).
  virtual void prepare(const ReactionModel& reactions) = 0;

  // Auxiliary variables appended after the model's variables (bounds and start given here).
  virtual Index auxiliary_count() const { return 0; }
  virtual Vector auxiliary_lower() const { return {}; }
  virtual Vector auxiliary_upper() const { return {}; }
  virtual Vector auxiliary_start(const VectorRef& /*model_x*/) const { return {}; }

  // x holds the model variables followed by the auxiliary ones.
  virtual double value(const VectorRef& x) const = 0;
  virtual Vector gradient(const VectorRef& x) const = 0;
  virtual bool has_hessian() const { return false; }
  virtual Matrix hessian(const VectorRef& x) const;  // dense, symmetric

  virtual NonlinearConstraintBounds constraint_bounds() const { return {}; }
  virtual Vector constraints(const VectorRef& x) const;
  virtual Matrix constraint_jacobian(const VectorRef& x) const;  // count x variables
  // sum_k multipliers_k * Hessian(c_k); only called when has_hessian().
  virtual Matrix constraint_hessian(const VectorRef& x, const VectorRef& multipliers) const;
};

}  // namespace cfw
