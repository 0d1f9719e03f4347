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

// An objective over a model's variables x (followed by the auxiliary ones), made of an objective
// over the inertial parameters phi (every objective plugin: it prepares on a ReactionModel) and
// the model's map phi = map x + offset. The kernel's one composition with the map: value and
// auxiliaries at lift(x), gradient map^T g, Hessian map^T H map (dense in x: for small models),
// constraints and Jacobian J map, working sets at lift(x), certificate blocks B [map offset; 0 1].
// Problem also gives solvers the inner objective and the map (Problem::lifted_objective ...): a
// formulation whose Hessian and Jacobians stay sparse however many variables the model has.
class ComposedObjective final : public Objective {
 public:
  // `inner` is prepared; it must outlive this. Throws Error when the map is not 10n x variables.
  // The inner objective's results are checked (size, finiteness) before they are composed: a
  // PluginError naming `plugin` (a plugin_label), the call and the inertial parameter.
  ComposedObjective(Objective& inner, const Parametrisation& parametrisation, std::string plugin = "objective");
  const Objective& inner() const { return inner_; }
  const SparseMatrix& map() const { return map_; }
  const Vector& offset() const { return offset_; }
  Index model_variable_count() const { return map_.cols(); }
  Index parameter_count() const { return map_.rows(); }
  // [map x + offset; auxiliaries], for x = [model variables; auxiliaries].
  Vector lift(const VectorRef& x) const;
  // The inner objective's derivatives at v = lift(x), checked (size, finiteness): what is composed
  // below, and what a solver of the lifted form (Problem::lifted_gradient ...) takes as it is.
  Vector lifted_gradient(const VectorRef& v) const;
  Matrix lifted_hessian(const VectorRef& v) const;
  Matrix lifted_constraint_hessian(const VectorRef& v, const VectorRef& multipliers) const;
  SparseRowMatrix lifted_sparse_jacobian(const VectorRef& v) const;

  void prepare(const ReactionModel&) override {}  // the inner objective is prepared already
  Index auxiliary_count() const override { return inner_.auxiliary_count(); }
  Vector auxiliary_lower() const override { return inner_.auxiliary_lower(); }
  Vector auxiliary_upper() const override { return inner_.auxiliary_upper(); }
  Vector auxiliary_start(const VectorRef& model_x) const override;
  double value(const VectorRef& x) const override { return inner_.value(lift(x)); }
  Vector gradient(const VectorRef& x) const override;
  bool has_hessian() const override { return inner_.has_hessian(); }
  Matrix hessian(const VectorRef& x) const override;
  std::vector<NormTerm> certificate_terms(const VectorRef& x) const override;
  NonlinearConstraintBounds constraint_bounds() const override { return inner_.constraint_bounds(); }
  Vector constraints(const VectorRef& x) const override { return inner_.constraints(lift(x)); }
  Matrix constraint_jacobian(const VectorRef& x) const override;
  bool has_sparse_jacobian() const override { return inner_.has_sparse_jacobian(); }
  SparseRowMatrix sparse_constraint_jacobian(const VectorRef& x) const override;
  Matrix constraint_hessian(const VectorRef& x, const VectorRef& multipliers) const override;
  bool update_working_set(const VectorRef& x) override { return inner_.update_working_set(lift(x)); }
  std::optional<MomentMode> moment_mode() const override { return inner_.moment_mode(); }

 private:
  // d lift / dx: diag(map, I) for `auxiliaries` auxiliary variables.
  SparseMatrix lifting(Index auxiliaries) const;
  // L^T H L for a Hessian H over lift(x), dense in x (refused beyond the memory limit).
  Matrix composed_hessian(const Matrix& hessian, Index auxiliaries) const;
  // Throws PluginError unless `result` is rows x cols and finite; columns (and rows, unless they
  // are constraints) index lift(x).
  void check(const char* call, const Eigen::Ref<const Matrix>& result, Index rows, Index cols, bool constraint_rows) const;
  void check(const char* call, const SparseRowMatrix& result, Index rows, Index cols) const;
  std::string entry_name(Index entry) const;  // "link 2 Ixx", "auxiliary 3"
  // A run of consecutive model variables that move one link's 10 parameters only, its block of
  // the map stored dense (10 x count): what every model's map is made of (a variable belongs to a
  // link), and dense 10-row products vectorise where the sparse ones chase indices: a fifth of
  // the time at 10^5 variables (docs/performance.md).
  struct LinkColumns {
    Index link = 0, first = 0;
    Eigen::Matrix<double, kLinkParameters, Eigen::Dynamic> values;
  };
  // The map as such runs, or empty when a column moves two links' parameters or the runs would be
  // mostly zeros (then the sparse map is used).
  static std::vector<LinkColumns> link_columns(const SparseMatrix& map);
  Vector map_times(const VectorRef& x) const;             // map x, x over the model's variables
  void map_transpose_times(const VectorRef& g, Eigen::Ref<Vector> result) const;  // result = map^T g, g over phi
  // map x + offset, kept for the last x: solvers ask for the value, then the gradient (and the
  // constraints) at one point, and each product is a pass over the map. One ComposedObjective
  // serves one solve at a time (optimize() makes one per run), so the cache needs no lock.
  const Vector& parameters(const VectorRef& x) const;
  Objective& inner_;
  SparseMatrix map_;
  Vector offset_;
  std::string plugin_;
  std::vector<LinkColumns> runs_;
  mutable Vector cached_x_, cached_phi_;
};

}  // namespace cfw
