#include "memory.hpp"

#include <cfw/error.hpp>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace cfw {

namespace {

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
constexpr double kDefaultCeiling = 8 * kGiB;  // keeps the default the same on large machines

double physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : kDefaultCeiling * 2;
}

double parse_limit(const std::string& text) {
  std::size_t end = 0;
  double value = -1;
  try {
    value = std::stod(text, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  const std::string suffix = text.substr(end);
  const std::string units = "KMGT";
  double scale = 1;
  if (suffix.size() == 1 && units.find(suffix[0]) != std::string::npos) {
    for (std::size_t k = 0; k <= units.find(suffix[0]); ++k) scale *= 1024;
  } else if (!suffix.empty()) {
    end = 0;
  }
  if (end == 0 || !(value > 0) || !(value * scale < 1e30))
    throw InputError(fmt::format("CFW_MEMORY_LIMIT: expected a positive number of bytes, optionally with K, M, G or T "
                                 "(e.g. 64G), got '{}'",
                                 text));
  return value * scale;
}

std::string gib(double bytes) { return fmt::format("{:.1f} GiB", bytes / kGiB); }

}  // namespace

double memory_limit() {
  if (const char* given = std::getenv("CFW_MEMORY_LIMIT")) return parse_limit(given);
  return std::min(kDefaultCeiling, physical_memory() / 2);
}

void require_memory(double bytes, const std::string& what) {
  const double limit = memory_limit();
  if (bytes <= limit) return;
  throw InputError(fmt::format("{} would need about {} of memory, more than the limit of {} (CFW_MEMORY_LIMIT; default "
                               "the lesser of 8 GiB and half the physical memory)",
                               what, gib(bytes), gib(limit)));
}

}  // namespace cfw
