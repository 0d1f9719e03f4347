// What objectives see: the joint reactions as affine functions of the model's design variables.
#pragma once

#include <cfw/dynamics.hpp>
#include <cfw/model.hpp>
#include <cfw/types.hpp>

#include <optional>
#include <string>
#include <vector>

namespace cfw {

// The reactions as linear functions of the stacked inertial parameters phi (10 per link, the
// order of types.hpp): every objective works in phi, whatever the model; the kernel composes the
// model's map phi = map x + offset (ComposedObjective, cfw/objective.hpp), so that an objective's
// matrices have the size of phi (10n + 1), not of the model's variables.
class ReactionModel {
 public:
  explicit ReactionModel(const Regressor& regressor);

  Index joint_count() const { return regressor_.joint_count(); }
  Index sample_count() const { return regressor_.sample_count(); }
  const Trajectory& trajectory() const { return regressor_.trajectory(); }
  // The robot as given (its inertial parameters are the original's): for objectives that
  // evaluate designs directly (robot().with_inertial_parameters(phi)), such as rms_direct.
  const Robot& robot() const;
  // The objective's variables: phi, 10 per link (an objective's auxiliary ones follow them).
  Index variable_count() const { return regressor_.parameter_count(); }
  JointType joint_type(Index joint) const { return regressor_.joint_type(joint); }

  // Mean over the duty cycle of the squared selected rows, as a quadratic form in y = [phi; 1]:
  //   sum_t w_t sum_{r in rows} (v_r(t))^2 = y^T G y, G of size (10n+1)^2, with w_t the
  //   trajectory's sample_weights() (1/N each for one task). The reactions are linear in phi: the
  //   last row and column (the constant part) are zero.
  Matrix mean_square_gram(Index joint, const std::vector<Index>& rows) const;

  // The selected rows at every sample as affine maps of phi: result is (rows*N) x (10n+1), row
  // k*N + t is rows[k] at sample t; the last column is the constant part (zero).
  Matrix affine_rows(Index joint, const std::vector<Index>& rows) const;

 private:
  // Refuses (InputError) a request when an objective holding one such matrix per joint and
  // quantity would exceed the memory limit (memory.hpp).
  void require_terms_memory(double bytes_per_term, const std::string& what) const;
  const Regressor& regressor_;
};

// An orthonormal basis (variables x k) of the design directions of `parametrisation` that change
// no reaction row at any joint or sample: no objective built on the reactions can see them.
Matrix insensitive_directions(const ReactionModel& reactions, const Parametrisation& parametrisation);

}  // namespace cfw

namespace cfw {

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
