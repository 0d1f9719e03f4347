// The plugin options that run, analyze, plugins, describe and bench share.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace cfw::cli {

// --plugin-path DIR (repeatable; each must be a directory) and --allow-untrusted-plugins (load
// plugin files and directories that others can write to, or that another user owns).
inline void add_plugin_options(CLI::App& command, std::vector<std::string>& plugin_path, bool& allow_untrusted) {
  command.add_option("--plugin-path", plugin_path, "directory searched for plugins first (repeatable)");
  command.add_flag("--allow-untrusted-plugins", allow_untrusted,
                   "load plugin files and directories that group or others can write to, or that a user other than "
                   "root and you owns (refused otherwise)");
}

}  // namespace cfw::cli
