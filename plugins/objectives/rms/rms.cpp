// Eq. (21)/(29a): z = sum_i w_f,i RMS|f_i| + w_n,i RMS|n_i|. Each RMS is sqrt(y^T G y) with
// y = [x; 1] and G accumulated once over the samples, so an evaluation costs O(variables^2)
// whatever the number of samples.
#include "../common/rms_terms.hpp"

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

class RmsObjective final : public cfw::Objective {
 public:
  explicit RmsObjective(const cfw::Options& options)
      : force_weights_(options.real_list("force_weight")),
        moment_weights_(options.real_list("moment_weight")),
        mode_(cfw::objectives::moment_mode(options)) {}

  static cfw::PluginInfo info() {
    return {cfw::PluginKind::objective,
            "rms",
            "1.0.0",
            "weighted sum of the RMS constraint force and moment magnitudes at every joint (eq. 21)",
            cfw::objectives::rms_options(),
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    const Index n = reactions.joint_count();
    const Vector force = per_joint(force_weights_, "force_weight", n);
    const Vector moment = per_joint(moment_weights_, "moment_weight", n);
    std::vector<Matrix> grams;
    std::vector<double> weights;
    for (Index i = 0; i < n; ++i) {
      const cfw::JointType type = reactions.joint_type(i);
      for (const auto& [quantity, weight] : {std::pair{cfw::Quantity::force, force[i]}, {cfw::Quantity::moment, moment[i]}}) {
        if (weight == 0) continue;
        grams.push_back(reactions.mean_square_gram(i, cfw::wrench_rows(type, quantity, mode_)));
        weights.push_back(weight);
      }
    }
    terms_.set(grams, weights, reactions.variable_count());
  }

  // The objective is exactly a weighted sum of norms of affine maps of x.
  std::vector<cfw::NormTerm> certificate_terms(const cfw::VectorRef&) const override { return terms_.certificate_terms(); }

  double value(const cfw::VectorRef& x) const override { return terms_.value(x); }
  Vector gradient(const cfw::VectorRef& x) const override { return terms_.gradient(x); }
  bool has_hessian() const override { return true; }
  Matrix hessian(const cfw::VectorRef& x) const override { return terms_.hessian(x); }
  std::optional<cfw::MomentMode> moment_mode() const override { return mode_; }

 private:
  Vector per_joint(const std::vector<double>& values, const char* name, Index joints) const {
    return cfw::objectives::spread_weights(values, "objective rms", name, joints);
  }

  std::vector<double> force_weights_, moment_weights_;
  cfw::MomentMode mode_;
  cfw::objectives::RmsTerms terms_;
};

}  // namespace

CFW_EXPORT_OBJECTIVE(RmsObjective)
