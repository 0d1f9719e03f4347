// File input and output shared by the kernel and the CLI.
#pragma once

#include <string>

namespace cfw {

// The whole file; throws InputError naming the path when it cannot be read.
std::string read_text_file(const std::string& path, const char* what);

// Writes `contents` to a temporary file beside `path` and renames it into place, so that a reader
// sees the old file or the whole new one, never half of it. Throws Error naming the path.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace cfw
