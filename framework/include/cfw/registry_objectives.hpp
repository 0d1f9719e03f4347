// The objectives of a plugin registry as an ObjectiveFactory: what a composite objective (sum)
// gets through use_factory() to create its inner objectives by name.
#pragma once

#include <cfw/objective.hpp>
#include <cfw/registry.hpp>

#include <memory>
#include <string>

namespace cfw {

class RegistryObjectives final : public ObjectiveFactory {
 public:
  // `registry` must outlive this factory, and this factory the objectives' prepare().
  explicit RegistryObjectives(const PluginRegistry& registry) : registry_(registry) {}
  std::shared_ptr<Objective> create(const std::string& name, const OptionAssignments& options) const override;

 private:
  const PluginRegistry& registry_;
};

}  // namespace cfw
