// Finds plugins by kind and name and loads them with Boost.DLL (only registry.cpp includes it).
// Search order: the --plugin-path directories, then CFW_PLUGIN_PATH (colon-separated), then the
// directory installed beside libcfw (<libdir>/cfw/plugins). A plugin file is named
// cfw_<kind>_<name>.so; a file of that prefix that cannot be loaded, has no descriptor, or has
// another API version is an error naming the file. Two files in one directory declaring the
// same kind and name are an error; across directories the earlier directory wins.
#pragma once

#include <cfw/plugin.hpp>

#include <memory>
#include <string>
#include <vector>

namespace cfw {

struct PluginEntry {
  PluginInfo info;
  std::string file;
  std::vector<std::string> shadowed;  // files of the same kind and name in later directories
};

class PluginRegistry {
 public:
  // `extra_directories` come first (from --plugin-path); CFW_PLUGIN_PATH is read here.
  explicit PluginRegistry(std::vector<std::string> extra_directories = {});

  const std::vector<std::string>& directories() const { return directories_; }
  // Every plugin of `kind` found (all kinds when kind is not given), in search order.
  std::vector<PluginEntry> list(PluginKind kind) const;
  std::vector<PluginEntry> list_all() const;
  // Throws PluginError listing the available names when `name` is not found.
  PluginEntry find(PluginKind kind, const std::string& name) const;

  // Creates an instance; the returned pointer keeps its library loaded. Options are validated
  // against the plugin's table first (OptionError names the plugin and lists valid keys).
  std::shared_ptr<Model> create_model(const std::string& name, const OptionAssignments& options) const;
  std::shared_ptr<Objective> create_objective(const std::string& name, const OptionAssignments& options) const;
  std::shared_ptr<Solver> create_solver(const std::string& name, const OptionAssignments& options) const;

  // The plugin directory next to libcfw.
  static std::string default_directory();

 private:
  std::vector<std::string> directories_;
};

}  // namespace cfw
