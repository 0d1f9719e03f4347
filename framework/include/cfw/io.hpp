// File input and output shared by the kernel and the CLI.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cfw {

// Input files larger than this are refused (README.md, "Input files"): no robot, trajectory or
// case file comes near it, and /dev/zero-like inputs must not fill the memory.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{64} << 20;

// The whole file: every input file (robot, trajectory, task, case, point files) is read with it.
// Throws InputError naming the path when it cannot be opened or read, is a directory or not a
// regular file (a device, FIFO or socket), or is larger than kMaxInputFileBytes.
std::string read_text_file(const std::string& path, const char* what);

// Writes `contents` to a temporary file beside `path` and renames it into place, so that a reader
// sees the old file or the whole new one, never half of it. Throws InputError naming the path and
// the system's reason (an output the user named that cannot be written: exit 2).
void write_file_atomically(const std::string& path, const std::string& contents);

// The same for several files: every temporary is written before any is renamed, so a failure
// while writing leaves none of them.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace cfw
