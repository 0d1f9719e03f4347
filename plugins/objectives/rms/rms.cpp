// Eq. (21)/(29a): z = sum_i w_f,i RMS|f_i| + w_n,i RMS|n_i|. Each RMS is sqrt(y^T G y) with
// y = [x; 1] and G accumulated once over the samples, so an evaluation costs O(variables^2)
// whatever the number of samples.
#include "../common/rms_terms.hpp"

#include <cfw/plugin.hpp>

namespace {

using cfw::Matrix;
using cfw::Vector;

class RmsObjective final : public cfw::Objective {
 public:
  explicit RmsObjective(const cfw::Options& options) : options_(options), mode_(cfw::objectives::moment_mode(options)) {}

  static cfw::PluginInfo info() {
    return {cfw::PluginKind::objective,
            "rms",
            "1.0.0",
            "weighted sum of the RMS constraint force and moment magnitudes at every joint (eq. 21)",
            cfw::objectives::rms_options(),
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    terms_.set(reactions, cfw::objectives::reaction_terms(reactions, options_));
  }

  // The objective is exactly a weighted sum of norms of affine maps of x.
  std::vector<cfw::NormTerm> certificate_terms(const cfw::VectorRef&) const override { return terms_.certificate_terms(); }

  double value(const cfw::VectorRef& x) const override { return terms_.value(x); }
  Vector gradient(const cfw::VectorRef& x) const override { return terms_.gradient(x); }
  bool has_hessian() const override { return true; }
  Matrix hessian(const cfw::VectorRef& x) const override { return terms_.hessian(x); }
  std::optional<cfw::MomentMode> moment_mode() const override { return mode_; }

 private:
  cfw::Options options_;
  cfw::MomentMode mode_;
  cfw::objectives::RmsTerms terms_;
};

}  // namespace

CFW_EXPORT_OBJECTIVE(RmsObjective)
