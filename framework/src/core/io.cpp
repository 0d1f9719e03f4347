#include <cfw/error.hpp>
#include <cfw/io.hpp>

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

namespace cfw {

namespace fs = std::filesystem;

namespace {

// --- file identity ----------------------------------------------------------------------------

// A path's file as the device and inode of what it names and of the name itself (a symlink and
// its target are both the link's file), and the canonical path of its directory plus its name
// (the only identity of a file not there yet).
struct Identity {
  std::vector<std::pair<dev_t, ino_t>> inodes;
  std::string canonical;
};

Identity identify(const std::string& path) {
  Identity identity;
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) identity.inodes.emplace_back(info.st_dev, info.st_ino);
  if (::lstat(path.c_str(), &info) == 0) identity.inodes.emplace_back(info.st_dev, info.st_ino);
  std::error_code error;
  fs::path name = fs::absolute(path, error).lexically_normal();
  if (!name.has_filename()) name = name.parent_path();  // "dir/"
  identity.canonical = (fs::weakly_canonical(name.parent_path(), error) / name.filename()).string();
  return identity;
}

bool same_file(const Identity& a, const Identity& b) {
  if (a.canonical == b.canonical) return true;
  return std::any_of(a.inodes.begin(), a.inodes.end(), [&](const auto& inode) {
    return std::find(b.inodes.begin(), b.inodes.end(), inode) != b.inodes.end();
  });
}

struct ReadFile {
  std::string path, what;
};

std::mutex& read_files_mutex() {
  static std::mutex mutex;
  return mutex;
}
std::vector<ReadFile>& read_files() {
  static std::vector<ReadFile> files;
  return files;
}

void remember_read(const std::string& path, const char* what) {
  const std::lock_guard lock(read_files_mutex());
  auto& files = read_files();
  if (std::none_of(files.begin(), files.end(), [&](const ReadFile& f) { return f.path == path; }))
    files.push_back({path, std::string(what) + " file"});
}

// --- what a signal cleans up ----------------------------------------------------------------

struct Temporary {
  std::string path;
  TemporaryKind kind;
};

// Held by the signal thread from the signal to _exit, and by commit() while it renames: a signal
// during a commit waits for it to finish. Never destroyed: the signal thread may still use them
// while the main thread runs the static destructors at exit.
std::mutex& cleanup_mutex() {
  static auto* mutex = new std::mutex;
  return *mutex;
}
std::vector<Temporary>& temporaries() {
  static auto* list = new std::vector<Temporary>;
  return *list;
}
std::vector<pid_t>& children() {
  static auto* list = new std::vector<pid_t>;
  return *list;
}

void forget_temporary_locked(const std::string& path) {
  auto& list = temporaries();
  list.erase(std::remove_if(list.begin(), list.end(), [&](const Temporary& t) { return t.path == path; }), list.end());
}

// With cleanup_mutex held: children first (gnuplot could still be writing into its directory),
// then the paths, newest first (files before the directories holding them).
void clean_up_locked() noexcept {
  for (const pid_t child : children()) {
    ::kill(child, SIGKILL);
    while (::waitpid(child, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
  children().clear();
  auto& list = temporaries();
  for (auto it = list.rbegin(); it != list.rend(); ++it) {
    std::error_code error;
    switch (it->kind) {
      case TemporaryKind::file: ::unlink(it->path.c_str()); break;
      case TemporaryKind::tree: fs::remove_all(it->path, error); break;
      case TemporaryKind::empty_directory: ::rmdir(it->path.c_str()); break;
    }
  }
  list.clear();
}

std::string random_suffix() {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  static std::mutex mutex;
  static std::random_device device;
  const std::lock_guard lock(mutex);
  std::string suffix(12, ' ');
  for (char& c : suffix) c = kAlphabet[device() % (sizeof kAlphabet - 1)];
  return suffix;
}

std::string directory_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

std::string reason(int error) { return std::strerror(error); }

}  // namespace

std::string read_text_file(const std::string& path, const char* what) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below like any non-file.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(fmt::format("{}: cannot open {} file", path, what));
  const auto close_fd = [fd] { ::close(fd); };
  struct stat status {};
  if (::fstat(fd, &status) != 0) {
    close_fd();
    throw InputError(fmt::format("{}: cannot read {} file: {}", path, what, std::strerror(errno)));
  }
  if (!S_ISREG(status.st_mode)) {
    close_fd();
    throw InputError(fmt::format("{}: {}; expected a {} file", path,
                                 S_ISDIR(status.st_mode) ? "is a directory" : "is not a regular file (a device, FIFO or socket)",
                                 what));
  }
  const auto too_large = [&](std::uintmax_t bytes) {
    close_fd();
    return InputError(fmt::format("{}: {} file of {} bytes; input files may have at most {} bytes (64 MiB)", path, what,
                                  bytes, kMaxInputFileBytes));
  };
  if (static_cast<std::uintmax_t>(status.st_size) > kMaxInputFileBytes) throw too_large(status.st_size);
  remember_read(path, what);
  // Read up to one byte past the limit: a file that grows while being read is refused too.
  std::string text;
  char buffer[65536];
  for (;;) {
    const ssize_t count = ::read(fd, buffer, sizeof buffer);
    if (count < 0 && errno == EINTR) continue;
    if (count < 0) {
      const int error = errno;
      close_fd();
      throw InputError(fmt::format("{}: error while reading {} file: {}", path, what, std::strerror(error)));
    }
    if (count == 0) break;
    text.append(buffer, static_cast<std::size_t>(count));
    if (text.size() > kMaxInputFileBytes) throw too_large(text.size());
  }
  close_fd();
  return text;
}

// --- OutputTransaction ----------------------------------------------------------------------

OutputTransaction::~OutputTransaction() { discard(); }

void OutputTransaction::add_output(const std::string& path, const std::string& what, bool create_directory) {
  outputs_.push_back({path, what, "", create_directory});
}

void OutputTransaction::add_foreign_output(const std::string& path, const std::string& what) {
  foreign_.push_back({path, what});
}

void OutputTransaction::add_input(const std::string& path, const std::string& what) { inputs_.push_back({path, what}); }

void OutputTransaction::check_clashes() const {
  std::vector<Named> inputs = inputs_;
  {
    const std::lock_guard lock(read_files_mutex());
    for (const ReadFile& file : read_files()) inputs.push_back({file.path, file.what});
  }
  std::vector<Named> outputs;
  for (const Output& output : outputs_) outputs.push_back({output.path, output.what});
  outputs.insert(outputs.end(), foreign_.begin(), foreign_.end());
  for (const Named& output : outputs)
    if (output.path.empty()) throw InputError(fmt::format("{}: empty path: name a file", output.what));
  std::vector<Identity> identities;
  for (const Named& output : outputs) identities.push_back(identify(output.path));
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    for (const Named& input : inputs)
      if (same_file(identities[i], identify(input.path)))
        throw InputError(fmt::format("{} '{}' is the same file as the {} '{}': an output may not replace an input",
                                     outputs[i].what, outputs[i].path, input.what, input.path));
    for (std::size_t j = 0; j < i; ++j)
      if (same_file(identities[i], identities[j]))
        throw InputError(fmt::format("{} '{}' is the same file as {} '{}': give each output a file of its own",
                                     outputs[i].what, outputs[i].path, outputs[j].what, outputs[j].path));
  }
}

void OutputTransaction::prepare() {
  check_clashes();
  for (const Named& foreign : foreign_) {  // its back-end writes it: only its place is checked
    const std::string directory = directory_of(foreign.path);
    if (::access(directory.c_str(), W_OK) != 0)
      throw InputError(fmt::format("{} '{}': cannot write into '{}': {}", foreign.what, foreign.path, directory,
                                   reason(errno)));
  }
  for (Output& output : outputs_) {
    std::error_code error;
    if (fs::is_directory(output.path, error))
      throw InputError(fmt::format("{}: cannot create output file: {}", output.path, reason(EISDIR)));
    const fs::path directory = directory_of(output.path);
    if (output.create_directory && !fs::exists(directory, error)) {
      std::vector<fs::path> missing;  // innermost first
      for (fs::path d = fs::absolute(directory, error).lexically_normal(); !d.empty() && !fs::exists(d, error);
           d = d.parent_path())
        missing.push_back(d);
      for (auto d = missing.rbegin(); d != missing.rend(); ++d) {
        if (::mkdir(d->c_str(), 0777) != 0 && errno != EEXIST)
          throw InputError(fmt::format("{}: cannot create the {} directory: {}", directory.string(), output.what,
                                       reason(errno)));
        created_directories_.push_back(d->string());
        register_temporary(d->string(), TemporaryKind::empty_directory);
      }
    }
    create_temporary(output);
  }
}

void OutputTransaction::create_temporary(Output& output) {
  const fs::path final(output.path);
  const fs::path directory = directory_of(output.path);
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string name =
        (directory / (fs::path(final).filename().string() + ".tmp." + random_suffix())).string();
    const std::lock_guard lock(cleanup_mutex());  // a signal finds it registered once it exists
    const int descriptor = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (descriptor >= 0) {
      output.temporary = name;
      output.descriptor = descriptor;
      temporaries().push_back({name, TemporaryKind::file});
      return;
    }
    if (errno == EEXIST) continue;  // someone else's file: never touched
    throw InputError(fmt::format("{}: cannot create output file: {}", output.path, reason(errno)));
  }
  throw InputError(fmt::format("{}: cannot create output file: no free temporary name", output.path));
}

void OutputTransaction::write(const std::string& path, const std::string& contents) {
  const auto it = std::find_if(outputs_.begin(), outputs_.end(), [&](const Output& o) { return o.path == path; });
  if (it == outputs_.end() || it->descriptor < 0 || it->written)
    throw Error(fmt::format("internal error: output '{}' was not prepared, or is written twice", path));
  for (std::size_t done = 0; done < contents.size();) {
    const ssize_t n = ::write(it->descriptor, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(fmt::format("{}: error while writing output file: {}", path, reason(errno)));
    done += static_cast<std::size_t>(n);
  }
  const int closed = ::close(it->descriptor);  // close reports a delayed write error (NFS, quota)
  const int failure = errno;
  it->descriptor = -1;
  if (closed != 0) throw InputError(fmt::format("{}: error while writing output file: {}", path, reason(failure)));
  it->written = true;
}

void OutputTransaction::commit() {
  for (const Output& output : outputs_)
    if (!output.written) throw Error(fmt::format("internal error: output '{}' was prepared but not written", output.path));
  // Held throughout, so that a signal waits until every rename is done or undone.
  const std::lock_guard lock(cleanup_mutex());
  // Each replaced file is kept under a backup name (a hard link, so the output's name is never
  // missing) until every rename has succeeded; on a failure the backups go back.
  std::vector<std::string> backups(outputs_.size());
  const auto roll_back = [&](std::size_t renamed) {
    for (std::size_t i = renamed; i-- > 0;) {
      if (!backups[i].empty()) ::rename(backups[i].c_str(), outputs_[i].path.c_str());
      else ::unlink(outputs_[i].path.c_str());
    }
    for (std::size_t i = renamed; i < outputs_.size(); ++i) {
      struct stat info {};
      if (backups[i].empty()) continue;
      if (::lstat(outputs_[i].path.c_str(), &info) == 0) ::unlink(backups[i].c_str());
      else ::rename(backups[i].c_str(), outputs_[i].path.c_str());  // it was moved aside
    }
  };
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Output& output = outputs_[i];
    struct stat info {};
    if (::lstat(output.path.c_str(), &info) == 0 && !S_ISDIR(info.st_mode)) {  // a directory: rename fails
      backups[i] = output.temporary + ".old";
      // Without hard links (some file systems), the old file is moved aside instead.
      if (::link(output.path.c_str(), backups[i].c_str()) != 0 &&
          ::rename(output.path.c_str(), backups[i].c_str()) != 0) {
        const int failure = errno;
        backups[i].clear();
        roll_back(i);
        throw InputError(fmt::format("{}: cannot keep the old file until all outputs are written: {}", output.path,
                                     reason(failure)));
      }
    }
    if (::rename(output.temporary.c_str(), output.path.c_str()) != 0) {
      const int failure = errno;  // before the roll-back changes it
      roll_back(i);
      throw InputError(
          fmt::format("{}: cannot move the output file into place: {}", output.path, reason(failure)));
    }
    forget_temporary_locked(output.temporary);
  }
  for (const std::string& backup : backups)
    if (!backup.empty()) ::unlink(backup.c_str());
  for (const std::string& directory : created_directories_) forget_temporary_locked(directory);
  created_directories_.clear();
  committed_ = true;
}

void OutputTransaction::discard() noexcept {
  const std::lock_guard lock(cleanup_mutex());
  for (Output& output : outputs_) {
    if (output.descriptor >= 0) ::close(output.descriptor);
    output.descriptor = -1;
    if (!committed_ && !output.temporary.empty()) {
      ::unlink(output.temporary.c_str());
      forget_temporary_locked(output.temporary);
    }
  }
  for (auto d = created_directories_.rbegin(); d != created_directories_.rend(); ++d) {
    ::rmdir(d->c_str());  // only if still empty
    forget_temporary_locked(*d);
  }
  created_directories_.clear();
}

// --- signals ----------------------------------------------------------------------------------

void handle_termination_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  for (const int signal : {SIGINT, SIGTERM}) {
    struct sigaction action {};
    // A signal ignored when cfw starts (SIGINT for `cfw ... &` in a script) stays ignored.
    if (::sigaction(signal, nullptr, &action) == 0 && action.sa_handler == SIG_IGN) continue;
    sigaddset(&signals, signal);
  }
  if (sigisemptyset(&signals)) return;
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::thread([signals] {
    int signal = 0;
    while (sigwait(&signals, &signal) != 0) {
    }
    cleanup_mutex().lock();  // kept until _exit: nothing else registers or commits meanwhile
    clean_up_locked();
    std::_Exit(128 + signal);
  }).detach();
}

void register_temporary(const std::string& path, TemporaryKind kind) {
  const std::lock_guard lock(cleanup_mutex());
  temporaries().push_back({path, kind});
}

void forget_temporary(const std::string& path) {
  const std::lock_guard lock(cleanup_mutex());
  forget_temporary_locked(path);
}

void register_child(pid_t child) {
  const std::lock_guard lock(cleanup_mutex());
  children().push_back(child);
}

void forget_child(pid_t child) {
  const std::lock_guard lock(cleanup_mutex());
  children().erase(std::remove(children().begin(), children().end(), child), children().end());
}

void remove_temporaries() noexcept {
  const std::lock_guard lock(cleanup_mutex());
  clean_up_locked();
}

}  // namespace cfw
