#include <cfw/error.hpp>
#include <cfw/io.hpp>

#include <fmt/format.h>

#include <cstdio>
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
  const std::string temporary = fmt::format("{}.tmp.{}", path, ::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(fmt::format("{}: cannot create output file", path));
    out << contents;
    out.flush();
    if (!out) {
      out.close();
      std::remove(temporary.c_str());
      throw Error(fmt::format("{}: error while writing output file", path));
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw Error(fmt::format("{}: cannot move the output file into place", path));
  }
}

}  // namespace cfw
