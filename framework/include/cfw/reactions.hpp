// What objectives see: the joint reactions as affine functions of the model's design variables.
#pragma once

#include <cfw/dynamics.hpp>
#include <cfw/model.hpp>
#include <cfw/types.hpp>

#include <optional>
#include <string>
#include <vector>

namespace cfw {

class ReactionModel {
 public:
  ReactionModel(const Regressor& regressor, const Parametrisation& parametrisation);

  Index joint_count() const { return regressor_.joint_count(); }
  Index sample_count() const { return regressor_.sample_count(); }
  const Trajectory& trajectory() const { return regressor_.trajectory(); }
  Index variable_count() const { return map_.cols() - 1; }
  JointType joint_type(Index joint) const { return regressor_.joint_type(joint); }

  // Mean over the duty cycle of the squared selected rows, as a quadratic form in y = [x; 1]:
  //   sum_t w_t sum_{r in rows} (v_r(t))^2 = y^T G y, G of size (variables+1)^2, with w_t the
  //   trajectory's sample_weights() (1/N each for one task).
  Matrix mean_square_gram(Index joint, const std::vector<Index>& rows) const;

  // The selected rows at every sample as affine maps of x: result is (rows*N) x (variables+1),
  // row k*N + t is rows[k] at sample t; the last column is the constant part.
  Matrix affine_rows(Index joint, const std::vector<Index>& rows) const;

  // An orthonormal basis (variables x k) of the design directions that change no reaction row
  // at any joint or sample: no objective built on the reactions can see them.
  Matrix insensitive_directions() const;

 private:
  // Refuses (InputError) a request when an objective holding one such matrix per joint and
  // quantity would exceed the memory limit (memory.hpp).
  void require_terms_memory(double bytes_per_term, const std::string& what) const;
  const Regressor& regressor_;
  Matrix map_;  // [map | offset]: 10n x (variables+1)
};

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
// `reactions` is the ReactionModel of `parametrisation`.
std::optional<Reduction> pin_insensitive_directions(const Parametrisation& parametrisation,
                                                    const ReactionModel& reactions);
Parametrisation reduce(const Parametrisation& parametrisation, const Reduction& reduction);

}  // namespace cfw
