// The kernel's composition of an objective over the inertial parameters with a model's map
// (private to libcfw: plugins see objectives over phi and Problem's lifted form, never this).
#pragma once

#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/types.hpp>

#include <string>
#include <vector>

namespace cfw {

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
