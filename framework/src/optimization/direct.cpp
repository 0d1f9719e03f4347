// Direct evaluation (Evaluation::direct): the objective recomputed from scratch at every point by
// direct Newton-Euler over all samples on the design robot, with central finite-difference
// gradients and no Hessian -- the way the paper's MATLAB set-up evaluates it. Its reactions come
// from reaction_wrenches (dynamics.cpp), which shares only the joint transforms with the regressor,
// so it doubles as a cross-check of the Gram matrices; `cfw bench` measures what the regressor
// saves (docs/performance.md).
#include <cfw/error.hpp>
#include <cfw/optimization.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cfw {

namespace {

// The options of rms (plugins/objectives/rms) that the direct evaluation implements.
constexpr const char* kDirectRmsOptions[] = {"force_weight", "moment_weight", "moment"};

constexpr const char* kOwner = "evaluation direct";

// The rms plugin's options with the plugin's own declared defaults (so both paths read the same
// values), refusing any the direct evaluation does not implement.
Options direct_rms_options(const PluginRegistry& registry, const OptimizationRequest& request) {
  if (request.objective != "rms")
    throw OptionError(fmt::format("{}: objective '{}' has no direct evaluation; only rms (the paper's objective, eq. 21) "
                                  "has one: use evaluation regressor for {}",
                                  kOwner, request.objective, request.objective));
  const PluginInfo info = registry.find(PluginKind::objective, request.objective).info;
  const Options options = Options::parse("objective rms", info.options, request.objective_options,
                                         info.native_option_prefix);
  for (const auto& option : request.objective_options) {
    const std::string& key = option.first;  // not a structured binding: clang 14 cannot capture one
    if (std::find_if(std::begin(kDirectRmsOptions), std::end(kDirectRmsOptions),
                     [&](const char* name) { return key == name; }) == std::end(kDirectRmsOptions))
      throw OptionError(fmt::format("{}: objective rms option '{}' is not implemented in direct evaluation (only "
                                    "force_weight, moment_weight, moment are)",
                                    kOwner, key));
  }
  return options;
}

// One value or one per joint, non-negative (the rms plugin's rule and wording).
Vector per_joint(const std::vector<double>& values, const char* name, Index joints) {
  if (static_cast<Index>(values.size()) != 1 && static_cast<Index>(values.size()) != joints)
    throw OptionError(fmt::format("objective rms: {} has {} values; give one, or one per joint ({})", name,
                                  values.size(), joints));
  for (const double v : values)
    if (v < 0) throw OptionError(fmt::format("objective rms: {} must be non-negative, got {}", name, v));
  return values.size() == 1 ? Vector::Constant(joints, values[0])
                            : Vector(Eigen::Map<const Vector>(values.data(), joints));
}

// z = sum_i w_f,i RMS|f_i| + w_n,i RMS|n_i| (eq. 21), the RMS over the duty cycle, from the
// wrenches of reaction_wrenches at every sample.
class DirectRmsObjective final : public Objective {
 public:
  DirectRmsObjective(const OptimizationRequest& request, const Options& options, const Parametrisation& parametrisation)
      : robot_(request.robot),
        map_(parametrisation.map),
        offset_(parametrisation.offset),
        // joints x samples: each sample's state is a contiguous column (no copy per call)
        q_(request.trajectory.q.transpose()),
        qd_(request.trajectory.qd.transpose()),
        qdd_(request.trajectory.qdd.transpose()),
        sample_weights_(request.trajectory.sample_weights()) {
    require_same_joints(request.trajectory, robot_.source, robot_.joint_count());
    const Index n = robot_.joint_count();
    if (map_.rows() != n * kLinkParameters || offset_.size() != map_.rows())
      throw Error(fmt::format("{}: parametrisation of {} parameters for {} links", kOwner, map_.rows(), n));
    const MomentMode mode = options.text("moment") == "constraint" ? MomentMode::constraint : MomentMode::full;
    const Vector force = per_joint(options.real_list("force_weight"), "force_weight", n);
    const Vector moment = per_joint(options.real_list("moment_weight"), "moment_weight", n);
    for (Index i = 0; i < n; ++i) {
      const JointType type = robot_.links[i].joint;
      for (const auto& [quantity, weight] : {std::pair{Quantity::force, force[i]}, {Quantity::moment, moment[i]}})
        if (weight != 0) terms_.push_back({i, wrench_rows(type, quantity, mode), weight});
    }
  }

  void prepare(const ReactionModel&) override {}

  double value(const VectorRef& x) const override {
    const Robot design = robot_.with_inertial_parameters(map_ * x.head(map_.cols()) + offset_);
    std::vector<double> mean_squares(terms_.size(), 0.0);
    for (Index s = 0; s < q_.cols(); ++s) {
      const std::vector<Wrench> wrenches = reaction_wrenches(design, q_.col(s), qd_.col(s), qdd_.col(s));
      for (std::size_t k = 0; k < terms_.size(); ++k) {
        const Wrench& w = wrenches[static_cast<std::size_t>(terms_[k].joint)];
        double square = 0;
        for (const Index r : terms_[k].rows) square += w[r] * w[r];
        mean_squares[k] += sample_weights_[s] * square;
      }
    }
    double z = 0;
    for (std::size_t k = 0; k < terms_.size(); ++k) z += terms_[k].weight * std::sqrt(mean_squares[k]);
    return z;
  }

  // Central differences, step h_i = eps^(1/3) max(1, |x_i|): the truncation error h^2 f''' / 6
  // and the round-off eps |f| / h balance there (relative accuracy ~ eps^(2/3), about 4e-11).
  Vector gradient(const VectorRef& x) const override {
    const double relative = std::cbrt(std::numeric_limits<double>::epsilon());
    Vector g(x.size());
    Vector point = x;
    for (Index i = 0; i < x.size(); ++i) {
      const double h = relative * std::max(1.0, std::abs(x[i]));
      const double up = x[i] + h, down = x[i] - h;  // up - down: the step actually taken
      point[i] = up;
      const double f_up = value(point);
      point[i] = down;
      const double f_down = value(point);
      point[i] = x[i];
      g[i] = (f_up - f_down) / (up - down);
    }
    return g;
  }

 private:
  struct Term {
    Index joint;
    std::vector<Index> rows;
    double weight;
  };
  Robot robot_;
  SparseMatrix map_;
  Vector offset_;
  Matrix q_, qd_, qdd_;
  Vector sample_weights_;
  std::vector<Term> terms_;
};

}  // namespace

std::string to_string(Evaluation evaluation) {
  return evaluation == Evaluation::direct ? "direct" : "regressor";
}

Evaluation parse_evaluation(const std::string& text, const std::string& where) {
  if (text == "regressor") return Evaluation::regressor;
  if (text == "direct") return Evaluation::direct;
  const std::string suggestion = closest_match(text, {"regressor", "direct"});
  throw OptionError(fmt::format("{}: unknown evaluation '{}'{}; expected regressor or direct", where, text,
                                suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion)));
}

void check_direct_evaluation(const PluginRegistry& registry, const OptimizationRequest& request) {
  direct_rms_options(registry, request);
}

std::shared_ptr<Objective> direct_objective(const PluginRegistry& registry, const OptimizationRequest& request,
                                            const Parametrisation& parametrisation) {
  return std::make_shared<DirectRmsObjective>(request, direct_rms_options(registry, request), parametrisation);
}

}  // namespace cfw
