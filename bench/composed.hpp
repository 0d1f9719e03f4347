// An objective plugin composed with a model's map as optimize() does it: the form in which
// cfw_bench times objectives and the tests check them (tests/support.hpp includes this). It lives
// with the bench so that the bench program needs nothing from tests/.
#pragma once

#include "composed_objective.hpp"  // the kernel's private ComposedObjective (cfw::internal)
#include "regressor.hpp"  // the kernel's private Regressor (cfw::internal)

#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/reactions.hpp>

#include <memory>

namespace cfw::test {

// `objective` (a plugin, over the inertial parameters) prepared on the reactions of `regressor`
// and composed with the model's map: an objective over the model's variables that keeps the
// plugin alive.
inline std::shared_ptr<Objective> composed(const std::shared_ptr<Objective>& objective, const Regressor& regressor,
                                           const Parametrisation& parametrisation) {
  objective->prepare(ReactionModel(regressor));
  struct Holder {
    std::shared_ptr<Objective> plugin;
    ComposedObjective composed;
  };
  const auto holder = std::make_shared<Holder>(Holder{objective, ComposedObjective(*objective, parametrisation)});
  return std::shared_ptr<Objective>(holder, &holder->composed);
}

}  // namespace cfw::test
