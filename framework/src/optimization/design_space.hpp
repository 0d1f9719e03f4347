// Where the solver works (a step of optimize(), cfw/optimization.hpp): private to libcfw, since it
// holds the kernel's Reduction (reduction.hpp).
#pragma once

#include "reduction.hpp"

#include <cfw/model.hpp>
#include <cfw/optimization.hpp>
#include <cfw/reactions.hpp>

#include <optional>

namespace cfw {

// The model's parametrisation with the directions that change no reaction pinned at the start
// (pin_insensitive_directions), and the start point.
struct DesignSpace {
  Parametrisation model;               // as the model gives it
  std::optional<Reduction> reduction;  // none: the solved variables are the model's
  Parametrisation solved;              // what the solver sees
  StartPoint start;                    // in the model's variables (nearest_design)
  Vector solver_start;                 // the start in the solved variables
  Index pinned_directions() const;
  // A point of the solved variables (then auxiliary ones) in the model's variables (then the same auxiliaries).
  Vector model_point(const Vector& x) const;
};
DesignSpace design_space(const Parametrisation& model_parametrisation, const ReactionModel& reactions,
                         const Vector& original_parameters);

}  // namespace cfw
