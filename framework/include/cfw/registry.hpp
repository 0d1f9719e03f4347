// Finds plugins by kind and name and loads them with Boost.DLL (only registry.cpp includes it).
// Search order: the --plugin-path directories, then CFW_PLUGIN_PATH (colon-separated), then the
// directory installed beside libcfw (<libdir>/cfw/plugins). The plugin <kind> <name> is the file
// cfw_<kind>_<name>.so (name: a lower-case letter, then lower-case letters, digits and _) of the
// first directory that has that file; only that file is opened, and it must declare that kind
// and name. Before it is opened in cfw's process it is loaded once in a child process, so that a
// plugin that crashes, aborts or exits while loading is named (PluginError) instead of ending cfw.
// A plugin file, or its directory, writable by group or others or owned by a user other than
// root and the current user is refused unless the registry is told to allow untrusted plugins.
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
  std::string sha256;                 // of the file, as loaded (lower-case hex)
};

// A plugin file that cannot be used, and why (the message names the file).
struct PluginFailure {
  std::string file, reason;
};

// Everything `cfw plugins` shows: the plugins that load, and the files that do not.
struct PluginSurvey {
  std::vector<PluginEntry> plugins;  // in search order (kind, then directory, then name)
  std::vector<PluginFailure> failures;
};

struct PluginTrust {
  bool allow_untrusted = false;  // load files and directories writable by others (--allow-untrusted-plugins)
};

class PluginRegistry {
 public:
  // `extra_directories` come first (from --plugin-path; each must be an existing directory, else
  // InputError); CFW_PLUGIN_PATH is read here (an entry that is no directory holds no plugin).
  explicit PluginRegistry(std::vector<std::string> extra_directories = {}, PluginTrust trust = {});

  const std::vector<std::string>& directories() const { return directories_; }
  // Opens every plugin file of every directory (shadowed files excepted) and survives each that
  // fails, crashes or exits while loading: it is listed in `failures`.
  PluginSurvey survey() const;
  // The plugins of `kind` (all kinds), in search order; PluginError naming the first file that fails.
  std::vector<PluginEntry> list(PluginKind kind) const;
  std::vector<PluginEntry> list_all() const;
  // Opens only the file that can hold `name` (PluginError listing the available names, from
  // the file names, when there is none).
  PluginEntry find(PluginKind kind, const std::string& name) const;
  // Whether a search directory has the file of `name` (nothing is opened).
  bool has(PluginKind kind, const std::string& name) const;

  // Creates an instance; the returned pointer keeps its library loaded. Options are validated
  // against the plugin's table first (OptionError names the plugin and lists valid keys).
  std::shared_ptr<Model> create_model(const std::string& name, const OptionAssignments& options) const;
  std::shared_ptr<Objective> create_objective(const std::string& name, const OptionAssignments& options) const;
  std::shared_ptr<Solver> create_solver(const std::string& name, const OptionAssignments& options) const;

  // The plugin directory next to libcfw.
  static std::string default_directory();

  struct Loaded;  // the files loaded so far (registry.cpp): each is probed and opened once

 private:
  std::vector<std::string> directories_;
  PluginTrust trust_;
  std::shared_ptr<Loaded> loaded_;
};

}  // namespace cfw
