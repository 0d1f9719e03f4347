// What the objective plugins share of their options: the weight options (one value, or one per
// joint / harmonic: Options::real_list(name, count, item) reads them), the `moment` option, and
// the joints x {force, moment} terms those options ask for. Header-only: each plugin is its own
// shared object.
#pragma once

#include <cfw/newton_euler.hpp>
#include <cfw/options.hpp>
#include <cfw/reactions.hpp>

#include <string>
#include <utility>
#include <vector>

namespace cfw::objectives {

// The range of every weight option (checked by Options::parse): relative weights need no more,
// and a larger one can make the weighted sum overflow to inf.
inline const OptionRange kWeightRange = at_least(0, 1e6);

// A per-joint weight option (force_weight, moment_weight), `what` naming the quantity it weighs.
// Options::real_list(name, joints, "joint") reads it.
inline OptionSpec weight_option(const char* name, const std::string& what) {
  return {name, OptionType::real_list, "0.5", "weight of each joint's " + what + ": one value or one per joint", {},
          kWeightRange};
}

// The `moment` option of an objective that measures moments, with its help text, and its value.
inline OptionSpec moment_option(const std::string& help) {
  return {"moment", OptionType::choice, "full", help, {"full", "constraint"}, {}};
}
inline MomentMode moment_mode(const Options& options) {
  return options.text("moment") == "constraint" ? MomentMode::constraint : MomentMode::full;
}

// rms's options, which rms_direct shares (both evaluations of one request read the same values).
inline std::vector<OptionSpec> rms_options() {
  return {weight_option("force_weight", "RMS force"), weight_option("moment_weight", "RMS moment"),
          moment_option("full: |n| with the drive torque (the paper); constraint: the part the bearings carry (and the "
                        "force without its component along a prismatic axis)")};
}

// One term of an objective: the magnitude of some rows of one joint's reaction wrench, weighted.
struct ReactionTerm {
  Index joint;
  std::vector<Index> rows;  // wrench rows (WrenchRow)
  double weight;
};

// The terms force_weight, moment_weight and moment ask for: every joint's force and moment, in
// that order, those of weight 0 left out.
inline std::vector<ReactionTerm> reaction_terms(const ReactionModel& reactions, const Options& options) {
  const Index n = reactions.joint_count();
  const std::vector<double> force = options.real_list("force_weight", static_cast<std::size_t>(n), "joint");
  const std::vector<double> moment = options.real_list("moment_weight", static_cast<std::size_t>(n), "joint");
  const MomentMode mode = moment_mode(options);
  std::vector<ReactionTerm> terms;
  for (Index i = 0; i < n; ++i) {
    const auto at = static_cast<std::size_t>(i);
    for (const auto& [quantity, weight] : {std::pair{Quantity::force, force[at]}, {Quantity::moment, moment[at]}})
      if (weight != 0) terms.push_back({i, wrench_rows(reactions.joint_type(i), quantity, mode), weight});
  }
  return terms;
}

}  // namespace cfw::objectives
