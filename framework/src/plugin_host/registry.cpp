// Plugin discovery and loading: the only kernel file that includes Boost.DLL.
#include <cfw/error.hpp>
#include <cfw/registry.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <openssl/evp.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>

namespace cfw {

namespace fs = std::filesystem;

namespace {

// A plugin whose static initialisers take longer than this to load is taken to hang.
constexpr int kProbeMilliseconds = 20000;

struct LoadedPlugin {
  std::shared_ptr<boost::dll::shared_library> library;
  const PluginDescriptor* descriptor = nullptr;
  PluginEntry entry;
};

bool valid_name(const std::string& name) {
  return !name.empty() && name[0] >= 'a' && name[0] <= 'z' &&
         std::all_of(name.begin(), name.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

std::string file_prefix(PluginKind kind) { return "cfw_" + to_string(kind) + "_"; }

// "ipopt" for "cfw_solver_ipopt.so" and kind solver; nullopt when the file is not of that kind.
std::optional<std::string> name_in_file_name(const std::string& file_name, PluginKind kind) {
  const std::string prefix = file_prefix(kind), suffix = ".so";
  if (file_name.size() <= prefix.size() + suffix.size() || file_name.rfind(prefix, 0) != 0 ||
      file_name.compare(file_name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return std::nullopt;
  return file_name.substr(prefix.size(), file_name.size() - prefix.size() - suffix.size());
}

// Any exception from the plugin's own code becomes a PluginError naming the file and the call.
template <class Body>
decltype(auto) plugin_call(const std::string& file, const char* call, Body&& body) {
  try {
    return body();
  } catch (const PluginError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("{}: {} threw: {}", file, call, printable(e.what())));
  } catch (...) {
    throw PluginError(fmt::format("{}: {} threw an exception not derived from std::exception", file, call));
  }
}

// Loads one file, checks its handshake before touching anything else in the descriptor, then
// that it declares the kind and name its file name gives.
LoadedPlugin load_plugin(const std::string& file, PluginKind kind, const std::string& name) {
  LoadedPlugin plugin;
  try {
    plugin.library = std::make_shared<boost::dll::shared_library>(
        file, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("{}: cannot load plugin: {}", file, printable(e.what())));
  }
  if (!plugin.library->has(kDescriptorSymbol))
    throw PluginError(fmt::format("{}: not a cfw plugin (no {} symbol)", file, kDescriptorSymbol));
  const auto get_descriptor = plugin.library->get<const PluginDescriptor*()>(kDescriptorSymbol);
  plugin.descriptor = plugin_call(file, kDescriptorSymbol, [&] { return get_descriptor(); });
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
  if (d->kind != kind || d->info == nullptr)
    throw PluginError(fmt::format("{}: declares kind {} but its file name says {}", file,
                                  printable(to_string(d->kind)), to_string(kind)));
  const bool has_factory = (d->kind == PluginKind::model && d->create_model) ||
                           (d->kind == PluginKind::objective && d->create_objective) ||
                           (d->kind == PluginKind::solver && d->create_solver);
  if (!has_factory) throw PluginError(fmt::format("{}: descriptor has no factory for a {}", file, to_string(d->kind)));
  plugin.entry.info = plugin_call(file, "info()", [&] { return d->info(); });
  plugin.entry.file = file;
  const PluginInfo& info = plugin.entry.info;
  if (info.kind != kind || info.name != name)
    throw PluginError(fmt::format("{}: declares {} '{}' but its file name says {} '{}'; a plugin's name is its file "
                                  "name, so this file is refused",
                                  file, printable(to_string(info.kind)), printable(info.name), to_string(kind), name));
  return plugin;
}

void write_all(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

// Loads `file` in a child process and returns why that failed ("" when it loaded): a plugin
// that crashes, aborts, calls exit() or hangs while loading then ends only the child.
std::string probe_in_child(const std::string& file, PluginKind kind, const std::string& name) {
  int pipe_ends[2];
  if (::pipe2(pipe_ends, O_CLOEXEC) != 0)
    return fmt::format("{}: cannot probe the plugin: pipe: {}", file, std::strerror(errno));
  std::fflush(nullptr);  // or the child's exit() would write the parent's buffered output again
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(pipe_ends[0]);
    ::close(pipe_ends[1]);
    return fmt::format("{}: cannot probe the plugin: fork: {}", file, std::strerror(errno));
  }
  if (child == 0) {
    ::close(pipe_ends[0]);
    const int null = ::open("/dev/null", O_WRONLY);  // what the plugin prints while loading is not cfw's output
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    const rlimit no_core{0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);
    // A crash must end the child by its signal, which the parent names: handlers installed by a
    // sanitizer or a host program would turn it into an ordinary exit status.
    for (const int fatal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(fatal, SIG_DFL);
    std::string verdict = "ok";
    try {
      load_plugin(file, kind, name);
    } catch (const std::exception& e) {
      verdict = std::string("error:") + e.what();
    }
    write_all(pipe_ends[1], verdict);
    ::_exit(0);
  }
  ::close(pipe_ends[1]);
  std::string verdict;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kProbeMilliseconds);
  for (char buffer[4096];;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd ready{pipe_ends[0], POLLIN, 0};
    const int polled = ::poll(&ready, 1, static_cast<int>(std::max<long>(0, left.count())));
    if (polled < 0 && errno == EINTR) continue;
    if (polled <= 0) {
      timed_out = true;
      break;
    }
    const ssize_t n = ::read(pipe_ends[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    verdict.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(pipe_ends[0]);
  if (timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) return fmt::format("{}: did not finish loading within {} s", file, kProbeMilliseconds / 1000);
  if (verdict == "ok" && WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (verdict.rfind("error:", 0) == 0) return verdict.substr(6);
  if (WIFSIGNALED(status))
    return fmt::format("{}: crashed while loading (signal {}, {})", file, WTERMSIG(status), strsignal(WTERMSIG(status)));
  return fmt::format("{}: ended the process while loading (exit status {}): a plugin must not call exit()", file,
                     WIFEXITED(status) ? WEXITSTATUS(status) : -1);
}

// Why cfw does not trust `path` (a plugin file or directory), or "" when it does: as ssh with
// key files, nobody but root and the current user may be able to change what cfw runs.
std::string distrust(const std::string& path, const char* what) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return fmt::format("{}: cannot read the plugin {}: {}", path, what, std::strerror(errno));
  const char* writable = (s.st_mode & S_IWGRP) && (s.st_mode & S_IWOTH) ? "group and others"
                         : (s.st_mode & S_IWGRP)                       ? "group"
                         : (s.st_mode & S_IWOTH)                       ? "others"
                                                                       : nullptr;
  std::string reason;
  if (writable != nullptr) reason = fmt::format("is writable by {} (mode {:04o})", writable, s.st_mode & 07777);
  else if (s.st_uid != 0 && s.st_uid != ::geteuid())
    reason = fmt::format("is owned by user {}, neither root nor the current user", s.st_uid);
  if (reason.empty()) return "";
  return fmt::format("{}: the plugin {} {}; refused, as someone else could change the code cfw runs (fix its "
                     "permissions, or allow it with --allow-untrusted-plugins)",
                     path, what, reason);
}

std::string sha256_of_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  const std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> context(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!in || !context || EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) != 1)
    throw PluginError(fmt::format("{}: cannot compute the plugin's SHA-256", file));
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0)
    if (EVP_DigestUpdate(context.get(), buffer, static_cast<std::size_t>(in.gcount())) != 1)
      throw PluginError(fmt::format("{}: cannot compute the plugin's SHA-256", file));
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (in.bad() || EVP_DigestFinal_ex(context.get(), digest, &length) != 1)
    throw PluginError(fmt::format("{}: cannot read the plugin to compute its SHA-256", file));
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

// Plugin files of one kind in one directory (nothing is opened), sorted for a stable order.
std::vector<std::string> plugin_files(const std::string& directory, PluginKind kind) {
  std::vector<std::string> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(directory, error))
    if (name_in_file_name(entry.path().filename().string(), kind)) files.push_back(entry.path().string());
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

Options validated_options(const LoadedPlugin& plugin, const OptionAssignments& assignments) {
  const PluginInfo& info = plugin.entry.info;
  return Options::parse(fmt::format("{} {}", to_string(info.kind), info.name), info.options, assignments,
                        info.native_option_prefix);
}

// The instance keeps its library loaded: the deleter owns a reference to it.
template <class Interface>
std::shared_ptr<Interface> own(Interface* raw, const LoadedPlugin& plugin) {
  const PluginInfo& info = plugin.entry.info;
  if (raw == nullptr) throw PluginError(fmt::format("{} plugin '{}' returned no instance", to_string(info.kind), info.name));
  auto library = plugin.library;
  return std::shared_ptr<Interface>(raw, [library](Interface* p) { delete p; });
}

}  // namespace

struct PluginRegistry::Loaded {
  std::mutex mutex;
  std::map<std::string, LoadedPlugin> by_file;

  // The plugin in `file` (the file cfw_<kind>_<name>.so in a search directory), probed in a
  // child, checked and opened on first use.
  const LoadedPlugin& get(const std::string& file, PluginKind kind, const std::string& name, const PluginTrust& trust) {
    const std::lock_guard lock(mutex);
    if (const auto found = by_file.find(file); found != by_file.end()) return found->second;
    if (!trust.allow_untrusted)
      for (const std::string& reason : {distrust(fs::path(file).parent_path().string(), "directory"), distrust(file, "file")})
        if (!reason.empty()) throw PluginError(reason);
    if (const std::string failure = probe_in_child(file, kind, name); !failure.empty()) throw PluginError(failure);
    LoadedPlugin plugin = load_plugin(file, kind, name);
    plugin.entry.sha256 = sha256_of_file(file);
    return by_file.emplace(file, std::move(plugin)).first->second;
  }
};

PluginRegistry::PluginRegistry(std::vector<std::string> extra_directories, PluginTrust trust)
    : directories_(std::move(extra_directories)), trust_(trust), loaded_(std::make_shared<Loaded>()) {
  for (const std::string& directory : directories_) {
    std::error_code error;
    const fs::file_status status = fs::status(directory, error);
    if (!fs::exists(status))
      throw InputError(fmt::format("--plugin-path {}: no such directory", printable(directory)));
    if (!fs::is_directory(status))
      throw InputError(fmt::format("--plugin-path {}: not a directory", printable(directory)));
  }
  for (const auto& part : split_path_list(std::getenv("CFW_PLUGIN_PATH"))) directories_.push_back(part);
  directories_.push_back(default_directory());
}

std::string PluginRegistry::default_directory() {
  // libcfw sits in <libdir>; its plugins in <libdir>/cfw/plugins, in the build and install trees alike.
  const fs::path library = boost::dll::this_line_location();
  return (library.parent_path() / "cfw" / "plugins").string();
}

PluginSurvey PluginRegistry::survey() const {
  PluginSurvey survey;
  for (const PluginKind kind : {PluginKind::model, PluginKind::objective, PluginKind::solver}) {
    std::map<std::string, std::optional<std::size_t>> seen;  // name -> index in survey.plugins, if it loaded
    for (const auto& directory : directories_)
      for (const auto& file : plugin_files(directory, kind)) {
        const std::string name = *name_in_file_name(fs::path(file).filename().string(), kind);
        if (!valid_name(name)) {
          survey.failures.push_back({printable(file), fmt::format("{}: not a valid plugin file name (a name is a lower-case "
                                                                  "letter, then lower-case letters, digits and _)",
                                                                  printable(file))});
          continue;
        }
        if (const auto earlier = seen.find(name); earlier != seen.end()) {
          if (earlier->second) survey.plugins[*earlier->second].shadowed.push_back(file);
          continue;  // shadowed: never opened
        }
        try {
          survey.plugins.push_back(loaded_->get(file, kind, name, trust_).entry);
          seen[name] = survey.plugins.size() - 1;
        } catch (const PluginError& e) {
          survey.failures.push_back({file, e.what()});
          seen[name] = std::nullopt;
        }
      }
  }
  return survey;
}

std::vector<PluginEntry> PluginRegistry::list(PluginKind kind) const {
  PluginSurvey all = survey();
  for (const PluginFailure& failure : all.failures)
    if (name_in_file_name(fs::path(failure.file).filename().string(), kind)) throw PluginError(failure.reason);
  std::vector<PluginEntry> entries;
  for (auto& entry : all.plugins)
    if (entry.info.kind == kind) entries.push_back(std::move(entry));
  return entries;
}

std::vector<PluginEntry> PluginRegistry::list_all() const {
  PluginSurvey all = survey();
  if (!all.failures.empty()) throw PluginError(all.failures.front().reason);
  return all.plugins;
}

namespace {
// The file that holds `name` of `kind`: the first search directory that has one by its name.
std::optional<std::string> file_for(const std::vector<std::string>& directories, PluginKind kind, const std::string& name) {
  if (!valid_name(name)) return std::nullopt;
  for (const auto& directory : directories) {
    const fs::path file = fs::path(directory) / (file_prefix(kind) + name + ".so");
    std::error_code error;
    if (fs::symlink_status(file, error).type() != fs::file_type::not_found && !error) return file.string();
  }
  return std::nullopt;
}

[[noreturn]] void throw_unknown(const std::vector<std::string>& directories, PluginKind kind, const std::string& name) {
  std::vector<std::string> names;  // from the file names alone: nothing is opened
  for (const auto& directory : directories)
    for (const auto& file : plugin_files(directory, kind))
      if (const std::string found = *name_in_file_name(fs::path(file).filename().string(), kind);
          valid_name(found) && std::find(names.begin(), names.end(), found) == names.end())
        names.push_back(found);
  throw PluginError(fmt::format("unknown {} '{}'; available: {} (searched {})", to_string(kind), printable(name),
                                names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", ")),
                                printable(fmt::format("{}", fmt::join(directories, ":")))));
}

template <class Interface, class Factory>
std::shared_ptr<Interface> create(const LoadedPlugin& plugin, const OptionAssignments& assignments, Factory factory) {
  const Options options = validated_options(plugin, assignments);
  const PluginInfo& info = plugin.entry.info;
  Interface* raw = nullptr;
  try {
    raw = (plugin.descriptor->*factory)(options);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(
        fmt::format("{} plugin '{}': construction failed: {}", to_string(info.kind), info.name, printable(e.what())));
  } catch (...) {
    throw PluginError(fmt::format("{} plugin '{}': construction threw an exception not derived from std::exception",
                                  to_string(info.kind), info.name));
  }
  return own(raw, plugin);
}
}  // namespace

namespace {
const LoadedPlugin& load_by_name(PluginRegistry::Loaded& loaded, const std::vector<std::string>& directories,
                                 PluginKind kind, const std::string& name, const PluginTrust& trust) {
  const std::optional<std::string> file = file_for(directories, kind, name);
  if (!file) throw_unknown(directories, kind, name);
  return loaded.get(*file, kind, name, trust);
}
}  // namespace

PluginEntry PluginRegistry::find(PluginKind kind, const std::string& name) const {
  return load_by_name(*loaded_, directories_, kind, name, trust_).entry;
}

bool PluginRegistry::has(PluginKind kind, const std::string& name) const {
  return file_for(directories_, kind, name).has_value();
}

std::shared_ptr<Model> PluginRegistry::create_model(const std::string& name, const OptionAssignments& options) const {
  return create<Model>(load_by_name(*loaded_, directories_, PluginKind::model, name, trust_), options,
                       &PluginDescriptor::create_model);
}
std::shared_ptr<Objective> PluginRegistry::create_objective(const std::string& name,
                                                            const OptionAssignments& options) const {
  return create<Objective>(load_by_name(*loaded_, directories_, PluginKind::objective, name, trust_), options,
                           &PluginDescriptor::create_objective);
}
std::shared_ptr<Solver> PluginRegistry::create_solver(const std::string& name, const OptionAssignments& options) const {
  return create<Solver>(load_by_name(*loaded_, directories_, PluginKind::solver, name, trust_), options,
                        &PluginDescriptor::create_solver);
}

}  // namespace cfw
