#include <cfw/registry_objectives.hpp>

namespace cfw {

std::shared_ptr<Objective> RegistryObjectives::create(const std::string& name, const OptionAssignments& options) const {
  return registry_.create_objective(name, options);
}

}  // namespace cfw
