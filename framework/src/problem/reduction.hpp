// The design directions no objective can see, and pinning them (private to libcfw: the kernel
// reduces a model's parametrisation before the solve; plugins never see a Reduction).
#pragma once

#include <cfw/model.hpp>
#include <cfw/reactions.hpp>
#include <cfw/types.hpp>

#include <optional>

namespace cfw {

// An orthonormal basis (variables x k) of the design directions of `parametrisation` that change
// no reaction row at any joint or sample: no objective built on the reactions can see them.
Matrix insensitive_directions(const ReactionModel& reactions, const Parametrisation& parametrisation);

// A parametrisation restricted to x = origin + basis z. When a model's variables have no finite
// bounds and its linear constraints ignore the insensitive directions, those directions are
// free and flat: solvers would drift along them (Ipopt's regularised Newton steps blow up).
// Pinning them at the start point changes no objective value and makes the optimum unique.
// The reduced variables are scaled to balance the reactions' sensitivity to each of them.
struct Reduction {
  Matrix basis;   // variables x reduced variables: spans the sensitive directions, scaled (see .cpp)
  Vector origin;  // the model's start point
  Vector expand(const VectorRef& z) const { return origin + basis * z; }
};

// Returns the reduction, or std::nullopt when the directions cannot be pinned without changing
// the problem (finite variable bounds, or constraints that see them) or there are none.
std::optional<Reduction> pin_insensitive_directions(const Parametrisation& parametrisation,
                                                    const ReactionModel& reactions);
Parametrisation reduce(const Parametrisation& parametrisation, const Reduction& reduction);

}  // namespace cfw
