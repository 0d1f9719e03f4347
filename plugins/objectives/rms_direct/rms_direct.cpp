// rms evaluated directly (`cfw run --evaluation direct` selects it for rms): z = sum_i w_f,i
// RMS|f_i| + w_n,i RMS|n_i| (eq. 21) recomputed from scratch at every point by direct
// Newton-Euler (reaction_wrenches) over every sample on the design robot, with central
// finite-difference gradients and no Hessian -- the way the paper's MATLAB set-up evaluates it.
// reaction_wrenches shares only the joint transforms with the regressor, so this doubles as a
// cross-check of rms's Gram matrices; `cfw bench` measures what the regressor saves
// (docs/performance.md). No certificate: it has no convex form of its own.
#include "../common/reaction_terms.hpp"

#include <cfw/dynamics.hpp>
#include <cfw/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace {

using cfw::Index;
using cfw::Vector;

class RmsDirectObjective final : public cfw::Objective {
 public:
  explicit RmsDirectObjective(const cfw::Options& options)
      : options_(options), mode_(cfw::objectives::moment_mode(options)) {}

  // rms's options, as rms declares them: both evaluations of one request read the same values.
  static cfw::PluginInfo info() {
    return {cfw::PluginKind::objective,
            "rms_direct",
            "1.0.0",
            "rms (eq. 21) by direct Newton-Euler over every sample at every evaluation, finite-difference gradients "
            "(--evaluation direct)",
            cfw::objectives::rms_options(),
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    robot_ = reactions.robot();
    const cfw::Trajectory& trajectory = reactions.trajectory();
    // joints x samples: each sample's state is a contiguous column (no copy per call)
    q_ = trajectory.q.transpose();
    qd_ = trajectory.qd.transpose();
    qdd_ = trajectory.qdd.transpose();
    sample_weights_ = trajectory.sample_weights();
    terms_ = cfw::objectives::reaction_terms(reactions, options_);
  }

  double value(const cfw::VectorRef& phi) const override {
    const cfw::Robot design = robot_.with_inertial_parameters(phi.head(robot_.joint_count() * cfw::kLinkParameters));
    std::vector<double> mean_squares(terms_.size(), 0.0);
    for (Index s = 0; s < q_.cols(); ++s) {
      const std::vector<cfw::Wrench> wrenches = cfw::reaction_wrenches(design, q_.col(s), qd_.col(s), qdd_.col(s));
      for (std::size_t k = 0; k < terms_.size(); ++k) {
        const cfw::Wrench& w = wrenches[static_cast<std::size_t>(terms_[k].joint)];
        double square = 0;
        for (const Index r : terms_[k].rows) square += w[r] * w[r];
        mean_squares[k] += sample_weights_[s] * square;
      }
    }
    double z = 0;
    for (std::size_t k = 0; k < terms_.size(); ++k) z += terms_[k].weight * std::sqrt(mean_squares[k]);
    return z;
  }

  // Central differences, step h_i = eps^(1/3) max(1, |phi_i|): the truncation error h^2 f''' / 6
  // and the round-off eps |f| / h balance there (relative accuracy ~ eps^(2/3), about 4e-11).
  Vector gradient(const cfw::VectorRef& phi) const override {
    const double relative = std::cbrt(std::numeric_limits<double>::epsilon());
    Vector g(phi.size());
    Vector point = phi;
    for (Index i = 0; i < phi.size(); ++i) {
      const double h = relative * std::max(1.0, std::abs(phi[i]));
      const double up = phi[i] + h, down = phi[i] - h;  // up - down: the step actually taken
      point[i] = up;
      const double f_up = value(point);
      point[i] = down;
      const double f_down = value(point);
      point[i] = phi[i];
      g[i] = (f_up - f_down) / (up - down);
    }
    return g;
  }

  std::optional<cfw::MomentMode> moment_mode() const override { return mode_; }

 private:
  cfw::Options options_;
  cfw::MomentMode mode_;
  cfw::Robot robot_;
  cfw::Matrix q_, qd_, qdd_;
  Vector sample_weights_;
  std::vector<cfw::objectives::ReactionTerm> terms_;
};

}  // namespace

CFW_EXPORT_OBJECTIVE(RmsDirectObjective)
