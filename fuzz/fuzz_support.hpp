// Shared by the libFuzzer targets: a scratch directory for parsers that read files, and the rule
// that a parser may only fail with the errors main() maps to "bad input" (or "plugin error").
#pragma once

#include <cfw/error.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cxxabi.h>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <typeinfo>

namespace cfw::fuzz {

// One directory per fuzzing process, removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path directory = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "cfw_fuzz_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    std::atexit([] { std::filesystem::remove_all(scratch()); });
    return std::filesystem::path(pattern);
  }();
  return directory;
}

inline std::string write(const std::string& name, const std::string& contents) {
  const std::filesystem::path path = scratch() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << contents;
  return path.string();
}

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

[[noreturn]] inline void fail(const char* what, const std::type_info& type, const char* message) {
  int status = 0;
  const std::unique_ptr<char, decltype(&std::free)> name(abi::__cxa_demangle(type.name(), nullptr, nullptr, &status),
                                                         &std::free);
  std::fprintf(stderr, "cfw fuzz: %s: %s: %s\n", what, status == 0 ? name.get() : type.name(), message);
  std::abort();
}

// Runs `parse`; an InputError (or a PluginError where `plugin_errors`) is the parser refusing the
// input properly. Any other exception would reach the user as "internal error" (exit 1): abort,
// so that libFuzzer records the input.
template <class Parse>
void expect_clean_errors(Parse&& parse, bool plugin_errors = false) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const PluginError& e) {
    if (!plugin_errors) fail("unexpected exception", typeid(e), e.what());
  } catch (const std::exception& e) {
    fail("unexpected exception", typeid(e), e.what());
  } catch (...) {
    std::fprintf(stderr, "cfw fuzz: unexpected exception of unknown type\n");
    std::abort();
  }
}

// A property that an accepted input must have.
inline void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "cfw fuzz: accepted input violates: %s\n", what);
    std::abort();
  }
}

}  // namespace cfw::fuzz
