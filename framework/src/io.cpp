#include <cfw/error.hpp>
#include <cfw/io.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace cfw {

std::string read_text_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open {} file", path, what));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: error while reading {} file", path, what));
  return text.str();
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
