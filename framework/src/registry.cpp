// Plugin discovery and loading: the only kernel file that includes Boost.DLL.
#include <cfw/error.hpp>
#include <cfw/registry.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace cfw {

namespace fs = std::filesystem;

namespace {

struct LoadedPlugin {
  std::shared_ptr<boost::dll::shared_library> library;
  const PluginDescriptor* descriptor = nullptr;
  PluginInfo info;
};

// Loads one file and checks its handshake before touching anything else in the descriptor.
LoadedPlugin load_plugin(const std::string& file, PluginKind expected_kind) {
  LoadedPlugin plugin;
  try {
    plugin.library = std::make_shared<boost::dll::shared_library>(
        file, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("{}: cannot load plugin: {}", file, e.what()));
  }
  if (!plugin.library->has(kDescriptorSymbol))
    throw PluginError(fmt::format("{}: not a cfw plugin (no {} symbol)", file, kDescriptorSymbol));
  const auto get_descriptor = plugin.library->get<const PluginDescriptor*()>(kDescriptorSymbol);
  plugin.descriptor = get_descriptor();
  const PluginDescriptor* d = plugin.descriptor;
  if (d == nullptr) throw PluginError(fmt::format("{}: {} returned no descriptor", file, kDescriptorSymbol));
  if (d->api_version != kPluginApiVersion)
    throw PluginError(fmt::format("{}: plugin API version {}, but this cfw has API version {}; rebuild the plugin "
                                  "against this cfw",
                                  file, d->api_version, kPluginApiVersion));
  if (d->descriptor_size != sizeof(PluginDescriptor) || d->descriptor_alignment != alignof(PluginDescriptor))
    throw PluginError(fmt::format("{}: descriptor layout (size {}, alignment {}) differs from this cfw's ({}, {})",
                                  file, d->descriptor_size, d->descriptor_alignment, sizeof(PluginDescriptor),
                                  alignof(PluginDescriptor)));
  if (d->kind != expected_kind || d->info == nullptr)
    throw PluginError(fmt::format("{}: declares kind {} but its file name says {}", file, to_string(d->kind),
                                  to_string(expected_kind)));
  const bool has_factory = (d->kind == PluginKind::model && d->create_model) ||
                           (d->kind == PluginKind::objective && d->create_objective) ||
                           (d->kind == PluginKind::solver && d->create_solver);
  if (!has_factory) throw PluginError(fmt::format("{}: descriptor has no factory for a {}", file, to_string(d->kind)));
  try {
    plugin.info = d->info();
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("{}: plugin info() failed: {}", file, e.what()));
  }
  if (plugin.info.kind != d->kind || plugin.info.name.empty())
    throw PluginError(fmt::format("{}: plugin info has an empty name or a kind that differs from its descriptor", file));
  return plugin;
}

// Plugin files of one kind in one directory, sorted for a stable order.
std::vector<std::string> plugin_files(const std::string& directory, PluginKind kind) {
  std::vector<std::string> files;
  std::error_code error;
  const std::string prefix = "cfw_" + to_string(kind) + "_";
  for (const auto& entry : fs::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && entry.path().extension() == ".so") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::string> split_path_list(const char* text) {
  std::vector<std::string> parts;
  if (text == nullptr) return parts;
  std::string list = text;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const auto colon = list.find(':', begin);
    const std::string part = list.substr(begin, colon == std::string::npos ? std::string::npos : colon - begin);
    if (!part.empty()) parts.push_back(part);
    if (colon == std::string::npos) break;
    begin = colon + 1;
  }
  return parts;
}

// Scans every directory in order; the first directory providing a name wins.
std::vector<std::pair<PluginEntry, LoadedPlugin>> scan(const std::vector<std::string>& directories, PluginKind kind) {
  std::vector<std::pair<PluginEntry, LoadedPlugin>> found;
  std::map<std::string, std::size_t> index_by_name;
  for (const auto& directory : directories) {
    std::map<std::string, std::string> in_this_directory;
    for (const auto& file : plugin_files(directory, kind)) {
      LoadedPlugin plugin = load_plugin(file, kind);
      const std::string& name = plugin.info.name;
      if (const auto twin = in_this_directory.find(name); twin != in_this_directory.end())
        throw PluginError(fmt::format("{}: duplicate {} plugin '{}' (also declared by {})", file, to_string(kind), name,
                                      twin->second));
      in_this_directory[name] = file;
      if (const auto earlier = index_by_name.find(name); earlier != index_by_name.end()) {
        found[earlier->second].first.shadowed.push_back(file);
        continue;
      }
      index_by_name[name] = found.size();
      PluginEntry entry{plugin.info, file, {}};
      found.emplace_back(std::move(entry), std::move(plugin));
    }
  }
  return found;
}

LoadedPlugin find_loaded(const std::vector<std::string>& directories, PluginKind kind, const std::string& name) {
  auto found = scan(directories, kind);
  std::vector<std::string> names;
  for (auto& [entry, plugin] : found) {
    if (entry.info.name == name) return std::move(plugin);
    names.push_back(entry.info.name);
  }
  throw PluginError(fmt::format("unknown {} '{}'; available: {} (searched {})", to_string(kind), name,
                                names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", ")),
                                fmt::join(directories, ":")));
}

Options validated_options(const LoadedPlugin& plugin, const OptionAssignments& assignments) {
  return Options::parse(fmt::format("{} {}", to_string(plugin.info.kind), plugin.info.name), plugin.info.options,
                        assignments, plugin.info.native_option_prefix);
}

// The instance keeps its library loaded: the deleter owns a reference to it.
template <class Interface>
std::shared_ptr<Interface> own(Interface* raw, const LoadedPlugin& plugin) {
  if (raw == nullptr) throw PluginError(fmt::format("{} plugin '{}' returned no instance", to_string(plugin.info.kind), plugin.info.name));
  auto library = plugin.library;
  return std::shared_ptr<Interface>(raw, [library](Interface* p) { delete p; });
}

template <class Interface, class Factory>
std::shared_ptr<Interface> create(const std::vector<std::string>& directories, PluginKind kind, const std::string& name,
                                  const OptionAssignments& assignments, Factory factory) {
  const LoadedPlugin plugin = find_loaded(directories, kind, name);
  const Options options = validated_options(plugin, assignments);
  Interface* raw = nullptr;
  try {
    raw = (plugin.descriptor->*factory)(options);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("{} plugin '{}': construction failed: {}", to_string(kind), name, e.what()));
  } catch (...) {
    throw PluginError(fmt::format("{} plugin '{}': construction threw an exception not derived from std::exception",
                                  to_string(kind), name));
  }
  return own(raw, plugin);
}

}  // namespace

PluginRegistry::PluginRegistry(std::vector<std::string> extra_directories) : directories_(std::move(extra_directories)) {
  for (const auto& part : split_path_list(std::getenv("CFW_PLUGIN_PATH"))) directories_.push_back(part);
  directories_.push_back(default_directory());
}

std::string PluginRegistry::default_directory() {
  // libcfw sits in <libdir>; its plugins in <libdir>/cfw/plugins, in the build and install trees alike.
  const fs::path library = boost::dll::this_line_location();
  return (library.parent_path() / "cfw" / "plugins").string();
}

std::vector<PluginEntry> PluginRegistry::list(PluginKind kind) const {
  std::vector<PluginEntry> entries;
  for (auto& [entry, plugin] : scan(directories_, kind)) entries.push_back(entry);
  return entries;
}

std::vector<PluginEntry> PluginRegistry::list_all() const {
  std::vector<PluginEntry> entries;
  for (const PluginKind kind : {PluginKind::model, PluginKind::objective, PluginKind::solver})
    for (auto& entry : list(kind)) entries.push_back(std::move(entry));
  return entries;
}

PluginEntry PluginRegistry::find(PluginKind kind, const std::string& name) const {
  for (auto& entry : list(kind))
    if (entry.info.name == name) return entry;
  return {find_loaded(directories_, kind, name).info, "", {}};  // throws the "unknown" error
}

std::shared_ptr<Model> PluginRegistry::create_model(const std::string& name, const OptionAssignments& options) const {
  return create<Model>(directories_, PluginKind::model, name, options, &PluginDescriptor::create_model);
}
std::shared_ptr<Objective> PluginRegistry::create_objective(const std::string& name,
                                                            const OptionAssignments& options) const {
  return create<Objective>(directories_, PluginKind::objective, name, options, &PluginDescriptor::create_objective);
}
std::shared_ptr<Solver> PluginRegistry::create_solver(const std::string& name, const OptionAssignments& options) const {
  return create<Solver>(directories_, PluginKind::solver, name, options, &PluginDescriptor::create_solver);
}

}  // namespace cfw
