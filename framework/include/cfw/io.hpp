// File input and output shared by the kernel and the CLI.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cfw {

struct PluginInfo;
using OptionAssignments = std::vector<std::pair<std::string, std::string>>;

// Input files larger than this are refused (docs/formats.md, "Robot"): no robot, trajectory or
// case file comes near it, and /dev/zero-like inputs must not fill the memory.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{64} << 20;

// The whole file: every input file (robot, trajectory, task, case, point files) is read with it.
// Throws InputError naming the path when it cannot be opened or read, is a directory or not a
// regular file (a device, FIFO or socket), or is larger than kMaxInputFileBytes. Every file read
// here is remembered (as `what` file), so that OutputTransaction refuses an output that would
// replace it.
std::string read_text_file(const std::string& path, const char* what);

// Every output of one command, replaced all together or not at all. Declare every output, and
// every input the kernel does not read itself, then prepare() before any work: it refuses (InputError,
// exit 2, naming both) an empty path, an output that is an input or another output (the same file
// by device and inode, or by canonical path for a file not there yet), and creates each output's
// temporary now, exclusively (O_CREAT|O_EXCL|O_NOFOLLOW, a random name beside the output), so an
// output that cannot be written fails before the work. write() fills a temporary; commit() renames
// them all into place (a symlink at an output's name is replaced, never followed) and, when one
// rename fails, puts back every file already replaced. Until commit, the destructor removes the
// temporaries and the directories prepare() created; so does SIGINT/SIGTERM (see below).
class OutputTransaction {
 public:
  OutputTransaction() = default;
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  // `what` names the source in messages, e.g. "--output" or "model cloud: option points".
  // create_directory: the output's directory is the user's (--csv DIR, --plot DIR) and is created.
  void add_output(const std::string& path, const std::string& what, bool create_directory = false);
  // A file that another program (a solver's back-end) writes: only checked, never touched.
  void add_foreign_output(const std::string& path, const std::string& what);
  // A file read later, not by read_text_file now (a plugin's points file, Ipopt's option file).
  void add_input(const std::string& path, const std::string& what);
  // The files `given` names through the plugin's options declared with a FileRole.
  void add_plugin_files(const PluginInfo& info, const OptionAssignments& given, const std::string& owner);

  void prepare();
  void write(const std::string& path, const std::string& contents);
  void commit();

 private:
  struct Output {
    std::string path, what, temporary;
    bool create_directory = false, written = false;
    int descriptor = -1;
  };
  struct Named {
    std::string path, what;
  };
  void check_clashes() const;
  void create_temporary(Output& output);
  void discard() noexcept;

  std::vector<Output> outputs_;
  std::vector<Named> inputs_, foreign_;
  std::vector<std::string> created_directories_;  // outermost first
  bool committed_ = false;
};

// SIGINT and SIGTERM end cfw cleanly: call first in main(), before any thread starts. The signals
// are then blocked in every thread and one thread waits for them; on one it ends the registered
// child processes, removes the registered temporaries and exits 128 + the signal (130, 143).
void handle_termination_signals();

// What a signal (or remove_temporaries) cleans up: a file, a directory tree, or a directory
// removed only if empty (one this created). forget_* once the path is committed or gone.
enum class TemporaryKind { file, tree, empty_directory };
void register_temporary(const std::string& path, TemporaryKind kind);
void forget_temporary(const std::string& path);
void register_child(pid_t child);
void forget_child(pid_t child);
// Ends the children and removes the temporaries now (before an _Exit that skips destructors).
void remove_temporaries() noexcept;

}  // namespace cfw
