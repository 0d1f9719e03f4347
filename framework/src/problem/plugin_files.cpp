// OutputTransaction::add_plugin_files (cfw/io.hpp): here, not in core/io.cpp, because it reads a
// plugin's declared options (PluginInfo), which core does not know.
#include <cfw/io.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>

namespace cfw {

void OutputTransaction::add_plugin_files(const PluginInfo& info, const OptionAssignments& given,
                                         const std::string& owner) {
  const auto add = [&](FileRole role, const std::string& path, const std::string& key) {
    const std::string what = fmt::format("{}: option {}", owner, key);
    if (role == FileRole::input) add_input(path, what);
    if (role == FileRole::output) add_foreign_output(path, what);
  };
  const std::string prefix = info.native_option_prefix.empty() ? "" : info.native_option_prefix + ".";
  for (const auto& [key, value] : given) {
    if (value.empty()) continue;
    for (const OptionSpec& spec : info.options)
      if (spec.name == key) add(spec.file, value, key);
    if (!prefix.empty() && key.rfind(prefix, 0) == 0)
      for (const auto& [name, role] : info.native_file_options)
        if (key.substr(prefix.size()) == name) add(role, value, key);
  }
}

}  // namespace cfw
