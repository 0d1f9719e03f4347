// What objectives see: the joint reactions as affine functions of the model's design variables.
#pragma once

#include <cfw/dynamics.hpp>
#include <cfw/model.hpp>
#include <cfw/types.hpp>

#include <memory>
#include <vector>

namespace cfw {

class Regressor;  // private to libcfw (framework/src/dynamics/regressor.hpp)

// The reactions as linear functions of the stacked inertial parameters phi (10 per link, the
// order of types.hpp): every objective works in phi, whatever the model; the kernel composes the
// model's map phi = map x + offset (ComposedObjective, private to libcfw), so that an objective's
// matrices have the size of phi (10n + 1), not of the model's variables.
// Opaque: one shared pointer to state that only libcfw sees, and every member out of line, so that
// what it holds can change without changing what a plugin compiled against it relies on. Copies
// share that state.
class ReactionModel {
 public:
  // The reactions of `robot` along `trajectory` (builds the regressor: the cost of a prepare).
  ReactionModel(const Robot& robot, const Trajectory& trajectory);
  // Inside libcfw and its in-tree tools: the reactions of a regressor built already, which must
  // outlive this and every copy.
  explicit ReactionModel(const Regressor& regressor);

  Index joint_count() const;
  Index sample_count() const;
  const Trajectory& trajectory() const;
  // The robot as given (its inertial parameters are the original's): for objectives that
  // evaluate designs directly (robot().with_inertial_parameters(phi)), such as rms_direct.
  const Robot& robot() const;
  // The objective's variables: phi, 10 per link (an objective's auxiliary ones follow them).
  Index variable_count() const;
  JointType joint_type(Index joint) const;

  // Mean over the duty cycle of the squared selected rows, as a quadratic form in y = [phi; 1]:
  //   sum_t w_t sum_{r in rows} (v_r(t))^2 = y^T G y, G of size (10n+1)^2, with w_t the
  //   trajectory's sample_weights() (1/N each for one task). The reactions are linear in phi: the
  //   last row and column (the constant part) are zero.
  Matrix mean_square_gram(Index joint, const std::vector<Index>& rows) const;

  // The selected rows at every sample as affine maps of phi: result is (rows*N) x (10n+1), row
  // k*N + t is rows[k] at sample t; the last column is the constant part (zero).
  Matrix affine_rows(Index joint, const std::vector<Index>& rows) const;

 private:
  struct State;
  std::shared_ptr<const State> state_;
};

}  // namespace cfw
