// z = sum_i w_i RMS(tau_i): the RMS drive effort per joint (the wrench component on the joint
// axis: moment_z for a revolute joint, force_z for a prismatic one), weighted over the joints.
// Like rms, each RMS is sqrt(y^T G y) with y = [x; 1] and G the mean-square Gram over the duty
// cycle (the trajectory's sample weights, so task sets count by share), accumulated once: an
// evaluation costs O(variables^2) whatever the number of samples. Exact gradient and Hessian.
#include "../common/rms_terms.hpp"

#include <cfw/plugin.hpp>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

class TorqueObjective final : public cfw::Objective {
 public:
  explicit TorqueObjective(const cfw::Options& options) : options_(options) {}

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::objective,
            "torque",
            "1.0.0",
            "weighted sum of the RMS drive torque (revolute) or force (prismatic) at every joint",
            {{"weight", OptionType::real_list, "1", "weight of each joint's RMS drive effort: one value or one per joint",
              {}, cfw::objectives::kWeightRange}},
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    const Index n = reactions.joint_count();
    const std::vector<double> weights = options_.real_list("weight", static_cast<std::size_t>(n), "joint");
    std::vector<cfw::objectives::ReactionTerm> terms;
    for (Index i = 0; i < n; ++i) {
      const double weight = weights[static_cast<std::size_t>(i)];
      const Index drive = reactions.joint_type(i) == cfw::JointType::revolute ? cfw::moment_z : cfw::force_z;
      if (weight != 0) terms.push_back({i, {drive}, weight});
    }
    terms_.set(reactions, terms);
  }

  // The objective is exactly a weighted sum of norms of affine maps of x.
  std::vector<cfw::NormTerm> certificate_terms(const cfw::VectorRef&) const override { return terms_.certificate_terms(); }

  double value(const cfw::VectorRef& x) const override { return terms_.value(x); }
  Vector gradient(const cfw::VectorRef& x) const override { return terms_.gradient(x); }
  bool has_hessian() const override { return true; }
  Matrix hessian(const cfw::VectorRef& x) const override { return terms_.hessian(x); }

 private:
  cfw::Options options_;
  cfw::objectives::RmsTerms terms_;  // one term per joint with a non-zero weight
};

}  // namespace

CFW_EXPORT_OBJECTIVE(TorqueObjective)
