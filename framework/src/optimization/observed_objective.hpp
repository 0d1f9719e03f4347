// An objective that calls a function after each value() of the one it forwards to: how optimize()
// reports a solve's evaluations as they happen (OptimizationRequest::on_evaluation) without a
// change to Problem, whose layout is part of the plugin ABI.
#pragma once

#include <cfw/objective.hpp>

#include <functional>
#include <utility>

namespace cfw {

class ObservedObjective final : public Objective {
 public:
  using Observer = std::function<void(long evaluation, double value)>;
  ObservedObjective(Objective& objective, Observer observer)
      : objective_(objective), observer_(std::move(observer)) {}

  // Only evaluations between observe(true) and observe(false) are reported, numbered from 1.
  void observe(bool on) const {
    observing_ = on;
    evaluations_ = 0;
  }

  // Already prepared: optimize() wraps the objective after prepare().
  void prepare(const ReactionModel&) override {}
  Index auxiliary_count() const override { return objective_.auxiliary_count(); }
  Vector auxiliary_lower() const override { return objective_.auxiliary_lower(); }
  Vector auxiliary_upper() const override { return objective_.auxiliary_upper(); }
  Vector auxiliary_start(const VectorRef& model_x) const override { return objective_.auxiliary_start(model_x); }
  double value(const VectorRef& x) const override {
    const double v = objective_.value(x);
    if (observing_ && observer_) observer_(++evaluations_, v);
    return v;
  }
  Vector gradient(const VectorRef& x) const override { return objective_.gradient(x); }
  bool has_hessian() const override { return objective_.has_hessian(); }
  Matrix hessian(const VectorRef& x) const override { return objective_.hessian(x); }
  std::vector<NormTerm> certificate_terms(const VectorRef& x) const override { return objective_.certificate_terms(x); }
  NonlinearConstraintBounds constraint_bounds() const override { return objective_.constraint_bounds(); }
  Vector constraints(const VectorRef& x) const override { return objective_.constraints(x); }
  Matrix constraint_jacobian(const VectorRef& x) const override { return objective_.constraint_jacobian(x); }
  bool has_sparse_jacobian() const override { return objective_.has_sparse_jacobian(); }
  SparseRowMatrix sparse_constraint_jacobian(const VectorRef& x) const override {
    return objective_.sparse_constraint_jacobian(x);
  }
  Matrix constraint_hessian(const VectorRef& x, const VectorRef& multipliers) const override {
    return objective_.constraint_hessian(x, multipliers);
  }
  bool update_working_set(const VectorRef& x) override { return objective_.update_working_set(x); }
  std::optional<MomentMode> moment_mode() const override { return objective_.moment_mode(); }

 private:
  Objective& objective_;
  Observer observer_;
  mutable bool observing_ = false;
  mutable long evaluations_ = 0;
};

}  // namespace cfw
