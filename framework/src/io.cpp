#include <cfw/error.hpp>
#include <cfw/io.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cfw {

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

void write_file_atomically(const std::string& path, const std::string& contents) {
  write_files_atomically({{path, contents}});
}

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::string> temporaries;
  const auto discard = [&temporaries] {
    for (const auto& temporary : temporaries) std::remove(temporary.c_str());
  };
  for (const auto& [path, contents] : files) {
    temporaries.push_back(fmt::format("{}.tmp.{}", path, ::getpid()));
    std::ofstream out(temporaries.back(), std::ios::binary | std::ios::trunc);
    if (!out) {
      discard();
      throw InputError(fmt::format("{}: cannot create output file: {}", path, std::strerror(errno)));
    }
    out << contents;
    out.flush();
    if (!out) {
      out.close();
      discard();
      throw InputError(fmt::format("{}: error while writing output file", path));
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i)
    if (std::rename(temporaries[i].c_str(), files[i].first.c_str()) != 0) {
      discard();
      throw InputError(fmt::format("{}: cannot move the output file into place: {}", files[i].first, std::strerror(errno)));
    }
}

}  // namespace cfw
