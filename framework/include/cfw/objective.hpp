// Objective: a scalar measure of the reactions to minimise over the design variables.
#pragma once

#include <cfw/model.hpp>
#include <cfw/options.hpp>
#include <cfw/reactions.hpp>
#include <cfw/types.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cfw {

// Constraints an objective adds (e.g. epigraph rows): lower <= c(x) <= upper.
struct NonlinearConstraintBounds {
  Vector lower, upper;
  Index count() const { return lower.size(); }
};

class Objective;

// One term of a convex minorant of an objective, for certificates (cfw/certificate.hpp):
//   weight * max_j || blocks[j] [x; 1] ||_2   over the objective's variables x (no auxiliary
//   ones): the inertial parameters phi for an objective plugin, a model's variables once composed.
// A plain norm (an RMS) has one block; a peak over samples has one per sample (or only the
// samples near the peak at the point asked about: a subset still gives a minorant).
struct NormTerm {
  double weight = 0;
  std::vector<Matrix> blocks;  // each rows x (variables + 1)
};

// Creates objectives by name, from the run's plugin registry, for composite objectives (`sum`).
class ObjectiveFactory {
 public:
  virtual ~ObjectiveFactory();
  virtual std::shared_ptr<Objective> create(const std::string& name, const OptionAssignments& options) const = 0;
};

class Objective {
 public:
  virtual ~Objective();
  // Called once, before prepare(); the factory is valid until prepare() returns. Objectives made
  // of other objectives create them here (the returned pointers keep their libraries loaded).
  virtual void use_factory(const ObjectiveFactory& /*factory*/) {}
  // Precomputes from the reactions; called once. Throws OptionError if an option does not fit
  // the robot (e.g. a weight list of the wrong length).
  virtual void prepare(const ReactionModel& reactions) = 0;

  // Auxiliary variables appended after the model's variables (bounds and start given here).
  // auxiliary_start(model_x) must be the smallest feasible values at model_x (e.g. the true peaks,
  // at least their lower bounds): the kernel evaluates every returned design there, so that
  // value() is the design's objective and the point is feasible.
  virtual Index auxiliary_count() const { return 0; }
  virtual Vector auxiliary_lower() const { return {}; }
  virtual Vector auxiliary_upper() const { return {}; }
  virtual Vector auxiliary_start(const VectorRef& /*model_x*/) const { return {}; }

  // x holds the objective's variables (phi: ReactionModel::variable_count()) followed by the
  // auxiliary ones; model_x above is that first part.
  virtual double value(const VectorRef& x) const = 0;
  virtual Vector gradient(const VectorRef& x) const = 0;
  virtual bool has_hessian() const { return false; }
  virtual Matrix hessian(const VectorRef& x) const;  // dense, symmetric

  // sum_k NormTerm_k(x) <= f(x) everywhere, with equality at `x`: lets the kernel bound the
  // optimum from below. Empty (the default) when the objective has no such form.
  virtual std::vector<NormTerm> certificate_terms(const VectorRef& /*x*/) const { return {}; }

  virtual NonlinearConstraintBounds constraint_bounds() const { return {}; }
  virtual Vector constraints(const VectorRef& x) const;
  virtual Matrix constraint_jacobian(const VectorRef& x) const;  // count x variables
  // For many constraints (epigraph forms over samples): the Jacobian as a sparse matrix whose
  // pattern is the same at every x (store entries that happen to be zero). Solvers that take
  // sparse Jacobians (ipopt) use it; the default converts constraint_jacobian.
  virtual bool has_sparse_jacobian() const { return false; }
  virtual SparseRowMatrix sparse_constraint_jacobian(const VectorRef& x) const;
  // sum_k multipliers_k * Hessian(c_k); only called when has_hessian().
  virtual Matrix constraint_hessian(const VectorRef& x, const VectorRef& multipliers) const;

  // Constraint screening, for objectives with one row per sample (epigraph forms): the solvers
  // see only a working set of the rows (constraint_bounds() and the constraint functions give
  // that set). The kernel calls this before the first solve at the start point, then at each
  // solution; an objective that screens chooses its first working set on the first call and
  // afterwards adds the rows of the full problem violated at x. Returns whether the working set
  // changed: the kernel re-solves, warm-started, until it does not (docs/plugins.md, "Objectives", `max`).
  // auxiliary_start(model x) must be feasible for the full problem: the kernel reports the
  // model variables solved for with those auxiliaries. The default never screens.
  virtual bool update_working_set(const VectorRef& /*x*/) { return false; }

  // The moment (full |n| or its constraint part) this objective measures: the one the report's
  // RMS tables and figures show. None (the default) for objectives that measure no moment
  // (torque); the report then shows full.
  virtual std::optional<MomentMode> moment_mode() const { return std::nullopt; }
};

}  // namespace cfw
